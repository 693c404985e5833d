#include <prtlight/sh/sh.hpp>

#include <prtlight/core/error.hpp>

#include "core/internal/simd_dispatch.hpp"
#include "sh/internal/sh_bands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <immintrin.h>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

// Lambdas that take vectors by value are always inlined: one left out of line would be compiled
// for the default target and take its arguments by another ABI than an AVX-512 caller passes.
#define PRTLIGHT_BASIS_INLINE __attribute__((always_inline))

namespace prtlight {

void checkOrder(int order) {
  if (order < 1 || order > kMaxOrder)
    throw Error("SH order " + std::to_string(order) + " is out of range (1.." +
                std::to_string(kMaxOrder) + ")");
}

glm::dvec3 unitDirection(const glm::dvec3& dir, const char* what) {
  const double len = glm::length(dir);
  if (!std::isfinite(len) || len < 1e-300)
    throw Error(std::string(what) + " must be a finite, non-zero vector");
  return dir / len;
}

namespace {

using detail::evalUnrolled;

// Recurrence constants for the normalised associated Legendre functions, with the s^m factor
// taken out (Q_l^m = Pbar_l^m / sin^m theta) so that no trigonometry or division is needed:
//   Q_m^m     = -sqrt((2m+1)/(2m)) Q_{m-1}^{m-1},  Q_0^0 = 1/sqrt(4 pi)
//   Q_{m+1}^m = sqrt(2m+3) z Q_m^m
//   Q_l^m     = a_lm (z Q_{l-1}^m - b_lm Q_{l-2}^m)
//   a_lm = sqrt((4l^2-1)/(l^2-m^2)),  b_lm = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1))
// and y_lm = sqrt2 Q_l^m Re((x+iy)^m), y_l,-m = sqrt2 Q_l^m Im((x+iy)^m), y_l0 = Q_l^0.
struct LegendreTable {
  double diag[kMaxOrder];          // Q_m^m
  double a[kMaxOrder * kMaxOrder]; // indexed l*kMaxOrder+m
  double b[kMaxOrder * kMaxOrder];
  LegendreTable() {
    diag[0] = 0.5 / std::sqrt(std::numbers::pi);
    for (int m = 1; m < kMaxOrder; ++m)
      diag[m] = -std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * diag[m - 1];
    for (int l = 0; l < kMaxOrder; ++l)
      for (int m = 0; m < l; ++m) {
        const double l2 = double(l) * l, m2 = double(m) * m, lm1 = double(l - 1) * (l - 1);
        a[l * kMaxOrder + m] = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        b[l * kMaxOrder + m] = l >= 2 ? std::sqrt((lm1 - m2) / (4.0 * lm1 - 1.0)) : 0.0;
      }
  }
};

const LegendreTable& legendreTable() {
  static const LegendreTable table;
  return table;
}

template <class T> void evalBasisGeneral(int order, const glm::vec<3, T>& d, T* out) {
  const LegendreTable& t = legendreTable();
  const T sqrt2 = T(std::numbers::sqrt2);
  T re = 1, im = 0; // (x + i y)^m
  for (int m = 0; m < order; ++m) {
    auto store = [&](int l, T q) {
      if (m == 0) {
        out[shIndex(l, 0)] = q;
      } else {
        out[shIndex(l, m)] = sqrt2 * q * re;
        out[shIndex(l, -m)] = sqrt2 * q * im;
      }
    };
    T q2 = 0, q1 = T(t.diag[m]); // Q_{l-2}^m, Q_{l-1}^m
    store(m, q1);
    if (m + 1 < order) {
      const T q = T(std::sqrt(2.0 * m + 3.0)) * d.z * q1;
      store(m + 1, q);
      q2 = q1;
      q1 = q;
    }
    for (int l = m + 2; l < order; ++l) {
      const T q = T(t.a[l * kMaxOrder + m]) * (d.z * q1 - T(t.b[l * kMaxOrder + m]) * q2);
      store(l, q);
      q2 = q1;
      q1 = q;
    }
    const T nre = re * d.x - im * d.y;
    im = re * d.y + im * d.x;
    re = nre;
  }
}

template <int Order> inline void evalUnrolledTo(const glm::vec3& d, float* out) {
  evalUnrolled<Order>(d.x, d.y, d.z, [out](int k, float v) { out[k] = v; });
}

// Directions go through a small tile first: with a power-of-two count the order^2 output rows are
// a multiple of 4 KiB apart, and writing them one element at a time thrashes the L1 sets.
template <int Order, class V>
[[gnu::always_inline]] inline void batchUnrolled(std::size_t n, const float* __restrict x,
                                                 const float* __restrict y,
                                                 const float* __restrict z, float* __restrict out) {
  constexpr std::size_t kTile = 64, kV = sizeof(V) / sizeof(float);
  alignas(64) float tile[Order * Order][kTile];
  std::size_t i0 = 0;
  for (; i0 + kTile <= n; i0 += kTile) {
    // kV directions at a time in GCC's vector type, so that the loop is vector code in every
    // build (AVX in the x86-64-v3 clone or under -march, SSE pairs otherwise; 16 lanes in the
    // AVX-512 build) whatever the auto-vectoriser's cost model decides.
    for (std::size_t i = 0; i < kTile; i += kV) {
      V xs, ys, zs;
      std::memcpy(&xs, x + i0 + i, sizeof xs);
      std::memcpy(&ys, y + i0 + i, sizeof ys);
      std::memcpy(&zs, z + i0 + i, sizeof zs);
      // always_inline: out of line, a lambda is compiled for the default target.
      evalUnrolled<Order>(xs, ys, zs, [&tile, i](int k, V v) PRTLIGHT_BASIS_INLINE {
        std::memcpy(&tile[k][i], &v, sizeof v);
      });
    }
    for (int k = 0; k < Order * Order; ++k) std::memcpy(out + k * n + i0, tile[k], sizeof tile[k]);
  }
  for (std::size_t i = i0; i < n; ++i)
    evalUnrolled<Order>(x[i], y[i], z[i], [out, i, n](int k, float v) { out[k * n + i] = v; });
}

template <class V>
[[gnu::always_inline]] inline void batchAnyOrder(int order, std::size_t n, const float* x,
                                                 const float* y, const float* z, float* out) {
  switch (order) {
  case 2:
    return batchUnrolled<2, V>(n, x, y, z, out);
  case 3:
    return batchUnrolled<3, V>(n, x, y, z, out);
  case 4:
    return batchUnrolled<4, V>(n, x, y, z, out);
  case 5:
    return batchUnrolled<5, V>(n, x, y, z, out);
  default:
    return;
  }
}

PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void batchPortable(int order, std::size_t n, const float* x, const float* y, const float* z,
                   float* out) {
  batchAnyOrder<detail::Float8>(order, n, x, y, z, out);
}

// 16-float vectors where the CPU has AVX-512, in the default build and in a -march=native one
// alike. The 8-float loop compiled with AVX-512 enabled (the native build, or this region) ran
// 1.5x slower at order 5 than the x86-64-v3 clone on an AVX-512 machine (docs/benchmarks.md);
// this one runs the same in both builds.
PRTLIGHT_AVX512_BEGIN
void batchAvx512(int order, std::size_t n, const float* x, const float* y, const float* z,
                 float* out) {
  batchAnyOrder<detail::Float16>(order, n, x, y, z, out);
}
PRTLIGHT_AVX512_END

void batchDispatch(int order, std::size_t n, const float* x, const float* y, const float* z,
                   float* out) {
  if (detail::kHasAvx512)
    batchAvx512(order, n, x, y, z, out);
  else
    batchPortable(order, n, x, y, z, out);
}

} // namespace

void evalBasis(int order, const glm::dvec3& dir, double* out) {
  evalBasisGeneral(order, dir, out);
}
void evalBasis(int order, const glm::vec3& dir, float* out) {
  evalBasisGeneral(order, dir, out);
}

namespace {

// The single-direction basis of orders 3 and 5 in whole AVX-512 vectors (two stores, not 25
// scalar ones), from the factored form of evalUnrolled: y_k = P_k(z) T_k(x, y), with T_k one of
// 1, C_m, S_m (C_m + i S_m = (x + iy)^m; m = 0, m > 0 and m < 0) and P_k of degree <= 4 in z.
// The P_k are read off evalUnrolled at compile time, so that its constants stay the only copy:
// at (x, y) = (0.8, 0.6) no T_k vanishes, and P_k at z = 0, +-1, +-2 fixes its five coefficients
// (even and odd parts: a0 = P(0); a2 + a4 = (P(1) + P(-1))/2 - a0, 4 a2 + 16 a4 likewise at 2).
struct FactoredBasis {
  // Lane of T_k in (x, y, C2, S2, C3, S3, C4, S4 | 1): 16 picks the constant of the second source.
  alignas(64) std::int32_t trig[32] = {};
  alignas(64) float poly[5][32] = {}; // P_k(z) = sum_j poly[j][k] z^j
};
constexpr int trigLane(int l, int m) {
  if (m == 0) return 16;
  const int a = m > 0 ? m : -m;
  return a == 1 ? (m > 0 ? 0 : 1) : 2 * (a - 2) + 2 + (m > 0 ? 0 : 1);
}
constexpr FactoredBasis makeFactoredBasis() {
  FactoredBasis f;
  double c[5] = {1, 0.8, 0, 0, 0}, sn[5] = {0, 0.6, 0, 0, 0};
  for (int m = 2; m < 5; ++m) {
    c[m] = c[m - 1] * 0.8 - sn[m - 1] * 0.6;
    sn[m] = c[m - 1] * 0.6 + sn[m - 1] * 0.8;
  }
  double at[5][25] = {};
  constexpr double zs[5] = {0, 1, -1, 2, -2};
  for (int j = 0; j < 5; ++j)
    detail::evalUnrolled<5>(0.8, 0.6, zs[j], [&at, j](int k, double v) { at[j][k] = v; });
  for (int l = 0; l < 5; ++l)
    for (int m = -l; m <= l; ++m) {
      const int k = l * (l + 1) + m, a = m > 0 ? m : -m;
      const double t = m == 0 ? 1.0 : m > 0 ? c[a] : sn[a];
      double p[5];
      for (int j = 0; j < 5; ++j) p[j] = at[j][k] / t;
      const double e1 = (p[1] + p[2]) / 2 - p[0], e2 = (p[3] + p[4]) / 2 - p[0];
      const double o1 = (p[1] - p[2]) / 2, o2 = (p[3] - p[4]) / 2;
      const double a4 = (e2 - 4 * e1) / 12, a3 = (o2 - 2 * o1) / 6;
      const double coeff[5] = {p[0], o1 - a3, e1 - a4, a3, a4};
      for (int j = 0; j < 5; ++j) f.poly[j][k] = float(coeff[j]);
      f.trig[k] = trigLane(l, m);
    }
  return f;
}
constexpr FactoredBasis kFactoredBasis = makeFactoredBasis();

} // namespace

PRTLIGHT_AVX512_BEGIN
namespace {

template <int Order> void basisAvx512(const glm::vec3& d, float* out) {
  static_assert(Order == 3 || Order == 5);
  const __m128 v = _mm_maskz_loadu_ps(0x7, &d.x); // (x, y, z, 0)
  // (x + iy)^m for m = 2, 3, 4 as (C, S) pairs: a complex product is one multiply and one
  // fmaddsub of duplicated lanes.
  auto times = [](__m128 a, __m128 b) __attribute__((always_inline)) {
    return _mm_fmaddsub_ps(_mm_moveldup_ps(a), b,
                           _mm_mul_ps(_mm_movehdup_ps(a), _mm_shuffle_ps(b, b, 0xB1)));
  };
  const __m128 z1 = v, z2 = times(z1, z1);
  __m512 trig;
  if constexpr (Order == 5) {
    const __m128 z3 = times(z2, z1), z4 = times(z2, z2);
    trig =
        _mm512_insertf32x4(_mm512_castps128_ps512(_mm_movelh_ps(z1, z2)), _mm_movelh_ps(z3, z4), 1);
  } else {
    trig = _mm512_castps128_ps512(_mm_movelh_ps(z1, z2));
  }
  const __m512 zz = _mm512_set1_ps(_mm_cvtss_f32(_mm_movehl_ps(v, v)));
  const __m512 one = _mm512_set1_ps(1.0f);
  constexpr int kVectors = Order == 5 ? 2 : 1;
  constexpr int kDegree = Order - 1;
#pragma GCC unroll 2
  for (int r = 0; r < kVectors; ++r) {
    __m512 p = _mm512_load_ps(kFactoredBasis.poly[kDegree] + 16 * r);
#pragma GCC unroll 4
    for (int j = kDegree - 1; j >= 0; --j)
      p = _mm512_fmadd_ps(p, zz, _mm512_load_ps(kFactoredBasis.poly[j] + 16 * r));
    const __m512 t =
        _mm512_permutex2var_ps(trig, _mm512_load_si512(kFactoredBasis.trig + 16 * r), one);
    const int n = Order * Order - 16 * r;
    _mm512_mask_storeu_ps(out + 16 * r, n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1),
                          _mm512_mul_ps(p, t));
  }
}

} // namespace
PRTLIGHT_AVX512_END

