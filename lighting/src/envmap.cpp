#include <prtlight/lighting/envmap.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include "core/internal/simd_dispatch.hpp"
#include "sh/internal/sh_bands.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <utility>

#include "core/internal/parallel_for.hpp"
#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace prtlight {

namespace {

#define PRTLIGHT_INLINE __attribute__((always_inline))

// Row buffers are padded to a multiple of the widest kernel's vector (16 floats, AVX-512).
constexpr int kLanes = 16;
// The lat-long kernel with all Fourier sums of a row in registers covers orders up to this.
constexpr int kFusedMaxOrder = 8;

std::size_t padded(std::size_t n) {
  return (n + kLanes - 1) / kLanes * kLanes;
}

// sum_i a[i] b[i] with kLanes independent partial sums, so the compiler can vectorise the loop
// without reassociating floating-point math. n is a multiple of kLanes.
[[gnu::always_inline]] inline float dot(const float* __restrict a, const float* __restrict b,
                                        std::size_t n) {
  float acc[kLanes] = {};
  for (std::size_t i = 0; i < n; i += kLanes)
    for (int k = 0; k < kLanes; ++k) acc[k] += a[i + k] * b[i + k];
  float s = 0.0f;
  for (int k = 0; k < kLanes; ++k) s += acc[k];
  return s;
}
[[gnu::always_inline]] inline float sum(const float* __restrict a, std::size_t n) {
  float acc[kLanes] = {};
  for (std::size_t i = 0; i < n; i += kLanes)
    for (int k = 0; k < kLanes; ++k) acc[k] += a[i + k];
  float s = 0.0f;
  for (int k = 0; k < kLanes; ++k) s += acc[k];
  return s;
}

// Splits planar RGB out of interleaved pixels, scaled by w; zero-pads to `padTo`.
[[gnu::always_inline]] inline void deinterleave(const float* __restrict px, std::size_t n,
                                                std::size_t padTo, float w, bool zeroNonFinite,
                                                float* __restrict r, float* __restrict g,
                                                float* __restrict b) {
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = px[3 * i] * w;
    g[i] = px[3 * i + 1] * w;
    b[i] = px[3 * i + 2] * w;
  }
  if (zeroNonFinite)
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(r[i])) r[i] = 0.0f;
      if (!std::isfinite(g[i])) g[i] = 0.0f;
      if (!std::isfinite(b[i])) b[i] = 0.0f;
    }
  for (std::size_t i = n; i < padTo; ++i) r[i] = g[i] = b[i] = 0.0f;
}

template <class Body> void forChunks(int chunks, int threads, const Body& body) {
  if (threads == 1 || chunks == 1) {
    for (int c = 0; c < chunks; ++c) body(c);
    return;
  }
#if defined(__SANITIZE_THREAD__)
  detail::parallelFor(0, chunks, body); // see parallel_for.hpp
#else
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 1), [&](const tbb::blocked_range<int>& r) {
      for (int c = r.begin(); c != r.end(); ++c) body(c);
    });
  };
  if (threads > 1) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
#endif
}

// A NaN or Inf texel always reaches the DC sum, so a finite result proves a finite map and the
// (full-pass) count is only taken on failure.
template <class CountFn> void failOnNonFinite(const ShRgb& result, const CountFn& countBad) {
  for (const auto& c : result.coeffs)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) {
      throw Error("environment map has " + std::to_string(countBad()) +
                  " non-finite (NaN/Inf) values; fix the map or skip them explicitly");
    }
}

void checkImage(const Image& map) {
  if (map.width <= 0 || map.height <= 0 ||
      map.rgb.size() != std::size_t(map.width) * map.height * 3)
    throw Error("environment map is empty or malformed");
}

// ---- lat-long ---------------------------------------------------------------------------------

// Rows [row0, row1): accumulates into sums (order^2 x 3 doubles, local frame).
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void latLongRows(const float* band, int bandRow0, int width, int height, int order, int row0,
                 int row1, bool zeroNonFinite, const float* cosTable, const float* sinTable,
                 double* sums) {
  const std::size_t w = width, wp = padded(w);
  std::vector<float> buf(3 * wp);
  float *r = buf.data(), *g = r + wp, *b = g + wp;
  std::vector<double> basis(coeffCount(order));
  std::vector<float> fc(3 * order), fs(3 * order);
  for (int row = row0; row < row1; ++row) {
    const double theta = std::numbers::pi * (row + 0.5) / height;
    const float weight = float(latLongPixelSolidAngle(width, height, row));
    deinterleave(band + std::size_t(row - bandRow0) * w * 3, w, wp, weight, zeroNonFinite, r, g, b);
    // Fourier sums F_m = sum L cos(m phi), G_m = sum L sin(m phi).
    fc[0] = sum(r, wp);
    fc[1] = sum(g, wp);
    fc[2] = sum(b, wp);
    for (int m = 1; m < order; ++m) {
      const float* c = cosTable + m * wp;
      const float* s = sinTable + m * wp;
      fc[3 * m] = dot(r, c, wp);
      fc[3 * m + 1] = dot(g, c, wp);
      fc[3 * m + 2] = dot(b, c, wp);
      fs[3 * m] = dot(r, s, wp);
      fs[3 * m + 1] = dot(g, s, wp);
      fs[3 * m + 2] = dot(b, s, wp);
    }
    // In the local frame (pole = world +Y, phi' = -phi) the basis at (sin t, 0, cos t) gives
    // sqrt2 Q_l^m sin^m t for m > 0 and Q_l^0 for m = 0 (see evalBasis).
    evalBasis(order, glm::dvec3(std::sin(theta), 0.0, std::cos(theta)), basis.data());
    for (int l = 0; l < order; ++l) {
      for (int ch = 0; ch < 3; ++ch) sums[3 * shIndex(l, 0) + ch] += basis[shIndex(l, 0)] * fc[ch];
      for (int m = 1; m <= l; ++m) {
        const double bl = basis[shIndex(l, m)];
        for (int ch = 0; ch < 3; ++ch) {
          sums[3 * shIndex(l, m) + ch] += bl * fc[3 * m + ch];
          sums[3 * shIndex(l, -m) + ch] -= bl * fs[3 * m + ch]; // sin(m phi') = -sin(m phi)
        }
      }
    }
  }
}

