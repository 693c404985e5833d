#include <prtlight/lighting/irradiance.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "core/internal/parallel_for.hpp"
#include <glm/geometric.hpp>

namespace prtlight {

namespace {
constexpr double kPi = std::numbers::pi;
}

double clampedCosineFactor(int l) {
  if (l == 0) return kPi;
  if (l == 1) return 2.0 * kPi / 3.0;
  if (l % 2 == 1) return 0.0;
  // A_l = 2pi (-1)^(l/2-1) / ((l+2)(l-1)) * l! / (2^l ((l/2)!)^2), where the last factor is
  // C(2m, m) / 4^m = prod_{k=1..m} (2k-1)/(2k) with m = l/2: a product of terms below 1, which
  // neither overflows nor, unlike std::lgamma, writes the global signgam (a data race that
  // ThreadSanitizer found when bake threads convolved concurrently).
  double ratio = 1.0;
  for (int k = 1; k <= l / 2; ++k) ratio *= (2.0 * k - 1.0) / (2.0 * k);
  const double sign = (l / 2 - 1) % 2 == 0 ? 1.0 : -1.0;
  return 2.0 * kPi * sign / ((l + 2.0) * (l - 1.0)) * ratio;
}

ShRgb convolveIrradiance(const ShRgb& radiance) {
  ShRgb out = radiance;
  for (int l = 0; l < radiance.order; ++l) {
    const double a = clampedCosineFactor(l);
    for (int m = -l; m <= l; ++m) out.coeffs[shIndex(l, m)] *= a;
  }
  return out;
}

glm::dvec3 evalSh(const ShRgb& coeffs, const glm::dvec3& dir) {
  const glm::dvec3 d = unitDirection(dir);
  std::vector<double> y(coeffCount(coeffs.order));
  evalBasis(coeffs.order, d, y.data());
  // A set in the other convention evaluates against the basis with the other sign.
  const bool flip = coeffs.convention == ShConvention::NoCondonShortley;
  glm::dvec3 sum(0.0);
  for (int l = 0; l < coeffs.order; ++l)
    for (int m = -l; m <= l; ++m) {
      const double s = (flip && (std::abs(m) % 2)) ? -1.0 : 1.0;
      sum += s * y[shIndex(l, m)] * coeffs.coeffs[shIndex(l, m)];
    }
  return sum;
}

glm::dvec3 evalIrradiance(const ShRgb& radiance, const glm::dvec3& normal) {
  return evalSh(convolveIrradiance(radiance), normal);
}

WindowKind parseWindowKind(const char* name) {
  if (!std::strcmp(name, "none")) return WindowKind::None;
  if (!std::strcmp(name, "hanning")) return WindowKind::Hanning;
  if (!std::strcmp(name, "lanczos")) return WindowKind::Lanczos;
  if (!std::strcmp(name, "auto")) return WindowKind::Auto;
  throw Error(std::string("unknown window \"") + name +
              "\" (expected none, hanning, lanczos, auto)");
}

double windowFactor(WindowKind kind, int l, double cutoff) {
  if (l == 0 || kind == WindowKind::None) return 1.0;
  if (l >= cutoff) return 0.0;
  const double x = kPi * l / cutoff;
  if (kind == WindowKind::Lanczos) return std::sin(x) / x;
  return 0.5 * (1.0 + std::cos(x)); // Hanning (and Auto, which searches its cutoff)
}

ShRgb applyWindow(const ShRgb& in, WindowKind kind, double cutoff) {
  if (!std::isfinite(cutoff) || cutoff < 0.0) throw Error("window cutoff must be finite and >= 0");
  if (kind == WindowKind::Auto) {
    cutoff = autoWindowCutoff(in, true);
    if (cutoff == 0.0) return in;
  } else if (cutoff == 0.0) {
    cutoff = in.order;
  }
  ShRgb out = in;
  for (int l = 0; l < in.order; ++l) {
    const double f = windowFactor(kind, l, cutoff);
    for (int m = -l; m <= l; ++m) out.coeffs[shIndex(l, m)] *= f;
  }
  return out;
}

namespace {

glm::dvec3 reconstruct(const ShRgb& c, const double* basis) {
  glm::dvec3 s(0.0);
  for (int i = 0; i < coeffCount(c.order); ++i) s += basis[i] * c.coeffs[i];
  return s;
}

double minChannel(const glm::dvec3& v) {
  return std::min({v.x, v.y, v.z});
}

// Minimum of the reconstruction over a Fibonacci set, then refined by a pattern search around the
// lowest samples: the true minimum lies between samples, O(spacing^2) lower.
double minReconstruction(const ShRgb& c, const std::vector<glm::dvec3>& dirs,
                         const std::vector<double>& basis) {
  const int n = coeffCount(c.order);
  std::vector<std::pair<double, int>> values(dirs.size());
  for (std::size_t k = 0; k < dirs.size(); ++k)
    values[k] = {minChannel(reconstruct(c, basis.data() + k * n)), int(k)};
  constexpr int kRefined = 8;
  std::partial_sort(values.begin(), values.begin() + kRefined, values.end());
  double lo = values[0].first;
  std::vector<double> y(n);
  auto at = [&](const glm::dvec3& d) {
    evalBasis(c.order, glm::normalize(d), y.data());
    return minChannel(reconstruct(c, y.data()));
  };
  for (int r = 0; r < kRefined; ++r) {
    glm::dvec3 d = dirs[values[r].second];
    double best = values[r].first, step = 2.0 / std::sqrt(double(dirs.size()));
    const glm::dvec3 t1 = glm::normalize(
        glm::cross(d, std::abs(d.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0)));
    glm::dvec3 u = t1, v = glm::cross(d, t1);
    for (int it = 0; it < 30 && step > 1e-6; ++it) {
      bool moved = false;
      for (const glm::dvec3& delta : {u, -u, v, -v}) {
        const glm::dvec3 cand = glm::normalize(d + step * delta);
        const double f = at(cand);
        if (f < best) best = f, d = cand, moved = true;
      }
      if (!moved) step *= 0.5;
    }
    lo = std::min(lo, best);
  }
  return lo;
}

} // namespace

double autoWindowCutoff(const ShRgb& radiance, bool irradiance) {
  constexpr int kDirections = 4096;
  const ShRgb cs = toConvention(irradiance ? convolveIrradiance(radiance) : radiance,
                                ShConvention::CondonShortley);
  const int n = coeffCount(cs.order);
  std::vector<double> basis(std::size_t(kDirections) * n);
  std::vector<glm::dvec3> dirs(kDirections);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections, s = std::sqrt(1.0 - z * z);
    dirs[k] = glm::dvec3(s * std::cos(golden * k), s * std::sin(golden * k), z);
    evalBasis(cs.order, dirs[k], basis.data() + std::size_t(k) * n);
  }
  // Tolerance: a reconstruction within 1e-9 of the mean below zero counts as non-negative.
  const double eps = 1e-9 * std::max({std::abs(cs.coeffs[0].x), std::abs(cs.coeffs[0].y),
                                      std::abs(cs.coeffs[0].z), 1e-300});
  auto ok = [&](double cutoff) {
    ShRgb w = cs;
    for (int l = 0; l < cs.order; ++l)
      for (int m = -l; m <= l; ++m)
        w.coeffs[shIndex(l, m)] *= windowFactor(WindowKind::Hanning, l, cutoff);
    return minReconstruction(w, dirs, basis) >= -eps;
  };
  if (minReconstruction(cs, dirs, basis) >= -eps) return 0.0;
  // Band l survives only for l < cutoff, so cutoff 1 keeps the DC term alone.
  double lo = 1.0, hi = 8.0 * cs.order;
  if (!ok(lo)) return lo;
  if (ok(hi)) return hi;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

Image irradianceMap(const ShRgb& radiance, int width, int height) {
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
    throw Error("irradiance map size must be within 1..65536 per side");
  const ShRgb e = toConvention(convolveIrradiance(radiance), ShConvention::CondonShortley);
  const int n = coeffCount(e.order);
  Image img(width, height);
  detail::parallelFor(0, height, [&](int row) {
    std::vector<double> y(n);
    for (int col = 0; col < width; ++col) {
      const glm::dvec3 d = latLongDirection((col + 0.5) / width, (row + 0.5) / height);
      evalBasis(e.order, d, y.data());
      glm::dvec3 s(0.0);
      for (int i = 0; i < n; ++i) s += y[i] * e.coeffs[i];
      float* p = img.pixel(col, row);
      p[0] = float(s.x), p[1] = float(s.y), p[2] = float(s.z);
    }
  });
  return img;
}

} // namespace prtlight
