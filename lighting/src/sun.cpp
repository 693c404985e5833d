#include <prtlight/lighting/sun.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include "core/internal/least_squares.hpp"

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
      len > 0 ? centroid / len
              : latLongDirection((double(peak % std::size_t(w)) + 0.5) / w,
                                 (double(peak / std::size_t(w)) + 0.5) / h);
  return out;
}

namespace {

// The map summed over 2 x 2 blocks (radiance weighted by solid angle) until at most 512 wide:
// directions at the block's solid-angle-weighted centre, weights its solid angle.
struct PooledMap {
  std::vector<glm::dvec3> dir, radianceTimesOmega;
};

PooledMap pool(const Image& map) {
  int step = 1;
  while (map.width / step > 512 && map.height / step > 1) step *= 2;
  const int w = (map.width + step - 1) / step, h = (map.height + step - 1) / step;
  PooledMap p;
  p.dir.assign(std::size_t(w) * h, glm::dvec3(0.0));
  p.radianceTimesOmega.assign(std::size_t(w) * h, glm::dvec3(0.0));
  for (int y = 0; y < map.height; ++y) {
    const double omega = latLongPixelSolidAngle(map.width, map.height, y);
    for (int x = 0; x < map.width; ++x) {
      const std::size_t k = std::size_t(y / step) * w + x / step;
      const float* px = map.pixel(x, y);
      p.dir[k] += omega * latLongDirection((x + 0.5) / map.width, (y + 0.5) / map.height);
      p.radianceTimesOmega[k] += omega * glm::dvec3(px[0], px[1], px[2]);
    }
  }
  for (auto& d : p.dir) {
    const double len = glm::length(d);
    d = len > 0 ? d / len : glm::dvec3(0, 1, 0);
  }
  return p;
}

} // namespace

LightsSplit extractLights(const Image& map, int maxLights, int order, double threshold,
                          double maxSolidAngle) {
  checkOrder(order);
  if (maxLights < 0 || maxLights > 16) throw Error("light count must be within 0..16");
  if (!(maxSolidAngle > 0.0)) throw Error("the largest light's solid angle must be > 0");
  LightsSplit out;
  out.residual = map;
  for (int k = 0; k < maxLights; ++k) {
    SunSplit split = extractSun(out.residual, threshold);
    if (!(split.sun.solidAngle > 0.0) || split.sun.solidAngle > maxSolidAngle) break;
    out.residual = std::move(split.residual);
    out.lights.push_back(split.sun);
  }
  out.residualSh = projectLatLong(out.residual, order);
  if (order < 3) return out; // nothing to refit against: bands l < 3 need order 3
  // Fit E(n) at 256 spherical-Fibonacci normals: unknowns the 9 irradiance coefficients
  // A_l L_lm (l < 3) and one radiance scale per light and channel.
  const PooledMap pooled = pool(map);
  const int normals = 256, lights = int(out.lights.size());
  std::vector<std::vector<double>> rows;
  std::vector<glm::dvec3> target;
  std::vector<ShRgb> unitDiscs;
  for (const auto& l : out.lights)
    unitDiscs.push_back(discLight(24, l.direction, l.halfAngle, glm::dvec3(1.0)));
  for (int i = 0; i < normals; ++i) {
    const double z = 1.0 - (i + 0.5) * 2.0 / normals, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.399963229728653 * i; // 2 pi (1 - 1/golden ratio)
    const glm::dvec3 n(r * std::cos(phi), z, r * std::sin(phi));
    glm::dvec3 e(0.0);
    for (std::size_t t = 0; t < pooled.dir.size(); ++t)
      e += pooled.radianceTimesOmega[t] * std::max(0.0, glm::dot(n, pooled.dir[t]));
    target.push_back(e);
    std::vector<double> row(9 + std::size_t(lights));
    evalBasis(3, n, row.data());
    for (int k = 0; k < lights; ++k) row[9 + k] = evalIrradiance(unitDiscs[k], n).x;
    rows.push_back(std::move(row));
  }
  // Per channel: solve; a light the fit wants negative in this channel (two overlapping discs
  // trading opposite weights, a sun with almost no blue) leaves this channel's fit and the rest
  // are refit, so every radiance stays >= 0 (Lawson-Hanson's active set, one light at a time).
  std::vector<glm::dvec3> radiance(std::size_t(lights), glm::dvec3(0.0));
  for (int c = 0; c < 3; ++c) {
    std::vector<int> kept;
    for (int k = 0; k < lights; ++k) kept.push_back(k);
    std::vector<double> b(target.size()), x;
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = target[i][c];
    for (;;) {
      std::vector<std::vector<double>> sub;
      for (const auto& row : rows) {
        std::vector<double> r(row.begin(), row.begin() + 9);
        for (int k : kept) r.push_back(row[9 + std::size_t(k)]);
        sub.push_back(std::move(r));
      }
      x = detail::leastSquares(sub, b);
      std::size_t worst = kept.size();
      for (std::size_t j = 0; j < kept.size(); ++j)
        if (x[9 + j] < 0.0 && (worst == kept.size() || x[9 + j] < x[9 + worst])) worst = j;
      if (worst == kept.size()) break;
      kept.erase(kept.begin() + std::ptrdiff_t(worst));
    }
    for (std::size_t j = 0; j < kept.size(); ++j) radiance[std::size_t(kept[j])][c] = x[9 + j];
    for (int i = 0; i < 9; ++i)
      out.residualSh.coeffs[std::size_t(i)][c] =
          x[std::size_t(i)] / clampedCosineFactor(int(std::sqrt(double(i))));
  }
  std::vector<DiscLightFit> fitted;
  for (int k = 0; k < lights; ++k) {
    if (radiance[std::size_t(k)] == glm::dvec3(0.0)) continue; // no channel kept it
    fitted.push_back(out.lights[std::size_t(k)]);
    fitted.back().radiance = radiance[std::size_t(k)];
  }
  out.lights = std::move(fitted);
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