using detail::Float16;
using detail::Float8;
template <class V> [[gnu::always_inline]] inline V loadV(const float* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// Pairwise (a tree), in float like the lanes themselves: a few operations per row, not 2 per lane.
template <class V> [[gnu::always_inline]] inline double horizontalSum(const V& v) {
  constexpr std::size_t n = sizeof(V) / sizeof(float);
  float a[n];
  std::memcpy(a, &v, sizeof a);
  for (std::size_t half = n / 2; half >= 1; half /= 2)
    for (std::size_t i = 0; i < half; ++i) a[i] += a[i + half];
  return a[0];
}

// Lanes 0..kV of the three channels from interleaved RGB (px[3 i + c]), two two-source shuffles
// per channel, so that the fused kernels read each pixel once, straight from the image. Fewer
// than kV pixels left: the rest of the vectors is zero (and so are the tables' padded entries).
template <class V> struct LaneIndex;
template <> struct LaneIndex<Float8> { typedef int type __attribute__((vector_size(32))); };
template <> struct LaneIndex<Float16> { typedef int type __attribute__((vector_size(64))); };
template <class V> constexpr typename LaneIndex<V>::type shuffleIndex(int channel, int step) {
  constexpr int n = int(sizeof(V) / sizeof(float));
  typename LaneIndex<V>::type index{};
  for (int i = 0; i < n; ++i) {
    const int f = 3 * i + channel; // 0 .. 3n: from (p0, p1), then from (that, p2)
    index[i] = step == 0 ? (f < 2 * n ? f : 0) : (f < 2 * n ? i : n + (f - 2 * n));
  }
  return index;
}
template <class V>
[[gnu::always_inline]] inline void splitRgb(V p0, V p1, V p2, bool zeroNonFinite, V& r, V& g,
                                            V& b) {
#if defined(__clang__) // the fuzz build: no __builtin_shuffle with a mask vector; lane by lane
  constexpr int n = int(sizeof(V) / sizeof(float));
  float all[3 * n];
  std::memcpy(all, &p0, sizeof p0);
  std::memcpy(all + n, &p1, sizeof p1);
  std::memcpy(all + 2 * n, &p2, sizeof p2);
  for (int i = 0; i < n; ++i) r[i] = all[3 * i], g[i] = all[3 * i + 1], b[i] = all[3 * i + 2];
#else
#define PRTLIGHT_CHANNEL(c)                                                                        \
  __builtin_shuffle(__builtin_shuffle(p0, p1, shuffleIndex<V>(c, 0)), p2, shuffleIndex<V>(c, 1))
  r = PRTLIGHT_CHANNEL(0);
  g = PRTLIGHT_CHANNEL(1);
  b = PRTLIGHT_CHANNEL(2);
#undef PRTLIGHT_CHANNEL
#endif
  if (zeroNonFinite) { // x - x is NaN for NaN and Inf
    r = r - r == V{} ? r : V{};
    g = g - g == V{} ? g : V{};
    b = b - b == V{} ? b : V{};
  }
}

// Calls body(i, r, g, b) for every group of kV pixels of a row; a last partial group is read
// through a zero-padded copy.
template <class V, class Body>
[[gnu::always_inline]] inline void forPixelGroups(const float* px, std::size_t pixels,
                                                  bool zeroNonFinite, Body&& body) {
  constexpr std::size_t kV = sizeof(V) / sizeof(float);
  std::size_t i = 0;
  for (; i + kV <= pixels; i += kV) {
    V r, g, b;
    splitRgb(loadV<V>(px + 3 * i), loadV<V>(px + 3 * i + kV), loadV<V>(px + 3 * i + 2 * kV),
             zeroNonFinite, r, g, b);
    body(i, r, g, b);
  }
  if (i < pixels) {
    float tail[3 * kV] = {};
    std::memcpy(tail, px + 3 * i, 3 * (pixels - i) * sizeof(float));
    V r, g, b;
    splitRgb(loadV<V>(tail), loadV<V>(tail + kV), loadV<V>(tail + 2 * kV), zeroNonFinite, r, g, b);
    body(i, r, g, b);
  }
}

// forPixelGroups over two runs of pixels at once, a and b, with the same lane positions: calls
// body(i, ra, ga, ba, rb, gb, bb). The folded kernels pair each pixel with its mirror image.
template <class V, class Body>
[[gnu::always_inline]] inline void forPixelGroupPairs(const float* a, const float* b,
                                                      std::size_t pixels, bool zeroNonFinite,
                                                      Body&& body) {
  constexpr std::size_t kV = sizeof(V) / sizeof(float);
  std::size_t i = 0;
  for (; i + kV <= pixels; i += kV) {
    V ra, ga, ba, rb, gb, bb;
    splitRgb(loadV<V>(a + 3 * i), loadV<V>(a + 3 * i + kV), loadV<V>(a + 3 * i + 2 * kV),
             zeroNonFinite, ra, ga, ba);
    splitRgb(loadV<V>(b + 3 * i), loadV<V>(b + 3 * i + kV), loadV<V>(b + 3 * i + 2 * kV),
             zeroNonFinite, rb, gb, bb);
    body(i, ra, ga, ba, rb, gb, bb);
  }
  if (i < pixels) {
    float tailA[3 * kV] = {}, tailB[3 * kV] = {};
    std::memcpy(tailA, a + 3 * i, 3 * (pixels - i) * sizeof(float));
    std::memcpy(tailB, b + 3 * i, 3 * (pixels - i) * sizeof(float));
    V ra, ga, ba, rb, gb, bb;
    splitRgb(loadV<V>(tailA), loadV<V>(tailA + kV), loadV<V>(tailA + 2 * kV), zeroNonFinite, ra, ga,
             ba);
    splitRgb(loadV<V>(tailB), loadV<V>(tailB + kV), loadV<V>(tailB + 2 * kV), zeroNonFinite, rb, gb,
             bb);
    body(i, ra, ga, ba, rb, gb, bb);
  }
}

// Orders 1-8 in one pass over each row: the Fourier sums F_m, G_m of the three channels for all m
// at once (each pixel and table entry loaded once, not once per m and channel), in vectors of V.
template <int Order, class V>
[[gnu::always_inline]] inline void latLongRowsFused(const float* band, int bandRow0, int width,
                                                    int row0, int row1, bool zeroNonFinite,
                                                    const float* cosTable, const float* sinTable,
                                                    const double* rowBasis, double* sums) {
  const std::size_t w = width, wp = padded(w);
  for (int row = row0; row < row1; ++row) {
    // The row's solid angle is in its basis values (AzimuthTables), not on every pixel.
    const double* basis = rowBasis + std::size_t(row) * (Order * Order);
    const float* px = band + std::size_t(row - bandRow0) * w * 3;
    V fc[Order][3] = {}, fs[Order][3] = {};
    // Lambdas here are always_inline: one left out of line would be compiled for the default
    // target and take its vector arguments by another ABI than the AVX-512 caller passes them.
    if (w % 2 == 0) {
      // Columns i and i + w/2 lie at phi and phi + pi, where cos and sin of m phi change by
      // (-1)^m: each m needs only the sum (m even) or the difference (m odd) of the two pixels,
      // half the products of the loop below.
      forPixelGroupPairs<V>(
          px, px + 3 * (w / 2), w / 2, zeroNonFinite,
          [&](std::size_t i, V ra, V ga, V ba, V rb, V gb, V bb) PRTLIGHT_INLINE {
            const V even[3] = {ra + rb, ga + gb, ba + bb}, odd[3] = {ra - rb, ga - gb, ba - bb};
            fc[0][0] += even[0];
            fc[0][1] += even[1];
            fc[0][2] += even[2];
            for (int m = 1; m < Order; ++m) {
              const V c = loadV<V>(cosTable + m * wp + i), s = loadV<V>(sinTable + m * wp + i);
              const V* p = (m & 1) ? odd : even;
              fc[m][0] += p[0] * c;
              fc[m][1] += p[1] * c;
              fc[m][2] += p[2] * c;
              fs[m][0] += p[0] * s;
              fs[m][1] += p[1] * s;
              fs[m][2] += p[2] * s;
            }
          });
    } else
      forPixelGroups<V>(px, w, zeroNonFinite, [&](std::size_t i, V r, V g, V b) PRTLIGHT_INLINE {
        fc[0][0] += r;
        fc[0][1] += g;
        fc[0][2] += b;
        for (int m = 1; m < Order; ++m) {
          const V c = loadV<V>(cosTable + m * wp + i), s = loadV<V>(sinTable + m * wp + i);
          fc[m][0] += r * c;
          fc[m][1] += g * c;
          fc[m][2] += b * c;
          fs[m][0] += r * s;
          fs[m][1] += g * s;
          fs[m][2] += b * s;
        }
      });
    // In the local frame (pole = world +Y, phi' = -phi) the basis at (sin t, 0, cos t) gives
    // sqrt2 Q_l^m sin^m t for m > 0 and Q_l^0 for m = 0 (see evalBasis).
    for (int l = 0; l < Order; ++l) {
      for (int ch = 0; ch < 3; ++ch)
        sums[3 * shIndex(l, 0) + ch] += basis[shIndex(l, 0)] * horizontalSum(fc[0][ch]);
      for (int m = 1; m <= l; ++m) {
        const double bl = basis[shIndex(l, m)];
        for (int ch = 0; ch < 3; ++ch) {
          sums[3 * shIndex(l, m) + ch] += bl * horizontalSum(fc[m][ch]);
          sums[3 * shIndex(l, -m) + ch] -= bl * horizontalSum(fs[m][ch]); // sin(m phi') = -sin
        }
      }
    }
  }
}

template <class V>
[[gnu::always_inline]] inline bool
latLongRowsFusedAnyOrder(const float* band, int bandRow0, int width, int order, int row0, int row1,
                         bool zeroNonFinite, const float* cosTable, const float* sinTable,
                         const double* rowBasis, double* sums) {
#define PRTLIGHT_LATLONG_CASE(N)                                                                   \
  case N:                                                                                          \
    latLongRowsFused<N, V>(band, bandRow0, width, row0, row1, zeroNonFinite, cosTable, sinTable,   \
                           rowBasis, sums);                                                        \
    return true;
  switch (order) {
    PRTLIGHT_LATLONG_CASE(1)
    PRTLIGHT_LATLONG_CASE(2)
    PRTLIGHT_LATLONG_CASE(3)
    PRTLIGHT_LATLONG_CASE(4)
    PRTLIGHT_LATLONG_CASE(5)
    PRTLIGHT_LATLONG_CASE(6)
    PRTLIGHT_LATLONG_CASE(7)
    PRTLIGHT_LATLONG_CASE(8)
  default:
    return false;
  }
#undef PRTLIGHT_LATLONG_CASE
}

PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
bool latLongRowsFusedPortable(const float* band, int bandRow0, int width, int order, int row0,
                              int row1, bool zeroNonFinite, const float* cosTable,
                              const float* sinTable, const double* rowBasis, double* sums) {
  return latLongRowsFusedAnyOrder<Float8>(band, bandRow0, width, order, row0, row1, zeroNonFinite,
                                          cosTable, sinTable, rowBasis, sums);
}

// ---- cube map ---------------------------------------------------------------------------------

// Per face size: unit-direction components of the canonical face (sc inv, tc inv, inv) and the
// exact solid angle of every texel, shared by all six faces.
struct CubeTables {
  std::vector<float> u, v, w, solidAngle; // size * padded(size)
};

std::shared_ptr<const CubeTables> cubeTables(int size) {
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const CubeTables>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(size); it != cache.end()) return it->second;
  auto t = std::make_shared<CubeTables>();
  const std::size_t sp = padded(size), n = std::size_t(size) * sp;
  t->u.assign(n, 0.0f);
  t->v.assign(n, 0.0f);
  t->w.assign(n, 0.0f);
  t->solidAngle.assign(n, 0.0f);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double sc = 2.0 * (i + 0.5) / size - 1.0, tc = 2.0 * (j + 0.5) / size - 1.0;
      const double inv = 1.0 / std::sqrt(1.0 + sc * sc + tc * tc);
      const std::size_t k = j * sp + i;
      t->u[k] = float(sc * inv);
      t->v[k] = float(tc * inv);
      t->w[k] = float(inv);
      t->solidAngle[k] = float(cubeTexelSolidAngle(size, i, j));
    }
  if (cache.size() > 16) cache.clear(); // bound the cache; sizes in use are few
  cache.emplace(size, t);
  return t;
}

