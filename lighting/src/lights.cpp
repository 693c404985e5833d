#include <prtlight/lighting/lights.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include "core/internal/simd_dispatch.hpp"
#include "lighting/internal/cap_lights.hpp"
#include "sh/internal/sh_bands.hpp"

#include <algorithm>
#include <cmath>
#include <immintrin.h>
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

// The band factors 2pi int_{cos tau}^1 P_l without the cancellation that P_{l-1} - P_{l+1} has
// for a small cap (a sun 4.65 mrad across has 1 - cos tau = 1.1e-5, against float's 6e-8 in
// cos tau): 2pi (1 - x) for l = 0, and for l >= 1, from int_x^1 P_l = (1 - x^2) P_l'(x)/(l(l+1)),
// sin^2 tau H_l(x) with H_l = 2pi P_l' / (l(l+1)), a polynomial without that trouble
// (P_l'(1) = l(l+1)/2). kCapBand[l][k] is H_l's x^k coefficient, from Bonnet's recurrence.
struct CapBandTable {
  float h[5][4] = {};
};
constexpr CapBandTable makeCapBandTable() {
  double p[6][6] = {}; // p[l][k]: x^k coefficient of P_l
  p[0][0] = 1.0;
  p[1][1] = 1.0;
  for (int l = 2; l < 6; ++l)
    for (int k = 0; k <= l; ++k)
      p[l][k] = ((k > 0 ? (2 * l - 1) * p[l - 1][k - 1] : 0.0) - (l - 1) * p[l - 2][k]) / l;
  CapBandTable t;
  for (int l = 1; l < 5; ++l)
    for (int k = 0; k < l; ++k)
      t.h[l][k] = float(2.0 * std::numbers::pi * (k + 1) * p[l][k + 1] / (l * (l + 1)));
  return t;
}
constexpr CapBandTable kCapBand = makeCapBandTable();

// Unrolled per order so that every constant folds at compile time. x = cos tau, with 1 - cos tau
// and sin^2 tau passed in because neither can be had from x without cancellation.
template <int Order>
[[gnu::always_inline]] inline void sphereLightOrder(float x, float oneMinusCos, float sinSq,
                                                    const glm::vec3& axis, const glm::vec3& color,
                                                    glm::vec3* out) {
  // z_l sqrt(4pi/(2l+1)) = 2pi int_{cos tau}^1 P_l: the sqrt factors of z_l and of the zonal
  // rotation cancel. Horner in x, one independent chain per band.
  constexpr float twoPi = 2.0f * std::numbers::pi_v<float>;
  glm::vec3 gc[Order];
  gc[0] = (twoPi * oneMinusCos) * color;
#pragma GCC unroll 8
  for (int l = 1; l < Order; ++l) {
    float h = kCapBand.h[l][l - 1];
#pragma GCC unroll 8
    for (int k = l - 2; k >= 0; --k) h = h * x + kCapBand.h[l][k];
    gc[l] = (sinSq * h) * color;
  }
  float y[Order * Order];
  detail::evalUnrolled<Order>(axis.x, axis.y, axis.z, [&y](int k, float v) { y[k] = v; });
  // Unrolled (the loop over k was not): every product and store at a constant offset, y in
  // registers.
#pragma GCC unroll 8
  for (int l = 0; l < Order; ++l)
#pragma GCC unroll 16
    for (int k = l * l; k < (l + 1) * (l + 1); ++k) out[k] = y[k] * gc[l];
}

[[gnu::always_inline]] inline void capLightSwitch(int order, float cosTau, float oneMinusCos,
                                                  float sinSq, const glm::vec3& axis,
                                                  const glm::vec3& color, glm::vec3* out) {
  switch (order) {
  case 1:
    sphereLightOrder<1>(cosTau, oneMinusCos, sinSq, axis, color, out);
    return;
  case 2:
    sphereLightOrder<2>(cosTau, oneMinusCos, sinSq, axis, color, out);
    return;
  case 3:
    sphereLightOrder<3>(cosTau, oneMinusCos, sinSq, axis, color, out);
    return;
  case 4:
    sphereLightOrder<4>(cosTau, oneMinusCos, sinSq, axis, color, out);
    return;
  default: // 5: the entry points have checked the order
    sphereLightOrder<5>(cosTau, oneMinusCos, sinSq, axis, color, out);
    return;
  }
}

// Cloned for x86-64-v3 (FMA). No exceptions in here (they do not unwind through target_clones'
// dispatch): the entry points check the order.
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void capLightFastImpl(int order, float cosTau, float oneMinusCos, float sinSq,
                      const glm::vec3& axis, const glm::vec3& color, glm::vec3* out) {
  capLightSwitch(order, cosTau, oneMinusCos, sinSq, axis, color, out);
}

} // namespace

