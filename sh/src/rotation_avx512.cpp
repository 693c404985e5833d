// The AVX-512 SH rotation (orders 2-8): the zxzxz factorisation of rotation.cpp with each group of
// whole bands in one 16-lane register, coefficients in their storage order. An x quarter-turn is
// one broadcast and one multiply-add per coefficient (its column, a compile-time table); a
// z-rotation is a lane permutation to the (m, -m) partner and two multiply-adds with cos/sin of
// |m| times the angle, gathered from the angle tables by one two-source permute each.
#include "sh/internal/rotation_avx512.hpp"

#include "core/internal/simd_dispatch.hpp"
#include "sh/internal/rotation_kernels.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>

#include <immintrin.h>

namespace prtlight::detail {

namespace {

// Whole bands per register: bands 0-3 fill 16 lanes; bands 4, 5, 6, 7 take one each.
constexpr int kRegisters = 5;
constexpr int kRegisterStart[kRegisters + 1] = {0, 16, 25, 36, 49, 64};

constexpr int bandOf(int k) {
  int l = 0;
  while ((l + 1) * (l + 1) <= k) ++l;
  return l;
}

// The x quarter-turn of one register as a sum of permuted products, X v = sum_k d_k * v[p_k]:
// its non-zeros, coloured so that no row or column has a colour twice (greedy edge colouring of
// the bipartite row/column graph), give one (p_k, d_k) per colour. A band has at most
// ceil((l + 1) / 2) non-zeros in a row, so a register needs 2-5 terms, not 16 broadcasts.
constexpr int kMaxTerms = 8;
struct PermutedTerms {
  int count = 0;
  alignas(64) std::int32_t index[kMaxTerms][16] = {};
  alignas(64) float factor[kMaxTerms][16] = {};
};

struct LaneTables {
  PermutedTerms x[kRegisters], xt[kRegisters];
  // Per register: lane of the (l, -m) partner; index of cos |m| angle in the [cLo | cHi] tables
  // (4 |m| + angle, angle 0 = alpha, 1 = beta, 2 = gamma); sign bit of the sine term (applied to
  // the sines once per angle: on the permuted data it sat on the coefficients' chain three times;
  // 1-4 % faster, alternating runs on an AMD EPYC).
  alignas(64) std::int32_t partner[kRegisters][16];
  alignas(64) std::int32_t trigIndex[3][kRegisters][16];
  alignas(64) std::int32_t sineFlip[kRegisters][16];
};

constexpr LaneTables makeLaneTables() {
  LaneTables t{};
  for (int r = 0; r < kRegisters; ++r) {
    const int start = kRegisterStart[r], end = kRegisterStart[r + 1];
    for (int lane = 0; lane < 16; ++lane) {
      const int k = start + lane;
      t.partner[r][lane] = lane;
      for (int a = 0; a < 3; ++a) t.trigIndex[a][r][lane] = a; // |m| = 0: cos 1, sin 0
      t.sineFlip[r][lane] = 0;
      if (k >= end) continue;
      const int l = bandOf(k), m = k - l * (l + 1);
      t.partner[r][lane] = l * (l + 1) - m - start;
      for (int a = 0; a < 3; ++a) t.trigIndex[a][r][lane] = 4 * (m < 0 ? -m : m) + a;
      // (a, b) = (+m, -m) rotates to (a c - b s, a s + b c).
      t.sineFlip[r][lane] = m > 0 ? std::int32_t(-2147483647 - 1) : 0;
    }
    for (int transposed = 0; transposed < 2; ++transposed) {
      PermutedTerms& terms = transposed ? t.xt[r] : t.x[r];
      bool rowHas[16][kMaxTerms] = {}, columnHas[16][kMaxTerms] = {};
      for (int c = 0; c < kMaxTerms; ++c)
        for (int lane = 0; lane < 16; ++lane) terms.index[c][lane] = lane;
      for (int i = 0; i < end - start; ++i)
        for (int j = 0; j < end - start; ++j) {
          const int l = bandOf(start + i);
          if (bandOf(start + j) != l) continue;
          const int m = start + i - l * (l + 1), n = start + j - l * (l + 1);
          const double value = transposed ? xQuarterTurnEntry(l, n, m) : xQuarterTurnEntry(l, m, n);
          if (value == 0.0) continue;
          int c = 0;
          while (rowHas[i][c] || columnHas[j][c]) ++c; // kMaxTerms is checked below
          rowHas[i][c] = columnHas[j][c] = true;
          terms.index[c][i] = j;
          terms.factor[c][i] = float(value);
          if (c + 1 > terms.count) terms.count = c + 1;
        }
    }
  }
  return t;
}

constexpr LaneTables kLanes = makeLaneTables();
static_assert(kLanes.x[4].count < kMaxTerms && kLanes.xt[4].count < kMaxTerms,
              "the colouring stays within kMaxTerms");

constexpr int registersFor(int order) {
  int r = 0;
  while (r < kRegisters && kRegisterStart[r] < order * order) ++r;
  return r;
}
constexpr int registerLength(int order, int r) {
  return std::min(order * order, kRegisterStart[r + 1]) - kRegisterStart[r];
}

// Everything from here to pop_options may use AVX-512; it is reached only after kHasAvx512.
PRTLIGHT_AVX512_BEGIN
// GCC 12 reports the permute intrinsics' own undefined pass-through operand as uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#define PRTLIGHT_AVX512 [[gnu::always_inline]] inline

// cos/sin of m alpha, m beta, m gamma in lanes 4m .. 4m+2 of [lo | hi] (m < 8).
struct AngleTables {
  __m512 cLo, cHi, sLo, sHi;
};

// 1/sqrt(x) from the 14-bit estimate and one Newton step (about 23 bits), without the latency of
// a square root and a division.
PRTLIGHT_AVX512 float reciprocalSqrt(float x) {
  const float y = _mm_cvtss_f32(_mm_rsqrt14_ss(_mm_setzero_ps(), _mm_set_ss(x)));
  return y * (1.5f - 0.5f * x * y * y);
}

PRTLIGHT_AVX512 AngleTables angleTables(const EulerCosSin<float>& e, int bands) {
  // Powers of z = (cos, sin) for the three angles at once, by squaring: depth 3 up to z^7.
  auto mul = [](__m128 ac, __m128 as, __m128 bc, __m128 bs, __m128& c, __m128& s) {
    c = _mm_fmsub_ps(ac, bc, _mm_mul_ps(as, bs));
    s = _mm_fmadd_ps(ac, bs, _mm_mul_ps(as, bc));
  };
  __m128 c[8], s[8];
  c[0] = _mm_set1_ps(1.0f);
  s[0] = _mm_setzero_ps();
  c[1] = _mm_setr_ps(e.ca, e.cb, e.cg, 0.0f);
  s[1] = _mm_setr_ps(e.sa, e.sb, e.sg, 0.0f);
  for (int m = 4; m < 8; ++m) c[m] = s[m] = _mm_setzero_ps();
  mul(c[1], s[1], c[1], s[1], c[2], s[2]);
  mul(c[2], s[2], c[1], s[1], c[3], s[3]);
  if (bands > 4) mul(c[2], s[2], c[2], s[2], c[4], s[4]);
  if (bands > 5) {
    mul(c[4], s[4], c[1], s[1], c[5], s[5]);
    mul(c[4], s[4], c[2], s[2], c[6], s[6]);
    mul(c[4], s[4], c[3], s[3], c[7], s[7]);
  }
  auto pack = [](const __m128* v) { // two levels of inserts, not a chain of three
    const __m256 lo = _mm256_insertf128_ps(_mm256_castps128_ps256(v[0]), v[1], 1);
    const __m256 hi = _mm256_insertf128_ps(_mm256_castps128_ps256(v[2]), v[3], 1);
    return _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1);
  };
  AngleTables t;
  t.cLo = pack(c);
  t.sLo = pack(s);
  t.cHi = bands > 4 ? pack(c + 4) : _mm512_setzero_ps();
  t.sHi = bands > 4 ? pack(s + 4) : _mm512_setzero_ps();
  return t;
}

// The tables straight from R, with the normalisation off the critical path. Normalising the three
// bases first (eulerCosSin with a reciprocal square root, then angleTables) had put the square
// root, its Newton step and the powers in one chain: with inv = 1 in its place, order 5 took
// 14.8 ns against 19.8 (BM_RotateFast, AMD EPYC), and with the whole tables precomputed 8.6 ns.
// Here alpha's base (r02, r12) and gamma's (-r20, r21) have length sb = sin beta, so their m-th
// powers are sb^m (cos, sin)(m angle), scaled by inv^m afterwards (inv = 1/sb, computed beside
// the products). beta's base is held as a + i sb b with (a, b) = (cos beta, 1); its product rule
// takes q = sb^2 into the b d term, so that its powers are (cos m beta, sin m beta / sb) and only
// the sines are scaled, by sb. R is taken to be a rotation (r22^2 + sb^2 = 1), not renormalised as
// on the portable path; near beta = 0 or pi it takes eulerCosSin's branch.
PRTLIGHT_AVX512 AngleTables angleTablesFast(const glm::mat3& R, int bands) {
  const float r02 = R[2][0], r12 = R[2][1], r22 = R[2][2];
  const float sb2 = r02 * r02 + r12 * r12;
  if (!(sb2 > 1e-10f))
    return angleTables(eulerCosSin(R), bands); // beta near 0 or pi, or not finite
  struct Power {
    __m128 c, s, qs; // qs = q s
  };
  auto mul = [](const Power& a, const Power& b) {
    return Power{_mm_fmsub_ps(a.c, b.c, _mm_mul_ps(a.qs, b.s)),
                 _mm_fmadd_ps(a.c, b.s, _mm_mul_ps(a.s, b.c)),
                 _mm_fmadd_ps(a.c, b.qs, _mm_mul_ps(a.qs, b.c))};
  };
  Power p[8];
  p[0] = {_mm_set1_ps(1.0f), _mm_setzero_ps(), _mm_setzero_ps()};
  p[1].c = _mm_setr_ps(r02, r22, -R[0][2], 0.0f);
  p[1].s = _mm_setr_ps(r12, 1.0f, R[1][2], 0.0f);
  p[1].qs = _mm_mul_ps(_mm_setr_ps(1.0f, sb2, 1.0f, 0.0f), p[1].s);
  for (int m = 4; m < 8; ++m) p[m] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  p[2] = mul(p[1], p[1]);
  p[3] = mul(p[2], p[1]);
  if (bands > 4) p[4] = mul(p[2], p[2]);
  if (bands > 5) {
    p[5] = mul(p[4], p[1]);
    p[6] = mul(p[4], p[2]);
    p[7] = mul(p[4], p[3]);
  }
  auto pack = [&p](int m0, __m128 Power::*part) {
    const __m256 lo = _mm256_insertf128_ps(_mm256_castps128_ps256(p[m0].*part), p[m0 + 1].*part, 1);
    const __m256 hi =
        _mm256_insertf128_ps(_mm256_castps128_ps256(p[m0 + 2].*part), p[m0 + 3].*part, 1);
    return _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1);
  };
  // Lane 4m + angle of [lo | hi] takes inv^m (bit 0 of m: lanes 4-7 and 12-15; bit 1: 8-15; hi
  // adds inv^4); beta's lanes (4m + 1) take 1 for the cosines and sb for the sines.
  const float inv = reciprocalSqrt(sb2);
  // inv^2 by its own division, beside the reciprocal square root rather than after it.
  const __m512 one = _mm512_set1_ps(1.0f), b1 = _mm512_set1_ps(inv),
               b2 = _mm512_set1_ps(1.0f / sb2);
  const __m512 wLo =
      _mm512_mul_ps(_mm512_mask_mov_ps(one, 0xF0F0, b1), _mm512_mask_mov_ps(one, 0xFF00, b2));
  const __m512 wHi = _mm512_mul_ps(wLo, _mm512_mul_ps(b2, b2));
  const __m512 sb = _mm512_set1_ps(sb2 * inv);
  constexpr __mmask16 kBeta = 0x2222;
  AngleTables t;
  t.cLo = _mm512_mul_ps(pack(0, &Power::c), _mm512_mask_mov_ps(wLo, kBeta, one));
  t.sLo = _mm512_mul_ps(pack(0, &Power::s), _mm512_mask_mov_ps(wLo, kBeta, sb));
  t.cHi = bands > 4 ? _mm512_mul_ps(pack(4, &Power::c), _mm512_mask_mov_ps(wHi, kBeta, one))
                    : _mm512_setzero_ps();
  t.sHi = bands > 4 ? _mm512_mul_ps(pack(4, &Power::s), _mm512_mask_mov_ps(wHi, kBeta, sb))
                    : _mm512_setzero_ps();
  return t;
}