// Face mapping of the GL major-axis table (cubeFaceDirection) as a matrix on the canonical unit
// components (sc inv, tc inv, inv): world = map * (u, v, w).
constexpr float kFaceMap[6][3][3] = {
    {{0, 0, 1}, {0, -1, 0}, {-1, 0, 0}},  // +X: (1, -tc, -sc)
    {{0, 0, -1}, {0, -1, 0}, {1, 0, 0}},  // -X: (-1, -tc, sc)
    {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},    // +Y: (sc, 1, tc)
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},  // -Y: (sc, -1, -tc)
    {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},   // +Z: (sc, -tc, 1)
    {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}}, // -Z: (-sc, -tc, -1)
};

// The world axis that a face's v (tc) maps to: rows j and size - 1 - j are mirror images in it.
constexpr int mirroredAxis(int face) {
  return kFaceMap[face][0][1] != 0 ? 0 : kFaceMap[face][1][1] != 0 ? 1 : 2;
}

// kMirrorOdd[axis][k]: whether Y_k changes sign when the direction is mirrored in the axis. With
// Y_lm = P_l^|m|(z) times C_|m| (m > 0), S_|m| (m < 0) or 1, where C + iS = (x + iy)^|m|
// (sh_bands.hpp): x -> -x turns x + iy into -(x - iy), so C_m gains (-1)^m and S_m (-1)^(m+1);
// y -> -y conjugates it (S_m odd); z -> -z gives P_l^m (-1)^(l+m).
constexpr int kMirrorTableSize = 64; // orders up to 8
constexpr auto kMirrorOdd = [] {
  std::array<std::array<bool, kMirrorTableSize>, 3> odd{};
  for (int k = 0; k < kMirrorTableSize; ++k) {
    int l = 0;
    while ((l + 1) * (l + 1) <= k) ++l;
    const int m = k - l * l - l, am = m < 0 ? -m : m;
    odd[0][k] = (am + (m < 0 ? 1 : 0)) % 2 != 0;
    odd[1][k] = m < 0;
    odd[2][k] = (l + am) % 2 != 0;
  }
  return odd;
}();