void detail::sphereLightFastPortable(int order, const glm::vec3& center, float radius,
                                     const glm::vec3& at, const glm::vec3& color, glm::vec3* out) {
  const glm::vec3 v = center - at;
  const float d2 = glm::dot(v, v);
  const float r2 = radius * radius;
  float cosTau = -1.0f, oneMinusCos = 2.0f, sinSq = 0.0f;
  glm::vec3 axis(0, 0, 1);
  glm::vec3 c = color;
  if (r2 == 0.0f) {
    c = glm::vec3(0.0f); // a point of zero radius emits nothing
  } else if (d2 >= r2) {
    // cos tau = sqrt(1 - r^2/d^2) = sqrt(d^2 - r^2) / d: the two roots run in parallel;
    // sin^2 tau = r^2/d^2 exactly, and 1 - cos tau = sin^2 tau / (1 + cos tau).
    const float invD = 1.0f / std::sqrt(d2);
    cosTau = std::sqrt(d2 - r2) * invD;
    sinSq = r2 * invD * invD;
    oneMinusCos = sinSq / (1.0f + cosTau);
    axis = v * invD;
  }
  capLightFastImpl(order, cosTau, oneMinusCos, sinSq, axis, c, out);
}

namespace {

// Coefficient k of the order-3 basis at (x, y, z), in double at compile time.
constexpr double basisAt(int k, double x, double y, double z) {
  double out[9] = {};
  detail::evalUnrolled<3>(x, y, z, [&out](int i, double v) { out[i] = v; });
  return out[k];
}

// sin^2(tau/2) = (1 - cos tau)/2 for tau in [0, pi], as t Q(t) with t = tau^2: Q of degree 5 fitted
// by Lawson's iteratively reweighted least squares to the smallest maximum error (5.9e-9 in exact
// arithmetic, 2.9e-7 evaluated in float; leading terms 1/4 - t/48 + t^2/1440, Taylor's). No
// range reduction and no call: the half-angle is already in [0, pi].
[[gnu::always_inline]] inline float sinSquaredHalf(float tau) {
  // Estrin's scheme: three levels instead of Horner's five dependent multiply-adds.
  const float t = tau * tau, t2 = t * t, t4 = t2 * t2;
  const float q01 = 2.499999625e-1f - 2.083325897e-2f * t;
  const float q23 = 6.94395299e-4f - 1.238582163e-5f * t;
  const float q45 = 1.354674064e-7f - 8.645298609e-10f * t;
  return (q01 + t2 * q23 + t4 * q45) * t;
}

} // namespace

PRTLIGHT_AVX512_BEGIN
namespace {

// Order 3 in one 16-lane pass, for a cap of half-angle tau (u = sin^2(tau/2)) about an axis d of
// any non-zero length: l_lm = k_l y_lm(d/|d|) c, with
//   k_0 = 2 pi (1 - x) = 4 pi u,  k_1 = pi (1 - x^2) = 4 pi u (1 - u),  k_2 = pi x (1 - x^2)
//   = k_1 (1 - 2u)   (x = cos tau = 1 - 2u; sphereLightOrder's Legendre sums),
// and y_lm(d/|d|) = y_lm(d) / |d|^l for the basis written homogeneous (y_20 = K (2z^2 - x^2 -
// y^2)), so the direction is never normalised: band l takes the factor k_l s^l, s = 1/|d|. Lane k
// holds y_k k_l s^l; the 27 interleaved outputs (3k + channel) are two permutes of it times two
// permutes of the colour, one full and one 11-lane masked store.
// noinline: a -march=native build inlined its calls with constant arguments (zero radius, inside)
// into sphereLightFast, whose frame then took a 64-byte-aligned stack on every call.
[[gnu::noinline]] void capLightOrder3Avx512(const glm::vec3& dir, float u, const glm::vec3& color,
                                            glm::vec3* out) {
  // The normalisations, read off evalUnrolled (sh_bands.hpp) at compile time: y_00, y_10 at +z,
  // y_2-2 at x = y = 1, -y_20 at z = 0 and y_22 at +x.
  constexpr float k0 = float(basisAt(0, 0, 0, 1)), k1 = float(basisAt(2, 0, 0, 1)),
                  k2 = float(basisAt(4, 1, 1, 0)), k20 = float(-basisAt(6, 0, 0, 0)),
                  k22 = float(basisAt(8, 1, 0, 0));
  constexpr float fourPi = 4.0f * std::numbers::pi_v<float>;
  const float d2 = glm::dot(dir, dir);
  const float s = 1.0f / std::sqrt(d2);
  const float b0 = fourPi * u, b1 = b0 * (1.0f - u) * s, b2 = b1 * (1.0f - 2.0f * u) * s;
  const __m512 band =
      _mm512_mask_mov_ps(_mm512_mask_mov_ps(_mm512_set1_ps(b0), 0x000E, _mm512_set1_ps(b1)), 0x01F0,
                         _mm512_set1_ps(b2));
  // v = (x, y, z, 1, ...): products of two of its lanes give 1, y, z, x, xy, yz, x^2, xz, x^2.
  const __m512 v = _mm512_mask_loadu_ps(_mm512_set1_ps(1.0f), 0x0007, &dir.x);
  const __m512 a =
      _mm512_permutexvar_ps(_mm512_setr_epi32(3, 1, 2, 0, 0, 1, 0, 0, 0, 3, 3, 3, 3, 3, 3, 3), v);
  const __m512 b =
      _mm512_permutexvar_ps(_mm512_setr_epi32(3, 3, 3, 3, 1, 2, 0, 2, 0, 3, 3, 3, 3, 3, 3, 3), v);
  const __m512 ka = _mm512_setr_ps(k0, -k1, k1, -k1, k2, -k2, -k20, -k2, k22, 0, 0, 0, 0, 0, 0, 0);
  const __m512 ky = _mm512_setr_ps(0, 0, 0, 0, 0, 0, -k20, 0, -k22, 0, 0, 0, 0, 0, 0, 0);
  const __m512 kz = _mm512_setr_ps(0, 0, 0, 0, 0, 0, 2.0f * k20, 0, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512 basis =
      _mm512_fmadd_ps(ka, _mm512_mul_ps(a, b),
                      _mm512_fmadd_ps(ky, _mm512_set1_ps(dir.y * dir.y),
                                      _mm512_mul_ps(kz, _mm512_set1_ps(dir.z * dir.z))));
  const __m512 scaled = _mm512_mul_ps(basis, band);
  const __m512 rgb = _mm512_maskz_loadu_ps(0x0007, &color.x);
  // Output n = 3k + c takes lane k of `scaled` and lane c of `rgb`.
  const __m512 lo =
      _mm512_mul_ps(_mm512_permutexvar_ps(
                        _mm512_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5), scaled),
                    _mm512_permutexvar_ps(
                        _mm512_setr_epi32(0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0), rgb));
  const __m512 hi =
      _mm512_mul_ps(_mm512_permutexvar_ps(
                        _mm512_setr_epi32(5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8, 8, 8, 8, 8, 8), scaled),
                    _mm512_permutexvar_ps(
                        _mm512_setr_epi32(1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 0, 0, 0, 0), rgb));
  float* o = &out[0].x;
  _mm512_storeu_ps(o, lo);
  _mm512_mask_storeu_ps(o + 16, 0x07FF, hi);
}

} // namespace
PRTLIGHT_AVX512_END