// The z-rotation factors of one register for one angle: v' = v cos + partner(v) sin, the sines
// carrying the partner's sign flip (see LaneTables).
struct ZFactors {
  __m512 cosines, sines;
};

PRTLIGHT_AVX512 ZFactors zFactors(const AngleTables& t, int angle, int r) {
  const __m512i index = _mm512_load_si512(kLanes.trigIndex[angle][r]);
  ZFactors z;
  z.cosines = _mm512_permutex2var_ps(t.cLo, index, t.cHi);
  z.sines = _mm512_xor_ps(_mm512_permutex2var_ps(t.sLo, index, t.sHi),
                          _mm512_castsi512_ps(_mm512_load_si512(kLanes.sineFlip[r])));
  return z;
}

PRTLIGHT_AVX512 __m512 zRotate(__m512 v, const ZFactors& z, int r) {
  const __m512 partner = _mm512_permutexvar_ps(_mm512_load_si512(kLanes.partner[r]), v);
  return _mm512_fmadd_ps(partner, z.sines, _mm512_mul_ps(v, z.cosines));
}

// X v (or X^T v) for register R: one permute and one multiply-add per colour.
template <int R, bool Transposed> PRTLIGHT_AVX512 __m512 xRotate(__m512 v) {
  constexpr const PermutedTerms& terms = Transposed ? kLanes.xt[R] : kLanes.x[R];
  auto term = [&](int k) { return _mm512_permutexvar_ps(_mm512_load_si512(terms.index[k]), v); };
  // Two chains, each started by a multiply (a multiply-add onto zero is a cycle longer).
  static_assert(terms.count >= 2);
  __m512 acc[2] = {_mm512_mul_ps(term(0), _mm512_load_ps(terms.factor[0])),
                   _mm512_mul_ps(term(1), _mm512_load_ps(terms.factor[1]))};
#pragma GCC unroll 8
  for (int k = 2; k < terms.count; ++k)
    acc[k & 1] = _mm512_fmadd_ps(term(k), _mm512_load_ps(terms.factor[k]), acc[k & 1]);
  return _mm512_add_ps(acc[0], acc[1]);
}