void detail::evalBasisPortable(int order, float x, float y, float z, float* out) {
  const glm::vec3 d(x, y, z);
  switch (order) {
  case 2:
    return evalUnrolledTo<2>(d, out);
  case 3:
    return evalUnrolledTo<3>(d, out);
  case 4:
    return evalUnrolledTo<4>(d, out);
  default:
    return evalUnrolledTo<5>(d, out);
  }
}

void evalBasis2(const glm::vec3& d, float* out) {
  evalUnrolledTo<2>(d, out);
}
void evalBasis3(const glm::vec3& d, float* out) {
  if (detail::kHasAvx512) return basisAvx512<3>(d, out);
  evalUnrolledTo<3>(d, out);
}
void evalBasis4(const glm::vec3& d, float* out) {
  evalUnrolledTo<4>(d, out);
}
void evalBasis5(const glm::vec3& d, float* out) {
  if (detail::kHasAvx512) return basisAvx512<5>(d, out);
  evalUnrolledTo<5>(d, out);
}

void evalBasisFast(int order, const glm::vec3& d, float* out) {
  switch (order) {
  case 1:
    out[0] = 0.28209479177387814f;
    return;
  case 2:
    evalUnrolledTo<2>(d, out);
    return;
  case 3:
    evalUnrolledTo<3>(d, out);
    return;
  case 4:
    evalUnrolledTo<4>(d, out);
    return;
  case 5:
    evalUnrolledTo<5>(d, out);
    return;
  default:
    evalBasis(order, d, out);
  }
}