// Fused kernel for orders 2-5: direction, unrolled basis and weighted radiance stay in registers;
// 3 order^2 vector accumulators persist over the chunk's rows and are reduced once at the end.
// Face is a template parameter so that the face matrix (entries 0 and +-1) folds away.
// Rows [row0, row1) of the face's first half, each with its mirror row size - 1 - row: tc -> -tc
// leaves u, w and the solid angle as they are and mirrors the direction in mirroredAxis(Face), so
// the pair needs one direction and one basis evaluation, and each coefficient the sum or the
// difference of the two pixels (kMirrorOdd): half the products. An odd size's middle row is its
// own mirror and goes alone.
template <int Order, int Face, class V>
[[gnu::always_inline]] inline void cubeFaceRowsFused(const Image& faceImage, int row0, int row1,
                                                     bool zeroNonFinite, const CubeTables& t,
                                                     double* sums) {
  constexpr int nc = Order * Order;
  static_assert(nc <= kMirrorTableSize);
  constexpr auto& odd = kMirrorOdd[mirroredAxis(Face)];
  const std::size_t size = faceImage.width;
  const std::size_t sp = padded(size);
  constexpr const float(&M)[3][3] = kFaceMap[Face];
  V acc[3 * nc] = {};
  for (int row = row0; row < row1; ++row) {
    const float* U = t.u.data() + row * sp;
    const float* Vt = t.v.data() + row * sp;
    const float* W = t.w.data() + row * sp;
    const float* SA = t.solidAngle.data() + row * sp;
    auto direction = [&](std::size_t i, V& x, V& y, V& z) PRTLIGHT_INLINE {
      const V u = loadV<V>(U + i), v = loadV<V>(Vt + i), w = loadV<V>(W + i);
      // Each row of the face matrix has one entry, +-1.
#define PRTLIGHT_FACE_ROW(a) (M[a][0] != 0 ? M[a][0] * u : M[a][1] != 0 ? M[a][1] * v : M[a][2] * w)
      x = PRTLIGHT_FACE_ROW(0), y = PRTLIGHT_FACE_ROW(1), z = PRTLIGHT_FACE_ROW(2);
#undef PRTLIGHT_FACE_ROW
    };
    const int mirror = int(size) - 1 - row;
    if (mirror == row) {
      forPixelGroups<V>(faceImage.pixel(0, row), size, zeroNonFinite,
                        [&](std::size_t i, V red, V green, V blue) PRTLIGHT_INLINE {
                          V x, y, z;
                          direction(i, x, y, z);
                          const V sa = loadV<V>(SA + i);
                          const V lr = red * sa, lg = green * sa, lb = blue * sa;
                          detail::evalUnrolled<Order>(x, y, z, [&](int k, V yk) PRTLIGHT_INLINE {
                            acc[3 * k] += yk * lr;
                            acc[3 * k + 1] += yk * lg;
                            acc[3 * k + 2] += yk * lb;
                          });
                        });
      continue;
    }
    forPixelGroupPairs<V>(faceImage.pixel(0, row), faceImage.pixel(0, mirror), size, zeroNonFinite,
                          [&](std::size_t i, V ra, V ga, V ba, V rb, V gb, V bb) PRTLIGHT_INLINE {
                            V x, y, z;
                            direction(i, x, y, z);
                            const V sa = loadV<V>(SA + i);
                            // Each pixel weighted before the sum, as above: two large finite texels
                            // cannot overflow to Inf.
                            const V wr = rb * sa, wg = gb * sa, wb = bb * sa;
                            const V even[3] = {ra * sa + wr, ga * sa + wg, ba * sa + wb};
                            const V diff[3] = {ra * sa - wr, ga * sa - wg, ba * sa - wb};
                            detail::evalUnrolled<Order>(x, y, z, [&](int k, V yk) PRTLIGHT_INLINE {
                              const V* p = odd[k] ? diff : even;
                              acc[3 * k] += yk * p[0];
                              acc[3 * k + 1] += yk * p[1];
                              acc[3 * k + 2] += yk * p[2];
                            });
                          });
  }
  for (int k = 0; k < 3 * nc; ++k) sums[k] += horizontalSum(acc[k]);
}