template <bool Transposed, int... R>
PRTLIGHT_AVX512 void xRotateAll(__m512* v, std::integer_sequence<int, R...>) {
  ((v[R] = xRotate<R, Transposed>(v[R])), ...);
}

template <int Order> struct Factors {
  static constexpr int kRegs = registersFor(Order);
  ZFactors alpha[kRegs], beta[kRegs], gamma[kRegs];
};

template <int Order> PRTLIGHT_AVX512 Factors<Order> factors(const glm::mat3& R) {
  const AngleTables t = angleTablesFast(R, Order);
  Factors<Order> f;
#pragma GCC unroll 8
  for (int r = 0; r < Factors<Order>::kRegs; ++r) {
    f.alpha[r] = zFactors(t, 0, r);
    f.beta[r] = zFactors(t, 1, r);
    f.gamma[r] = zFactors(t, 2, r);
  }
  return f;
}

// Rz(alpha) X^T Rz(beta) X Rz(gamma) on one channel's registers, in place.
template <int Order> PRTLIGHT_AVX512 void rotateRegisters(const Factors<Order>& f, __m512* a) {
  constexpr int kRegs = Factors<Order>::kRegs;
  constexpr auto kRegSeq = std::make_integer_sequence<int, kRegs>{};
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r) a[r] = zRotate(a[r], f.gamma[r], r);
  xRotateAll<false>(a, kRegSeq);
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r) a[r] = zRotate(a[r], f.beta[r], r);
  xRotateAll<true>(a, kRegSeq);
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r) a[r] = zRotate(a[r], f.alpha[r], r);
}

