#include <prtlight/lighting/lights.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include "core/internal/simd_dispatch.hpp"
#include "sh/internal/sh_bands.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace prtlight {

namespace {

constexpr double kPi = std::numbers::pi;

void checkColor(const glm::dvec3& c) {
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
    throw Error("light colour must be finite");
}

void checkHalfAngle(double tau) {
  if (!std::isfinite(tau) || tau < 0.0 || tau > kPi)
    throw Error("disc half-angle must be within [0, pi] radians");
}

ShRgb zonalToRgb(int order, const double* zonal, const glm::dvec3& dir, const glm::dvec3& color) {
  std::vector<double> scalar(coeffCount(order));
  zonalRotate(order, zonal, dir, scalar.data());
  ShRgb out(order);
  for (int i = 0; i < coeffCount(order); ++i) out.coeffs[i] = scalar[i] * color;
  return out;
}

} // namespace

void discZonalFromCos(int order, double cosTau, double* out) {
  std::vector<double> p(order + 1);
  legendreP(order + 1, cosTau, p.data());
  out[0] = 2.0 * kPi * std::sqrt(1.0 / (4.0 * kPi)) * (1.0 - cosTau);
  for (int l = 1; l < order; ++l)
    out[l] = 2.0 * kPi * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * (p[l - 1] - p[l + 1]) /
             (2.0 * l + 1.0);
}

std::vector<double> discZonal(int order, double halfAngle) {
  checkOrder(order);
  checkHalfAngle(halfAngle);
  std::vector<double> z(order);
  discZonalFromCos(order, std::cos(halfAngle), z.data());
  return z;
}

void zonalRotate(int order, const double* zonal, const glm::dvec3& dir, double* out) {
  evalBasis(order, dir, out);
  for (int l = 0; l < order; ++l) {
    const double s = std::sqrt(4.0 * kPi / (2.0 * l + 1.0)) * zonal[l];
    for (int m = -l; m <= l; ++m) out[shIndex(l, m)] *= s;
  }
}

ShRgb directionalLight(int order, const glm::dvec3& dir, const glm::dvec3& color) {
  checkOrder(order);
  checkColor(color);
  const glm::dvec3 d = unitDirection(dir, "light direction");
  std::vector<double> y(coeffCount(order));
  evalBasis(order, d, y.data());
  ShRgb out(order);
  for (int i = 0; i < coeffCount(order); ++i) out.coeffs[i] = y[i] * color;
  return out;
}

ShRgb discLight(int order, const glm::dvec3& dir, double halfAngle, const glm::dvec3& color) {
  checkColor(color);
  const glm::dvec3 d = unitDirection(dir, "light direction");
  const std::vector<double> z = discZonal(order, halfAngle);
  return zonalToRgb(order, z.data(), d, color);
}

double sphereLightHalfAngle(const glm::dvec3& center, double radius, const glm::dvec3& at) {
  if (!std::isfinite(radius) || radius < 0.0)
    throw Error("sphere light radius must be finite and non-negative");
  const double dist = glm::length(center - at);
  if (!std::isfinite(dist)) throw Error("sphere light centre and sample point must be finite");
  if (radius == 0.0) return 0.0;
  if (dist < radius) return kPi;
  return std::asin(radius / dist);
}

ShRgb sphereLight(int order, const glm::dvec3& center, double radius, const glm::dvec3& at,
                  const glm::dvec3& color) {
  checkOrder(order);
  checkColor(color);
  const double tau = sphereLightHalfAngle(center, radius, at);
  if (tau == 0.0) return ShRgb(order); // a point of zero radius emits nothing
  // At tau = pi the cap is the whole sphere and the axis does not matter (only z_0 is non-zero).
  const glm::dvec3 axis = tau >= kPi ? glm::dvec3(0, 0, 1) : unitDirection(center - at);
  const std::vector<double> z = discZonal(order, tau);
  return zonalToRgb(order, z.data(), axis, color);
}

