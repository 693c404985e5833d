#pragma once
// What the commands that read or write images share (project, irradiance-map, haar, render): the
// full CLI library only, so the light one never links the image codecs (command_table.hpp).
#include <string>
#include <vector>

#include <prtlight/core/image.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/sh/coeffs.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

// WxH, both in 1..kMaxImageSide.
constexpr int kMaxImageSide = 16384;
void parseSize(const std::string& text, int& w, int& h);
// Whether an output path names an 8-bit format (PNG, JPEG).
bool isEightBit(const std::string& path);
// io::saveImage after checking every pixel is finite (Error naming the first that is not): an
// image of inf or NaN is an overflow, not a result.
void saveResultImage(const std::string& path, const Image& image);
// The same check, then the bytes saveImage would write (for io::saveAll).
std::vector<unsigned char> encodeResultImage(const std::string& path, const Image& image);
// An environment map in either layout, projected to SH.
ShRgb projectEnv(const io::EnvMap& env, int order, bool skipNonFinite);

} // namespace prtlight::cli