constexpr __mmask16 laneMask(int n) {
  return n >= 16 ? __mmask16(0xffff) : n <= 0 ? __mmask16(0) : __mmask16((1u << n) - 1u);
}

template <int Order> void rotateFixed(const glm::mat3& R, const float* in, float* out) {
  constexpr int kRegs = Factors<Order>::kRegs;
  const Factors<Order> f = factors<Order>(R);
  __m512 a[kRegs];
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r)
    a[r] = _mm512_maskz_loadu_ps(laneMask(registerLength(Order, r)), in + kRegisterStart[r]);
  rotateRegisters<Order>(f, a);
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r)
    _mm512_mask_storeu_ps(out + kRegisterStart[r], laneMask(registerLength(Order, r)), a[r]);
}

// Interleaved RGB (r0 g0 b0 r1 ...) to and from planar registers: lane i of channel c is float
// 3 i + c of the three registers [p0 | p1 | p2], picked by two two-source permutes.
struct InterleaveTables {
  alignas(64) std::int32_t split[3][2][16]; // channel c: first from (p0, p1), then with p2
  alignas(64) std::int32_t join[3][2][16];  // output register o: first from (r, g), then with b
};
constexpr InterleaveTables makeInterleaveTables() {
  InterleaveTables t{};
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 16; ++i) {
      const int f = 3 * i + c;
      t.split[c][0][i] = f < 32 ? f : 0;
      t.split[c][1][i] = f < 32 ? i : 16 + (f - 32);
    }
  for (int o = 0; o < 3; ++o)
    for (int i = 0; i < 16; ++i) {
      const int f = 16 * o + i, coefficient = f / 3, channel = f % 3;
      t.join[o][0][i] = channel == 0 ? coefficient : channel == 1 ? 16 + coefficient : 0;
      t.join[o][1][i] = channel == 2 ? 16 + coefficient : i;
    }
  return t;
}
constexpr InterleaveTables kInterleave = makeInterleaveTables();