// Cloned, with the kernels inlined into each clone, for the polynomial's FMAs: in the default
// build's x86-64 code they were separate multiplies and adds, and order 5 was 1.07x slower than
// with cosf's FMA build. No exceptions in here (discLightFast checks the order).
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void detail::discLightFastPortable(int order, const glm::vec3& dir, float halfAngle,
                                   const glm::vec3& color, glm::vec3* out) {
  const float tau = std::clamp(halfAngle, 0.0f, std::numbers::pi_v<float>);
  const glm::vec3 axis = dir * (1.0f / std::sqrt(glm::dot(dir, dir)));
  const float u = sinSquaredHalf(tau); // 1 - cos tau = 2u, sin^2 tau = 4u(1 - u)
  capLightSwitch(order, 1.0f - 2.0f * u, 2.0f * u, 4.0f * u * (1.0f - u), axis, color, out);
}

void discLightFast(int order, const glm::vec3& dir, float halfAngle, const glm::vec3& color,
                   glm::vec3* out) {
  if (order < 1 || order > 5) throw Error("discLightFast supports orders 1..5");
  if (order == 3 && detail::kHasAvx512) {
    const float tau = std::clamp(halfAngle, 0.0f, std::numbers::pi_v<float>);
    return capLightOrder3Avx512(dir, sinSquaredHalf(tau), color, out);
  }
  detail::discLightFastPortable(order, dir, halfAngle, color, out);
}

void sphereLightFast(int order, const glm::vec3& center, float radius, const glm::vec3& at,
                     const glm::vec3& color, glm::vec3* out) {
  if (order < 1 || order > 5) throw Error("sphereLightFast supports orders 1..5");
  if (order != 3 || !detail::kHasAvx512)
    return detail::sphereLightFastPortable(order, center, radius, at, color, out);
  const glm::vec3 v = center - at;
  const float d2 = glm::dot(v, v), r2 = radius * radius;
  if (r2 == 0.0f) // a point of zero radius emits nothing
    return capLightOrder3Avx512(glm::vec3(0, 0, 1), 0.0f, color, out);
  if (!(d2 >= r2)) // inside: the whole sphere, about any axis (only band 0 is non-zero)
    return capLightOrder3Avx512(glm::vec3(0, 0, 1), 1.0f, color, out);
  // u = (1 - cos tau)/2 with cos tau = sqrt(1 - r^2/d^2), written without the cancellation.
  const float ratio = r2 / d2;
  const float u = ratio / (2.0f * (1.0f + std::sqrt(1.0f - ratio)));
  capLightOrder3Avx512(v, u, color, out);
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