// A switch, not a generic lambda: a lambda's body is not cloned with the function that holds it
// and would run in the default (SSE2) clone.
template <int Order, class V>
[[gnu::always_inline]] inline void cubeFaceRowsAnyFace(const Image& faceImage, int face, int row0,
                                                       int row1, bool zeroNonFinite,
                                                       const CubeTables& t, double* sums) {
  switch (face) {
  case 0:
    return cubeFaceRowsFused<Order, 0, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  case 1:
    return cubeFaceRowsFused<Order, 1, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  case 2:
    return cubeFaceRowsFused<Order, 2, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  case 3:
    return cubeFaceRowsFused<Order, 3, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  case 4:
    return cubeFaceRowsFused<Order, 4, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  default:
    return cubeFaceRowsFused<Order, 5, V>(faceImage, row0, row1, zeroNonFinite, t, sums);
  }
}

template <class V>
[[gnu::always_inline]] inline void cubeFaceRowsAnyOrder(const Image& faceImage, int face, int order,
                                                        int row0, int row1, bool zeroNonFinite,
                                                        const CubeTables& t, double* sums) {
  switch (order) {
  case 2:
    return cubeFaceRowsAnyFace<2, V>(faceImage, face, row0, row1, zeroNonFinite, t, sums);
  case 3:
    return cubeFaceRowsAnyFace<3, V>(faceImage, face, row0, row1, zeroNonFinite, t, sums);
  case 4:
    return cubeFaceRowsAnyFace<4, V>(faceImage, face, row0, row1, zeroNonFinite, t, sums);
  case 5:
    return cubeFaceRowsAnyFace<5, V>(faceImage, face, row0, row1, zeroNonFinite, t, sums);
  default:
    return;
  }
}

PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void cubeFaceRowsFusedPortable(const Image& faceImage, int face, int order, int row0, int row1,
                               bool zeroNonFinite, const CubeTables& t, double* sums) {
  cubeFaceRowsAnyOrder<Float8>(faceImage, face, order, row0, row1, zeroNonFinite, t, sums);
}

