#pragma once
// What the subcommands share: option helpers, number parsing with errors that name the option,
// and output (JSON on stdout, or a file).
#include <cstddef>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/vec3.hpp>

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::cli {

// --order N (required) and -o/--output FILE.
void addOrder(CLI::App* command, int& order);
void addOut(CLI::App* command, std::string& out, bool required = false);

// Parses exactly n comma-separated finite numbers; names the option in the error.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& what);
glm::dvec3 parseVec3(const std::string& text, const std::string& what);
// WxH, both in 1..16384.
void parseSize(const std::string& text, int& w, int& h);
// Whether an output path names an 8-bit format (PNG, JPEG).
bool isEightBit(const std::string& path);
// Writes text to outPath atomically, or to stdout when outPath is empty.
void emit(const std::string& text, const std::string& outPath);
// An environment map in either layout, projected to SH.
ShRgb projectEnv(const io::EnvMap& env, int order, bool skipNonFinite);

} // namespace prtlight::cli
