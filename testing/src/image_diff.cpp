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

NoiseComparison compareWithinNoise(const Image& image, const Image& reference,
                                   const Image& standardError, const std::vector<bool>& skip,
                                   double rounding) {
  if (image.width != reference.width || image.height != reference.height ||
      standardError.width != reference.width || standardError.height != reference.height ||
      skip.size() != std::size_t(reference.width) * reference.height)
    throw Error("compareWithinNoise: sizes differ");
  NoiseComparison s;
  double sum = 0, variance = 0, magnitude = 0;
  for (std::size_t i = 0; i < skip.size(); ++i) {
    if (skip[i]) continue;
    for (int c = 0; c < 3; ++c) {
      magnitude += std::abs(double(reference.rgb[3 * i + c]));
      const double sigma = standardError.rgb[3 * i + c];
      const double var = sigma * sigma + rounding * rounding;
      const double d = double(image.rgb[3 * i + c]) - reference.rgb[3 * i + c];
      if (!(var > 0)) continue;
      s.meanSquaredZ += d * d / var;
      sum += d;
      variance += var;
      ++s.count;
    }
  }
  if (s.count) s.meanSquaredZ /= double(s.count);
  if (variance > 0) s.totalZ = sum / std::sqrt(variance);
  if (magnitude > 0) s.relativeBias = sum / magnitude;
  return s;
}

std::vector<bool> silhouettePixels(const std::vector<int>& material, int width, int height) {
  std::vector<bool> edge(material.size(), false);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int m = material[std::size_t(y) * width + x];
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, width - 1), yy = std::clamp(y + dy, 0, height - 1);
          if (material[std::size_t(yy) * width + xx] != m) edge[std::size_t(y) * width + x] = true;
        }
    }
  return edge;
}

} // namespace prtlight