// The AVX-512 builds of the fused kernels: 16-float vectors. A separate function rather than a
// target_clones clone, whose body is shared and so could not change the vector width; reached
// only when the CPU has AVX-512 (detail::kHasAvx512).
PRTLIGHT_AVX512_BEGIN
void cubeFaceRowsFusedAvx512(const Image& faceImage, int face, int order, int row0, int row1,
                             bool zeroNonFinite, const CubeTables& t, double* sums) {
  cubeFaceRowsAnyOrder<Float16>(faceImage, face, order, row0, row1, zeroNonFinite, t, sums);
}
bool latLongRowsFusedAvx512(const float* band, int bandRow0, int width, int order, int row0,
                            int row1, bool zeroNonFinite, const float* cosTable,
                            const float* sinTable, const double* rowBasis, double* sums) {
  return latLongRowsFusedAnyOrder<Float16>(band, bandRow0, width, order, row0, row1, zeroNonFinite,
                                           cosTable, sinTable, rowBasis, sums);
}
PRTLIGHT_AVX512_END

void cubeFaceRowsFusedDispatch(const Image& faceImage, int face, int order, int row0, int row1,
                               bool zeroNonFinite, const CubeTables& t, double* sums) {
  if (detail::kHasAvx512)
    cubeFaceRowsFusedAvx512(faceImage, face, order, row0, row1, zeroNonFinite, t, sums);
  else
    cubeFaceRowsFusedPortable(faceImage, face, order, row0, row1, zeroNonFinite, t, sums);
}

void latLongRowsDispatch(const float* band, int bandRow0, int width, int height, int order,
                         int row0, int row1, bool zeroNonFinite, const float* cosTable,
                         const float* sinTable, const double* rowBasis, double* sums) {
  if (order <= kFusedMaxOrder) {
    if (detail::kHasAvx512)
      latLongRowsFusedAvx512(band, bandRow0, width, order, row0, row1, zeroNonFinite, cosTable,
                             sinTable, rowBasis, sums);
    else
      latLongRowsFusedPortable(band, bandRow0, width, order, row0, row1, zeroNonFinite, cosTable,
                               sinTable, rowBasis, sums);
    return;
  }
  latLongRows(band, bandRow0, width, height, order, row0, row1, zeroNonFinite, cosTable, sinTable,
              sums);
}

// General orders (> 5): rows [row0, row1) of one face through the batched basis.
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void cubeFaceRows(const Image& faceImage, int face, int order, int row0, int row1,
                  bool zeroNonFinite, const CubeTables& t, double* sums) {
  const int size = faceImage.width;
  const std::size_t sp = padded(size);
  const int nc = coeffCount(order);
  std::vector<float> buf(6 * sp + std::size_t(nc) * sp);
  float *r = buf.data(), *g = r + sp, *b = g + sp, *x = b + sp, *y = x + sp, *z = y + sp;
  float* basis = z + sp;
  for (int row = row0; row < row1; ++row) {
    const float* U = t.u.data() + row * sp;
    const float* V = t.v.data() + row * sp;
    const float* W = t.w.data() + row * sp;
    const float(&M)[3][3] = kFaceMap[face];
    for (std::size_t i = 0; i < sp; ++i) {
      x[i] = M[0][0] * U[i] + M[0][1] * V[i] + M[0][2] * W[i];
      y[i] = M[1][0] * U[i] + M[1][1] * V[i] + M[1][2] * W[i];
      z[i] = M[2][0] * U[i] + M[2][1] * V[i] + M[2][2] * W[i];
    }
    evalBasisBatch(order, sp, x, y, z, basis);
    deinterleave(faceImage.pixel(0, row), size, sp, 1.0f, zeroNonFinite, r, g, b);
    const float* sa = t.solidAngle.data() + row * sp;
    for (std::size_t i = 0; i < sp; ++i) r[i] *= sa[i], g[i] *= sa[i], b[i] *= sa[i];
    for (int k = 0; k < nc; ++k) {
      const float* bk = basis + k * sp;
      sums[3 * k] += dot(bk, r, sp);
      sums[3 * k + 1] += dot(bk, g, sp);
      sums[3 * k + 2] += dot(bk, b, sp);
    }
  }
}

ShRgb sumsToRgb(int order, const std::vector<std::vector<double>>& chunks) {
  ShRgb out(order);
  for (const auto& c : chunks) // fixed order: deterministic for any thread count
    for (int i = 0; i < coeffCount(order); ++i)
      out.coeffs[i] += glm::dvec3(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
  return out;
}

} // namespace

// cos(m phi) and sin(m phi) of every column's centre, m < order, rows padded to padded(width)
// with zeros. Built once per (width, order) and shared, as the cube tables are: a map's projection
// would otherwise spend more on order x width trigonometric calls than on the map.
struct AzimuthTables {
  std::vector<float> cosines, sines;
  // Per row: the local-frame basis at the row's polar angle times the row's pixel solid angle
  // (order^2 doubles per row), for the fused kernels.
  std::vector<double> rowBasis;
};

