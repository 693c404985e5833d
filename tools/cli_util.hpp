#pragma once
// What the subcommands share: option helpers, number parsing with errors that name the option,
// and output (JSON on stdout, or a file).
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::cli {

// --order N (required) and -o/--output FILE.
void addOrder(CLI::App* command, int& order);
void addOut(CLI::App* command, std::string& out, bool required = false);

// Parses exactly n comma-separated finite numbers; names the option in the error.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& what);
glm::dvec3 parseVec3(const std::string& text, const std::string& what);
// A non-negative integer that fits 64 bits ("--seed"): no sign, no wrap-around, no rounding.
std::uint64_t parseUint64(const std::string& text, const std::string& what);
// Text from the user shown in an error: quoted, cut to 60 characters, control bytes as \xNN, so
// that a bad input cannot write escape sequences to the terminal or flood it.
std::string quoteForMessage(const std::string& text);
// The scene loader's warnings (Scene::loadWarnings), one "prtlight: warning:" line each.
void printLoadWarnings(const Scene& scene);
// The double nearest to the shortest decimal that reads back to f: a float result printed without
// the noise of its widening (0.1f prints as 0.1, not 0.10000000149011612).
double shortestDecimal(float f);
// Writes text to outPath (io::saveText: atomic, "-" for stdout), or to stdout when outPath is
// empty.
void emit(const std::string& text, const std::string& outPath);
// As emit, for a JSON result; refuses (Error) when a number in it is not finite, which nlohmann
// would print as null: a result that overflowed is an error, not output.
void emitJson(const nlohmann::json& result, const std::string& outPath);
// Progress of long work on stderr, only when stderr is a terminal (pipes and logs stay clean):
// "prtlight: projecting 42 %" redrawn in place at most 10 times a second, cleared when it ends.
class Progress {
public:
  explicit Progress(std::string stage);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void stage(std::string stage);    // a new stage, shown at once
  void operator()(double fraction); // fraction of the current stage done
private:
  void draw(const std::string& text);
  bool terminal_;
  std::string stage_;
  double lastDraw_ = -1.0;
};
} // namespace prtlight::cli