void evalBasisBatch(int order, std::size_t count, const float* x, const float* y, const float* z,
                    float* out) {
  if (order >= 2 && order <= 5) {
    batchDispatch(order, count, x, y, z, out);
    return;
  }
  std::vector<float> tmp(coeffCount(order));
  for (std::size_t i = 0; i < count; ++i) {
    evalBasisFast(order, glm::vec3(x[i], y[i], z[i]), tmp.data());
    for (int k = 0; k < coeffCount(order); ++k) out[k * count + i] = tmp[k];
  }
}

void legendreP(int n, double x, double* out) {
  if (n <= 0) return;
  out[0] = 1.0;
  if (n > 1) out[1] = x;
  for (int l = 2; l < n; ++l) out[l] = ((2 * l - 1) * x * out[l - 1] - (l - 1) * out[l - 2]) / l;
}

} // namespace prtlight

namespace prtlight {

namespace {

// Forward-mode dual numbers over R^3: the unrolled polynomials evaluated on (value, gradient)
// pairs give y_i and the gradient of their polynomial extension in one pass.
struct Dual3 {
  double v = 0.0;
  glm::dvec3 d{0.0};
};
Dual3 operator+(Dual3 a, Dual3 b) {
  return {a.v + b.v, a.d + b.d};
}
Dual3 operator-(Dual3 a, Dual3 b) {
  return {a.v - b.v, a.d - b.d};
}
Dual3 operator*(Dual3 a, Dual3 b) {
  return {a.v * b.v, a.v * b.d + b.v * a.d};
}
Dual3 operator*(double s, Dual3 a) {
  return {s * a.v, s * a.d};
}
Dual3 operator+(Dual3 a, double s) {
  return {a.v + s, a.d};
}
Dual3 operator-(Dual3 a, double s) {
  return {a.v - s, a.d};
}

} // namespace

namespace detail {
template <> struct ScalarOf<Dual3> { using type = double; };
template <> struct Zero<Dual3> {
  static Dual3 value() { return {}; }
};
} // namespace detail

void evalBasisGradient(int order, const glm::dvec3& dirIn, double* y, glm::dvec3* grad) {
  if (order < 1 || order > 5) throw Error("basis gradients are available for orders 1..5");
  const glm::dvec3 w = unitDirection(dirIn);
  const Dual3 x{w.x, {1, 0, 0}}, yy{w.y, {0, 1, 0}}, z{w.z, {0, 0, 1}};
  auto store = [&](int k, Dual3 v) {
    y[k] = v.v;
    grad[k] = v.d - glm::dot(v.d, w) * w; // tangential: independent of the extension
  };
  switch (order) {
  case 1:
    detail::evalUnrolled<1>(x, yy, z, store);
    break;
  case 2:
    detail::evalUnrolled<2>(x, yy, z, store);
    break;
  case 3:
    detail::evalUnrolled<3>(x, yy, z, store);
    break;
  case 4:
    detail::evalUnrolled<4>(x, yy, z, store);
    break;
  default:
    detail::evalUnrolled<5>(x, yy, z, store);
    break;
  }
}

} // namespace prtlight