namespace {

std::shared_ptr<const AzimuthTables> azimuthTables(int width, int height, int order) {
  static std::mutex mutex;
  static std::map<std::array<int, 3>, std::shared_ptr<const AzimuthTables>> cache;
  const std::array<int, 3> key{width, height, order};
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  auto t = std::make_shared<AzimuthTables>();
  const std::size_t wp = padded(width);
  t->cosines.assign(std::size_t(order) * wp, 0.0f);
  t->sines.assign(t->cosines.size(), 0.0f);
  for (int i = 0; i < width; ++i) {
    const double phi = 2.0 * std::numbers::pi * ((i + 0.5) / width - 0.5);
    for (int m = 0; m < order; ++m) {
      t->cosines[m * wp + i] = float(std::cos(m * phi));
      t->sines[m * wp + i] = float(std::sin(m * phi));
    }
  }
  if (order <= kFusedMaxOrder) {
    const int n = coeffCount(order);
    t->rowBasis.resize(std::size_t(height) * n);
    for (int row = 0; row < height; ++row) {
      const double theta = std::numbers::pi * (row + 0.5) / height;
      double* basis = t->rowBasis.data() + std::size_t(row) * n;
      evalBasis(order, glm::dvec3(std::sin(theta), 0.0, std::cos(theta)), basis);
      const double weight = latLongPixelSolidAngle(width, height, row);
      for (int k = 0; k < n; ++k) basis[k] *= weight;
    }
  }
  if (cache.size() > 16) cache.clear(); // bound the cache; sizes in use are few
  cache.emplace(key, t);
  return t;
}

} // namespace

LatLongStream::LatLongStream(int width, int height, int order, const ProjectOptions& options)
    : width_(width), height_(height), order_(order), options_(options) {
  checkOrder(order);
  if (width <= 0 || height <= 0 || double(width) * height > double(1ull << 40))
    throw Error("environment map is empty or malformed");
  tables_ = azimuthTables(width, height, order);
  const int chunks = (height + kRowAlignment - 1) / kRowAlignment;
  partial_.assign(chunks, std::vector<double>(3 * coeffCount(order), 0.0));
}

void LatLongStream::addRows(int row0, int rowCount, const float* rgb) {
  if (row0 != nextRow_ || rowCount <= 0 || row0 + rowCount > height_ ||
      (row0 + rowCount != height_ && rowCount % kRowAlignment != 0))
    throw Error("lat-long rows must come in order, in bands of a multiple of " +
                std::to_string(kRowAlignment) + " rows");
  // Chunks of kRowAlignment rows, as projectLatLong always cuts them: the same partial sums in the
  // same order, so streaming gives the bits of the in-memory projection.
  const int c0 = row0 / kRowAlignment, c1 = (row0 + rowCount + kRowAlignment - 1) / kRowAlignment;
  forChunks(c1 - c0, options_.threads, [&](int k) {
    const int c = c0 + k;
    latLongRowsDispatch(rgb, row0, width_, height_, order_, c * kRowAlignment,
                        std::min(row0 + rowCount, (c + 1) * kRowAlignment), options_.skipNonFinite,
                        tables_->cosines.data(), tables_->sines.data(), tables_->rowBasis.data(),
                        partial_[c].data());
  });
  // A NaN or Inf texel always reaches its chunk's DC sum, so the count pass runs only then.
  bool finite = true;
  for (int c = c0; c < c1; ++c)
    for (int ch = 0; ch < 3; ++ch) finite = finite && std::isfinite(partial_[c][ch]);
  if (!options_.skipNonFinite && !finite)
    for (std::size_t i = 0; i < std::size_t(rowCount) * width_ * 3; ++i)
      nonFinite_ += !std::isfinite(rgb[i]);
  nextRow_ = row0 + rowCount;
}

ShRgb LatLongStream::finish() const {
  if (nextRow_ != height_)
    throw Error("lat-long stream ended after " + std::to_string(nextRow_) + " of " +
                std::to_string(height_) + " rows");
  if (nonFinite_ > 0)
    throw Error("environment map has " + std::to_string(nonFinite_) +
                " non-finite (NaN/Inf) values; fix the map or skip them explicitly");
  const ShRgb local = sumsToRgb(order_, partial_);
  // Local frame to world: local (x, y, z) -> world (x, z, -y), a proper rotation.
  const glm::dmat3 worldFromLocal(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
  return rotate(local, worldFromLocal);
}

ShRgb projectLatLong(const Image& map, int order, const ProjectOptions& options) {
  checkOrder(order);
  checkImage(map);
  LatLongStream stream(map.width, map.height, order, options);
  stream.addRows(0, map.height, map.rgb.data());
  return stream.finish();
}

ShRgb projectCubeMap(const CubeMap& cube, int order, const ProjectOptions& options) {
  checkOrder(order);
  checkCubeMap(cube);
  const auto tables = cubeTables(cube.size);
  // The fused kernels take each row of a face's first half with its mirror row.
  const bool fused = order >= 2 && order <= 5;
  const int rows = fused ? (cube.size + 1) / 2 : cube.size;
  // Chunks of 8192 texel pairs (a whole 128^2 face): each chunk reduces its 3 order^2
  // accumulators once, and 6 faces still split evenly over 2 or 3 threads. Smaller chunks
  // measured slower on one thread and on two (docs/benchmarks.md).
  const int rowsPerChunk = std::max(1, (fused ? 8192 : 4096) / cube.size);
  const int chunksPerFace = (rows + rowsPerChunk - 1) / rowsPerChunk;
  std::vector<std::vector<double>> partial(6 * chunksPerFace,
                                           std::vector<double>(3 * coeffCount(order), 0.0));
  forChunks(6 * chunksPerFace, options.threads, [&](int c) {
    const int face = c / chunksPerFace, row0 = (c % chunksPerFace) * rowsPerChunk;
    const int row1 = std::min(rows, row0 + rowsPerChunk);
    if (fused)
      cubeFaceRowsFusedDispatch(cube.faces[face], face, order, row0, row1, options.skipNonFinite,
                                *tables, partial[c].data());
    else
      cubeFaceRows(cube.faces[face], face, order, row0, row1, options.skipNonFinite, *tables,
                   partial[c].data());
  });
  ShRgb out = sumsToRgb(order, partial);
  if (!options.skipNonFinite)
    failOnNonFinite(out, [&] {
      std::size_t bad = 0;
      for (const Image& f : cube.faces) bad += countNonFinite(f);
      return bad;
    });
  return out;
}

ShRgb projectLatLongReference(const Image& map, int order) {
  checkOrder(order);
  checkImage(map);
  ShRgb out(order);
  std::vector<double> y(coeffCount(order));
  for (int row = 0; row < map.height; ++row) {
    const double w = latLongPixelSolidAngle(map.width, map.height, row);
    for (int col = 0; col < map.width; ++col) {
      const glm::dvec3 d = latLongDirection((col + 0.5) / map.width, (row + 0.5) / map.height);
      evalBasis(order, d, y.data());
      const float* p = map.pixel(col, row);
      const glm::dvec3 L(p[0], p[1], p[2]);
      for (int i = 0; i < coeffCount(order); ++i) out.coeffs[i] += w * y[i] * L;
    }
  }
  return out;
}

ShRgb projectCubeMapReference(const CubeMap& cube, int order) {
  checkOrder(order);
  checkCubeMap(cube);
  ShRgb out(order);
  std::vector<double> y(coeffCount(order));
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < cube.size; ++j)
      for (int i = 0; i < cube.size; ++i) {
        const glm::dvec3 d = glm::normalize(cubeTexelDirection(face, cube.size, i, j));
        const double w = cubeTexelSolidAngle(cube.size, i, j);
        evalBasis(order, d, y.data());
        const float* p = cube.faces[face].pixel(i, j);
        const glm::dvec3 L(p[0], p[1], p[2]);
        for (int k = 0; k < coeffCount(order); ++k) out.coeffs[k] += w * y[k] * L;
      }
  return out;
}