template <int Order> void rotateFixedRgb(const glm::mat3& R, const float* in, float* out) {
  constexpr int kRegs = Factors<Order>::kRegs;
  const Factors<Order> f = factors<Order>(R);
  __m512 rgb[3][kRegs];
  auto index = [](const std::int32_t* p) { return _mm512_load_si512(p); };
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r) {
    const int n = 3 * registerLength(Order, r);
    const float* p = in + 3 * kRegisterStart[r];
    const __m512 p0 = _mm512_maskz_loadu_ps(laneMask(n), p);
    const __m512 p1 = _mm512_maskz_loadu_ps(laneMask(n - 16), p + 16);
    const __m512 p2 = _mm512_maskz_loadu_ps(laneMask(n - 32), p + 32);
    for (int c = 0; c < 3; ++c)
      rgb[c][r] =
          _mm512_permutex2var_ps(_mm512_permutex2var_ps(p0, index(kInterleave.split[c][0]), p1),
                                 index(kInterleave.split[c][1]), p2);
  }
  for (int c = 0; c < 3; ++c) rotateRegisters<Order>(f, rgb[c]);
#pragma GCC unroll 8
  for (int r = 0; r < kRegs; ++r) {
    const int n = 3 * registerLength(Order, r);
    float* p = out + 3 * kRegisterStart[r];
    for (int o = 0; o < 3; ++o) {
      const __m512 v = _mm512_permutex2var_ps(
          _mm512_permutex2var_ps(rgb[0][r], index(kInterleave.join[o][0]), rgb[1][r]),
          index(kInterleave.join[o][1]), rgb[2][r]);
      _mm512_mask_storeu_ps(p + 16 * o, laneMask(n - 16 * o), v);
    }
  }
}

template <bool Rgb>
bool rotateDispatch(int order, const glm::mat3& R, const float* in, float* out) {
  switch (order) {
  case 2:
    Rgb ? rotateFixedRgb<2>(R, in, out) : rotateFixed<2>(R, in, out);
    return true;
  case 3:
    Rgb ? rotateFixedRgb<3>(R, in, out) : rotateFixed<3>(R, in, out);
    return true;
  case 4:
    Rgb ? rotateFixedRgb<4>(R, in, out) : rotateFixed<4>(R, in, out);
    return true;
  case 5:
    Rgb ? rotateFixedRgb<5>(R, in, out) : rotateFixed<5>(R, in, out);
    return true;
  case 6:
    Rgb ? rotateFixedRgb<6>(R, in, out) : rotateFixed<6>(R, in, out);
    return true;
  case 7:
    Rgb ? rotateFixedRgb<7>(R, in, out) : rotateFixed<7>(R, in, out);
    return true;
  case 8:
    Rgb ? rotateFixedRgb<8>(R, in, out) : rotateFixed<8>(R, in, out);
    return true;
  default:
    return false;
  }
}

#pragma GCC diagnostic pop
PRTLIGHT_AVX512_END
#undef PRTLIGHT_AVX512

} // namespace

bool rotateAvx512(int order, const glm::mat3& R, const float* in, float* out) {
  return kHasAvx512 && rotateDispatch<false>(order, R, in, out);
}

bool rotateAvx512Rgb(int order, const glm::mat3& R, const float* in, float* out) {
  return kHasAvx512 && rotateDispatch<true>(order, R, in, out);
}

} // namespace prtlight::detail