namespace {

// Unrolled per order so that every Legendre and normalisation constant folds at compile time.
template <int Order>
[[gnu::always_inline]] inline void sphereLightOrder(float cosTau, const glm::vec3& axis,
                                                    const glm::vec3& color, glm::vec3* out) {
  // Legendre P_0..P_Order at cos tau, then z_l sqrt(4pi/(2l+1)) = 2pi (P_{l-1} - P_{l+1})/(2l+1)
  // with P_{-1} := 1; the sqrt factors of z_l and of the zonal rotation cancel.
  float p[Order + 1];
  p[0] = 1.0f;
  p[1] = cosTau;
  for (int l = 2; l <= Order; ++l)
    p[l] = (float(2 * l - 1) / float(l)) * cosTau * p[l - 1] - (float(l - 1) / float(l)) * p[l - 2];
  glm::vec3 gc[Order];
  constexpr float twoPi = 2.0f * std::numbers::pi_v<float>;
#pragma GCC unroll 8
  for (int l = 0; l < Order; ++l)
    gc[l] = (twoPi / float(2 * l + 1) * ((l == 0 ? 1.0f : p[l - 1]) - p[l + 1])) * color;
  float y[Order * Order];
  detail::evalUnrolled<Order>(axis.x, axis.y, axis.z, [&y](int k, float v) { y[k] = v; });
  // Unrolled (the loop over k was not): every product and store at a constant offset, y in
  // registers.
#pragma GCC unroll 8
  for (int l = 0; l < Order; ++l)
#pragma GCC unroll 16
    for (int k = l * l; k < (l + 1) * (l + 1); ++k) out[k] = y[k] * gc[l];
}

// Cloned for x86-64-v3 (FMA). No exceptions in here (they do not unwind through target_clones'
// dispatch): capLightFast checks the order.
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void capLightFastImpl(int order, float cosTau, const glm::vec3& axis, const glm::vec3& color,
                      glm::vec3* out) {
  switch (order) {
  case 1:
    sphereLightOrder<1>(cosTau, axis, color, out);
    return;
  case 2:
    sphereLightOrder<2>(cosTau, axis, color, out);
    return;
  case 3:
    sphereLightOrder<3>(cosTau, axis, color, out);
    return;
  case 4:
    sphereLightOrder<4>(cosTau, axis, color, out);
    return;
  default: // 5: capLightFast has checked the order
    sphereLightOrder<5>(cosTau, axis, color, out);
    return;
  }
}

void capLightFast(int order, float cosTau, const glm::vec3& axis, const glm::vec3& color,
                  glm::vec3* out, const char* orderError) {
  if (order < 1 || order > 5) throw Error(orderError);
  capLightFastImpl(order, cosTau, axis, color, out);
}

} // namespace

void sphereLightFast(int order, const glm::vec3& center, float radius, const glm::vec3& at,
                     const glm::vec3& color, glm::vec3* out) {
  const glm::vec3 v = center - at;
  const float d2 = glm::dot(v, v);
  const float r2 = radius * radius;
  float cosTau = -1.0f;
  glm::vec3 axis(0, 0, 1);
  glm::vec3 c = color;
  if (r2 == 0.0f) {
    c = glm::vec3(0.0f); // a point of zero radius emits nothing
  } else if (d2 >= r2) {
    // cos tau = sqrt(1 - r^2/d^2) = sqrt(d^2 - r^2) / d: the two roots run in parallel.
    const float invD = 1.0f / std::sqrt(d2);
    cosTau = std::sqrt(d2 - r2) * invD;
    axis = v * invD;
  }
  capLightFast(order, cosTau, axis, c, out, "sphereLightFast supports orders 1..5");
}

void discLightFast(int order, const glm::vec3& dir, float halfAngle, const glm::vec3& color,
                   glm::vec3* out) {
  const float tau = std::clamp(halfAngle, 0.0f, std::numbers::pi_v<float>);
  const glm::vec3 axis = dir * (1.0f / std::sqrt(glm::dot(dir, dir)));
  capLightFast(order, std::cos(tau), axis, color, out, "discLightFast supports orders 1..5");
}

