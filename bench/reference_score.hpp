#pragma once
// How the reports of docs/volume.md and docs/relighting.md score an image against the reference
// renderer: the mean-brightness ratio, and the relative RMS with the reference's own Monte Carlo
// noise (and `gotNoise`'s, when the scored image is Monte Carlo too) taken out in quadrature.
#include <algorithm>
#include <cmath>

#include <prtlight/core/image.hpp>
#include <prtlight/reference/renderer.hpp>

namespace prtlight::bench {

struct Score {
  double ratio, rms;
};

inline Score score(const Image& got, const reference::Result& truth,
                   const Image* gotNoise = nullptr) {
  double sg = 0, st = 0, sq = 0, sqt = 0, noise = 0;
  for (std::size_t i = 0; i < got.rgb.size(); ++i) {
    sg += got.rgb[i];
    st += truth.image.rgb[i];
    sq += std::pow(got.rgb[i] - truth.image.rgb[i], 2);
    sqt += std::pow(truth.image.rgb[i], 2);
    noise +=
        std::pow(truth.standardError.rgb[i], 2) + (gotNoise ? std::pow(gotNoise->rgb[i], 2) : 0.0);
  }
  return {sg / st, std::sqrt(std::max(0.0, sq - noise) / sqt)};
}

} // namespace prtlight::bench
