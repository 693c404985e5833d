#include <prtlight/lighting/sun.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

namespace prtlight {

namespace {
double luminance(const float* p) {
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}
} // namespace

SunSplit extractSun(const Image& map, double threshold) {
  if (map.width <= 0 || map.height <= 0) throw Error("cannot extract a sun from an empty map");
  if (!(threshold > 0.0 && threshold < 1.0)) throw Error("sun threshold must be within (0, 1)");
  const int w = map.width, h = map.height;
  std::size_t peak = 0;
  double peakY = -1.0;
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
    const double y = luminance(map.rgb.data() + 3 * i);
    if (!std::isfinite(y)) throw Error("map has non-finite texels");
    if (y > peakY) peakY = y, peak = i;
  }
  SunSplit out;
  out.residual = map;
  if (peakY <= 0.0) return out;
  // Flood fill over texels above threshold * peak.
  std::vector<char> inRegion(std::size_t(w) * h, 0);
  std::vector<std::size_t> stack{peak}, region;
  inRegion[peak] = 1;
  while (!stack.empty()) {
    const std::size_t k = stack.back();
    stack.pop_back();
    region.push_back(k);
    const int x = int(k % w), y = int(k / w);
    const int nx[4] = {(x + 1) % w, (x + w - 1) % w, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int n = 0; n < 4; ++n) {
      if (ny[n] < 0 || ny[n] >= h) continue;
      const std::size_t kk = std::size_t(ny[n]) * w + nx[n];
      if (!inRegion[kk] && luminance(map.rgb.data() + 3 * kk) >= threshold * peakY)
        inRegion[kk] = 1, stack.push_back(kk);
    }
  }
  // The sky level around the region: mean of the texels bordering it.
  glm::dvec3 ring(0.0);
  double ringWeight = 0.0;
  for (std::size_t k : region) {
    const int x = int(k % w), y = int(k / w);
    const int nx[4] = {(x + 1) % w, (x + w - 1) % w, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int n = 0; n < 4; ++n) {
      if (ny[n] < 0 || ny[n] >= h) continue;
      const std::size_t kk = std::size_t(ny[n]) * w + nx[n];
      if (inRegion[kk]) continue;
      const float* p = map.rgb.data() + 3 * kk;
      const double o = latLongPixelSolidAngle(w, h, ny[n]);
      ring += o * glm::dvec3(p[0], p[1], p[2]);
      ringWeight += o;
    }
  }
  const glm::dvec3 level = ringWeight > 0 ? ring / ringWeight : glm::dvec3(0.0);
  glm::dvec3 energy(0.0), centroid(0.0);
  double omega = 0.0;
  for (std::size_t k : region) {
    const int x = int(k % w), y = int(k / w);
    const double o = latLongPixelSolidAngle(w, h, y);
    float* p = out.residual.rgb.data() + 3 * k;
    const glm::dvec3 excess = glm::max(glm::dvec3(p[0], p[1], p[2]) - level, glm::dvec3(0.0));
    energy += o * excess;
    centroid += o * (0.2126 * excess.x + 0.7152 * excess.y + 0.0722 * excess.z) *
                latLongDirection((x + 0.5) / w, (y + 0.5) / h);
    omega += o;
    // The residual keeps the sky level (and whatever of a channel lies below it).
    for (int c = 0; c < 3; ++c) p[c] = float(std::min(double(p[c]), level[c]));
  }
  DiscLightFit& sun = out.sun;
  sun.solidAngle = omega;
  sun.halfAngle = std::acos(std::clamp(1.0 - omega / (2.0 * std::numbers::pi), -1.0, 1.0));
  sun.radiance = energy / omega;
  const double len = glm::length(centroid);
  sun.direction =
      len > 0 ? centroid / len : latLongDirection((peak % w + 0.5) / w, (peak / w + 0.5) / h);
  return out;
}

glm::dvec3 optimalDirectionalLight(const ShRgb& coeffs) {
  if (coeffs.order < 2) throw Error("the optimal directional light needs order >= 2");
  const ShRgb cs = toConvention(coeffs, ShConvention::CondonShortley);
  auto lum = [](const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
  const glm::dvec3 d(-lum(cs.coeffs[3]), -lum(cs.coeffs[1]), lum(cs.coeffs[2]));
  return unitDirection(d, "band-1 lighting");
}

} // namespace prtlight
