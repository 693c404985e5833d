#pragma once
// Image comparison for golden tests, in 8-bit display space: both images go through the same
// clamp and sRGB curve, then differ per channel in units of 1/255.
#include <cstddef>
#include <vector>

#include <prtlight/core/image.hpp>

namespace prtlight {

struct ImageDiff {
  double maxAbs = 0; // worst channel difference, in 1/255
  double mean = 0;   // mean absolute channel difference, in 1/255
  double rmse = 0;   // in 1/255
  double fractionOver =
      0; // fraction of pixels whose worst channel differs by more than `threshold`
};

// Throws Error when the sizes differ. `exposure` scales linear values before display encoding.
ImageDiff diffImages(const Image& a, const Image& b, double threshold, float exposure = 1.0f);
// |a - b| per channel in display space, scaled by `gain` (for the failure images).
Image diffImage(const Image& a, const Image& b, float gain, float exposure = 1.0f);
// An image against a Monte Carlo reference with per-pixel standard errors, over the pixels not
// skipped: z = (image - reference) / sqrt(sigma^2 + rounding^2) per pixel and channel. Noise alone
// gives meanSquaredZ = 1 and a unit-Gaussian totalZ = sum d / sqrt(sum sigma^2 + rounding^2);
// a systematic difference moves totalZ by its size times sqrt(count) / sigma.
struct NoiseComparison {
  double meanSquaredZ = 0, totalZ = 0;
  double relativeBias = 0; // sum d / sum |reference|
  std::size_t count = 0;
};
NoiseComparison compareWithinNoise(const Image& image, const Image& reference,
                                   const Image& standardError, const std::vector<bool>& skip,
                                   double rounding);

// Pixels whose 3 x 3 neighbourhood mixes materials or background (material < 0), from a
// rasteriser's per-pixel material: where two rasterisers may cover an edge differently.
std::vector<bool> silhouettePixels(const std::vector<int>& material, int width, int height);

// Display value 0..255 of a linear value (clamp, sRGB transfer curve, rounding), as saveImage().
int toDisplay8(float linear);

} // namespace prtlight
