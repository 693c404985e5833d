#include "cli_images.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/lighting/envmap.hpp>

#include <cctype>
#include <cmath>
#include <string>

namespace prtlight::cli {

void parseSize(const std::string& text, int& w, int& h) {
  const auto x = text.find('x');
  auto toInt = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throw Error("--size expects WxH with positive integers, got \"" + text + "\"");
    return std::stoi(s);
  };
  if (x == std::string::npos) throw Error("--size expects WxH, got \"" + text + "\"");
  w = toInt(text.substr(0, x));
  h = toInt(text.substr(x + 1));
  // One limit for every command, the renderers' own (gl and cpu_ref refuse larger frames).
  if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide)
    throw Error("--size must be within 1.." + std::to_string(kMaxImageSide) + " per side, got \"" +
                text + "\"");
}

bool isEightBit(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (auto& ch : ext) ch = char(std::tolower((unsigned char)ch));
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

std::vector<unsigned char> encodeResultImage(const std::string& path, const Image& image) {
  for (std::size_t i = 0; i < image.rgb.size(); ++i)
    if (!std::isfinite(image.rgb[i]))
      throw Error("cannot write \"" + path + "\": pixel (" + std::to_string(i / 3 % image.width) +
                  ", " + std::to_string(i / 3 / image.width) +
                  ") is not finite (the input's values overflow?); nothing was written");
  return io::encodeImage(path, image);
}

void saveResultImage(const std::string& path, const Image& image) {
  const std::vector<unsigned char> bytes = encodeResultImage(path, image);
  io::saveBytes(path, bytes.data(), bytes.size());
}

ShRgb projectEnv(const io::EnvMap& env, int order, bool skipNonFinite) {
  ProjectOptions opt;
  opt.skipNonFinite = skipNonFinite;
  return io::projectEnvMap(env, order, opt);
}

} // namespace prtlight::cli
