#include <prtlight/testing/image_diff.hpp>

#include <prtlight/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace prtlight {

int toDisplay8(float v) {
  v = std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f);
  const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return int(std::lround(255.0f * s));
}

ImageDiff diffImages(const Image& a, const Image& b, double threshold, float exposure) {
  if (a.width != b.width || a.height != b.height)
    throw Error("images differ in size: " + std::to_string(a.width) + "x" +
                std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                std::to_string(b.height));
  ImageDiff d;
  const std::size_t pixels = std::size_t(a.width) * a.height;
  double sum = 0, sum2 = 0;
  std::size_t over = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int delta = std::abs(toDisplay8(a.rgb[3 * i + c] * exposure) -
                                 toDisplay8(b.rgb[3 * i + c] * exposure));
      worst = std::max(worst, delta);
      sum += delta;
      sum2 += double(delta) * delta;
    }
    d.maxAbs = std::max(d.maxAbs, double(worst));
    if (worst > threshold) ++over;
  }
  d.mean = sum / double(3 * pixels);
  d.rmse = std::sqrt(sum2 / double(3 * pixels));
  d.fractionOver = double(over) / double(pixels);
  return d;
}

Image diffImage(const Image& a, const Image& b, float gain, float exposure) {
  Image out(a.width, a.height);
  for (std::size_t i = 0; i < out.rgb.size() && i < b.rgb.size(); ++i)
    out.rgb[i] =
        gain * float(std::abs(toDisplay8(a.rgb[i] * exposure) - toDisplay8(b.rgb[i] * exposure))) /
        255.0f;
  return out;
}

} // namespace prtlight