ShRgb projectMonteCarlo(const std::function<glm::dvec3(const glm::dvec3&)>& radiance, int order,
                        std::size_t samples, std::uint64_t seed) {
  checkOrder(order);
  const std::size_t side = std::max<std::size_t>(1, std::size_t(std::sqrt(double(samples))));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  ShRgb out(order);
  std::vector<double> y(coeffCount(order));
  const double weight = 4.0 * std::numbers::pi / double(side * side);
  for (std::size_t a = 0; a < side; ++a)
    for (std::size_t b = 0; b < side; ++b) {
      const double z =
          1.0 - 2.0 * (double(a) + uni(rng)) / double(side); // uniform in cos theta: equal area
      const double phi = 2.0 * std::numbers::pi * (double(b) + uni(rng)) / double(side);
      const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
      const glm::dvec3 d(s * std::cos(phi), s * std::sin(phi), z);
      evalBasis(order, d, y.data());
      const glm::dvec3 L = radiance(d);
      for (int k = 0; k < coeffCount(order); ++k) out.coeffs[k] += weight * y[k] * L;
    }
  return out;
}

glm::dvec3 latLongIrradiance(const Image& map, const glm::dvec3& normal) {
  checkImage(map);
  const glm::dvec3 n = unitDirection(normal, "normal");
  glm::dvec3 e(0.0);
  for (int row = 0; row < map.height; ++row) {
    const double w = latLongPixelSolidAngle(map.width, map.height, row);
    for (int col = 0; col < map.width; ++col) {
      const double c =
          glm::dot(n, latLongDirection((col + 0.5) / map.width, (row + 0.5) / map.height));
      if (c <= 0.0) continue;
      const float* p = map.pixel(col, row);
      e += w * c * glm::dvec3(p[0], p[1], p[2]);
    }
  }
  return e;
}

glm::dvec3 sampleLatLong(const Image& map, const glm::dvec3& dir) {
  double u, v;
  directionToLatLong(dir, u, v);
  const double fx = u * map.width - 0.5,
               fy = std::clamp(v * map.height - 0.5, 0.0, map.height - 1.0);
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const double tx = fx - x0, ty = fy - y0;
  auto texel = [&](int x, int y) {
    x = ((x % map.width) + map.width) % map.width;
    y = std::clamp(y, 0, map.height - 1);
    const float* p = map.pixel(x, y);
    return glm::dvec3(p[0], p[1], p[2]);
  };
  return glm::mix(glm::mix(texel(x0, y0), texel(x0 + 1, y0), tx),
                  glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), tx), ty);
}

CubeMap cubeMapFromFunction(int size,
                            const std::function<glm::dvec3(const glm::dvec3&)>& radiance) {
  CubeMap cube;
  cube.size = size;
  for (int face = 0; face < 6; ++face) {
    cube.faces[face] = Image(size, size);
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        const glm::dvec3 L = radiance(glm::normalize(cubeTexelDirection(face, size, i, j)));
        float* p = cube.faces[face].pixel(i, j);
        p[0] = float(L.x), p[1] = float(L.y), p[2] = float(L.z);
      }
  }
  return cube;
}

Image latLongFromFunction(int width, int height,
                          const std::function<glm::dvec3(const glm::dvec3&)>& radiance) {
  Image img(width, height);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      const glm::dvec3 L = radiance(latLongDirection((i + 0.5) / width, (j + 0.5) / height));
      float* p = img.pixel(i, j);
      p[0] = float(L.x), p[1] = float(L.y), p[2] = float(L.z);
    }
  return img;
}

} // namespace prtlight