ShRgb hemisphereLight(int order, const glm::dvec3& up, const glm::dvec3& sky,
                      const glm::dvec3& ground) {
  checkColor(sky);
  checkColor(ground);
  const glm::dvec3 u = unitDirection(up, "hemisphere up direction");
  const std::vector<double> z = discZonal(order, kPi / 2);
  ShRgb out = zonalToRgb(order, z.data(), u, sky);
  out += zonalToRgb(order, z.data(), -u, ground);
  return out;
}

ShRgb ambientLight(int order, const glm::dvec3& color) {
  checkOrder(order);
  checkColor(color);
  ShRgb out(order);
  out.coeffs[0] = std::sqrt(4.0 * kPi) * color; // integral of y_0 = 1/sqrt(4pi) over 4pi
  return out;
}

} // namespace prtlight

namespace prtlight {

std::array<ShRgb, 3> sphereLightGradient(int order, const glm::dvec3& c, double r,
                                         const glm::dvec3& p, const glm::dvec3& color) {
  if (order < 1 || order > 5)
    throw Error("spherical-light gradients are available for orders 1..5");
  if (!(r >= 0.0) || !std::isfinite(r))
    throw Error("spherical light radius must be finite and >= 0");
  std::array<ShRgb, 3> out{ShRgb(order), ShRgb(order), ShRgb(order)};
  const glm::dvec3 toC = c - p;
  const double d = glm::length(toC);
  if (!(d > r) || r == 0.0) return out; // inside or on the sphere: locally constant (documented)
  const glm::dvec3 w = toC / d;
  const double cosTau = std::sqrt(std::max(0.0, 1.0 - r * r / (d * d)));
  double zonal[5], y[25], P[6];
  glm::dvec3 grad[25];
  discZonalFromCos(order, cosTau, zonal);
  evalBasisGradient(order, w, y, grad);
  legendreP(order, cosTau, P);
  for (int l = 0; l < order; ++l) {
    const double k = zonal[l] * std::sqrt(4.0 * std::numbers::pi / (2 * l + 1));
    const double dkdd = -2.0 * std::numbers::pi * P[l] * r * r / (d * d * d * cosTau);
    for (int m = -l; m <= l; ++m) {
      const int i = shIndex(l, m);
      const glm::dvec3 g = -dkdd * y[i] * w - k * grad[i] / d; // d l_i / dp
      for (int a = 0; a < 3; ++a) out[a].coeffs[i] = g[a] * color;
    }
  }
  return out;
}

double discIrradiance(double cosTheta, double halfAngle) {
  if (!(halfAngle > 0.0 && halfAngle <= std::numbers::pi / 2) || !std::isfinite(cosTheta))
    throw Error("disc irradiance needs a half-angle in (0, pi/2] and a finite cosine");
  const double c = std::clamp(cosTheta, -1.0, 1.0), s2 = std::pow(std::sin(halfAngle), 2);
  if (c * c > s2) return c > 0.0 ? std::numbers::pi * s2 * c : 0.0; // wholly above or below
  // The cap crosses the horizon: with x = cot(tau) and y = -x cot(theta),
  // E = (cos(theta) acos(y) - x sin(theta) sqrt(1 - y^2)) sin^2(tau)
  //     + atan(sin(theta) sqrt(1 - y^2) / x).
  const double sinT = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double x = std::sqrt(std::max(0.0, 1.0 / s2 - 1.0));
  if (sinT == 0.0) return c > 0.0 ? std::numbers::pi * s2 : 0.0; // a hemisphere about n or -n
  const double y = std::clamp(-x * c / sinT, -1.0, 1.0);
  const double q = sinT * std::sqrt(std::max(0.0, 1.0 - y * y));
  const double tail = x > 0.0 ? std::atan(q / x) : std::numbers::pi / 2 * (q > 0 ? 1.0 : 0.0);
  return std::max(0.0, (c * std::acos(y) - x * q) * s2 + tail);
}

} // namespace prtlight
