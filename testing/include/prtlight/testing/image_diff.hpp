#pragma once
// Image comparison for golden tests, in 8-bit display space: both images go through the same
// clamp and sRGB curve, then differ per channel in units of 1/255.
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
// Display value 0..255 of a linear value (clamp, sRGB transfer curve, rounding), as saveImage().
int toDisplay8(float linear);

} // namespace prtlight
