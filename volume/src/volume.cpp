#include <prtlight/volume/volume.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include "core/internal/simd_dispatch.hpp"
#include "sh/internal/sh_bands.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace prtlight {

using detail::Float16;
using detail::Float8;

const char* volumeContentName(VolumeContent content) {
  switch (content) {
  case VolumeContent::Everything:
    return "everything";
  case VolumeContent::SkyAndIndirect:
    return "sky-indirect";
  case VolumeContent::IndirectOnly:
    return "indirect";
  }
  return "?";
}

glm::dvec3 VolumeGrid::spacing() const {
  glm::dvec3 s(0.0);
  for (int a = 0; a < 3; ++a)
    s[a] = dims[a] > 1 ? (boundsMax[a] - boundsMin[a]) / (dims[a] - 1) : 0.0;
  return s;
}

glm::dvec3 VolumeGrid::probePosition(std::size_t index) const {
  const int i = int(index % dims.x), j = int(index / dims.x % dims.y),
            k = int(index / (std::size_t(dims.x) * dims.y));
  const glm::dvec3 s = spacing();
  return boundsMin + glm::dvec3(i * s.x, j * s.y, k * s.z);
}

void checkGrid(const VolumeGrid& g) {
  checkOrder(g.order);
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(g.boundsMin[a]) || !std::isfinite(g.boundsMax[a]) ||
        g.boundsMax[a] < g.boundsMin[a])
      throw Error("volume bounds must be finite with min <= max");
    if (g.dims[a] < 1 || g.dims[a] > 1'000'000)
      throw Error("volume dims must be within 1..1000000 per axis");
  }
  const double floats = double(g.dims.x) * g.dims.y * g.dims.z * g.order * g.order * 12.0;
  if (floats > double(1u << 31))
    throw Error("volume of " + std::to_string(g.dims.x) + "x" + std::to_string(g.dims.y) + "x" +
                std::to_string(g.dims.z) + " probes at order " + std::to_string(g.order) +
                " needs " + std::to_string(floats * 4 / 1e9) + " GB; refused (limit 8 GB)");
}

RadianceVolume::RadianceVolume(const VolumeGrid& g, bool withGradients) : grid(g) {
  checkGrid(g);
  const std::size_t n = g.probeCount() * coeffsPerProbe() * 3;
  coeffs.assign(n, 0.0f);
  if (withGradients) gradients.assign(3 * n, 0.0f);
  valid.assign(g.probeCount(), 1);
}

void RadianceVolume::setProbe(std::size_t p, const ShRgb& r) {
  const ShRgb cs = withOrder(toConvention(r, ShConvention::CondonShortley), grid.order);
  for (std::size_t i = 0; i < coeffsPerProbe(); ++i)
    for (int c = 0; c < 3; ++c) coeffs[(p * coeffsPerProbe() + i) * 3 + c] = float(cs.coeffs[i][c]);
}

void RadianceVolume::setGradient(std::size_t p, int axis, const ShRgb& d) {
  if (gradients.empty()) throw Error("this volume stores no gradients");
  const ShRgb cs = withOrder(toConvention(d, ShConvention::CondonShortley), grid.order);
  for (std::size_t i = 0; i < coeffsPerProbe(); ++i)
    for (int c = 0; c < 3; ++c)
      gradients[((p * 3 + axis) * coeffsPerProbe() + i) * 3 + c] = float(cs.coeffs[i][c]);
}

ShRgb RadianceVolume::probe(std::size_t p) const {
  ShRgb out(grid.order);
  for (std::size_t i = 0; i < coeffsPerProbe(); ++i)
    for (int c = 0; c < 3; ++c) out.coeffs[i][c] = coeffs[(p * coeffsPerProbe() + i) * 3 + c];
  return out;
}

namespace {

// Kept as plain contiguous loops so that they vectorise.
[[gnu::always_inline]] inline void blendInto(float* __restrict out, const float* __restrict l,
                                             float w, std::size_t m) {
  for (std::size_t e = 0; e < m; ++e) out[e] += w * l[e];
}
[[gnu::always_inline]] inline void
blendGradientInto(float* __restrict out, const float* __restrict l, const float* __restrict gx,
                  const float* __restrict gy, const float* __restrict gz, float w, float dx,
                  float dy, float dz, std::size_t m) {
  for (std::size_t e = 0; e < m; ++e) out[e] += w * l[e] + dx * gx[e] + dy * gy[e] + dz * gz[e];
}

// The 8 corners of q's cell (q inside the box): probe indices, positions and trilinear weights;
// axes with one probe repeat it with weight on the first corner.
[[gnu::always_inline]] inline void cellCorners(const VolumeGrid& g, const glm::dvec3& q,
                                               std::size_t idx[8], double w[8], glm::dvec3 pos[8]) {
  const glm::dvec3 s = g.spacing();
  int i0[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    if (g.dims[a] == 1) {
      i0[a] = 0, t[a] = 0.0;
      continue;
    }
    // Clamped in double before the conversion: a far query, or a box of zero extent (0/0), must
    // not convert an out-of-range or NaN value to int (found by fuzz_volume_file).
    double f = (q[a] - g.boundsMin[a]) / s[a];
    if (!(f >= 0.0)) f = 0.0; // also NaN
    f = std::min(f, double(g.dims[a] - 1));
    i0[a] = std::min(int(f), g.dims[a] - 2);
    t[a] = std::clamp(f - i0[a], 0.0, 1.0);
  }
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const int ii = std::min(i0[0] + di, g.dims.x - 1), jj = std::min(i0[1] + dj, g.dims.y - 1),
              kk = std::min(i0[2] + dk, g.dims.z - 1);
    idx[c] = g.index(ii, jj, kk);
    pos[c] = g.boundsMin + glm::dvec3(ii * s.x, jj * s.y, kk * s.z);
    w[c] = (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]);
  }
}

// The 8 neighbours of q with their weights: trilinear, 0 for invalid probes, then the leak-aware
// factors of LookupOptions (see volume.hpp). Returns the sum, for renormalisation; lookup and
// lookupGradient share it so that a sample's value and gradient blend the same probes.
[[gnu::always_inline]] inline double neighbourWeights(const VolumeView& v, const glm::dvec3& qIn,
                                                      const glm::dvec3* normal, bool useDepth,
                                                      std::size_t idx[8], double w[8],
                                                      glm::dvec3 pos[8]) {
  cellCorners(v.grid, glm::clamp(qIn, v.grid.boundsMin, v.grid.boundsMax), idx, w, pos);
  double wsum = 0.0;
  for (int c = 0; c < 8; ++c) {
    if (!v.valid[idx[c]]) w[c] = 0.0;
    if ((normal || (useDepth && v.depth)) && w[c] > 0.0) {
      const glm::dvec3 toProbe = pos[c] - qIn;
      const double dist =
          std::sqrt(toProbe.x * toProbe.x + toProbe.y * toProbe.y + toProbe.z * toProbe.z);
      if (normal && dist > 1e-12) {
        const double b =
            0.5 *
            (1.0 + (toProbe.x * normal->x + toProbe.y * normal->y + toProbe.z * normal->z) / dist);
        w[c] *= b * b + 0.2;
      }
      if (useDepth && v.depth && dist > 0.0) {
        // The probe's face that looks towards q: the major axis of q - p.
        const glm::dvec3 d = -toProbe;
        const int axis = std::abs(d.x) >= std::abs(d.y) && std::abs(d.x) >= std::abs(d.z) ? 0
                         : std::abs(d.y) >= std::abs(d.z)                                 ? 1
                                                                                          : 2;
        const int face = 2 * axis + (d[axis] < 0.0 ? 1 : 0);
        const double mean = v.depth[(idx[c] * 6 + face) * 2],
                     mean2 = v.depth[(idx[c] * 6 + face) * 2 + 1];
        if (dist > mean) {
          const double var = std::max(mean2 - mean * mean, 1e-4 * mean * mean + 1e-8);
          const double cheb = var / (var + (dist - mean) * (dist - mean));
          w[c] *= std::max(cheb * cheb * cheb, 1e-6);
        }
      }
    }
    wsum += w[c];
  }
  return wsum;
}

// A probe's row of M floats as vectors V: kFull whole ones, then a last one holding kTail floats
// (when kTail > 0), which read whole reads kPast floats past the row.
template <class V, std::size_t M> struct RowVectors {
  static constexpr std::size_t kV = sizeof(V) / sizeof(float);
  static constexpr std::size_t kFull = M / kV, kTail = M % kV, kVectors = kFull + (kTail ? 1 : 0);
  static constexpr std::size_t kPast = kVectors * kV - M;
};

// The blend of lookupPlain's 8 corners into acc (M floats per probe in vectors V). OverRead: a
// row's last vector may be read whole, past its M floats (see lookupPlain).
template <class V, std::size_t M, bool OverRead>
[[gnu::always_inline]] inline void
blendCorners(const VolumeView& v, const std::size_t idx[8], const float w[8], float inv,
             bool gradient, const float d0[3], const float s[3], V* __restrict acc) {
  using Row = RowVectors<V, M>;
  constexpr std::size_t kV = Row::kV, kFull = Row::kFull, kTail = Row::kTail,
                        kVectors = Row::kVectors;
  // always_inline: out of line, a lambda is compiled for the default target, not the clone's,
  // and would take its vector by another ABI.
  auto load = [](const float* p, std::size_t vector) __attribute__((always_inline)) {
    V r{};
    if (vector < kFull || OverRead)
      std::memcpy(&r, p + kV * vector, sizeof r);
    else
      for (std::size_t e = 0; e < kTail; ++e) r[e] = p[kV * vector + e];
    return r;
  };
  V even[kVectors] = {}, odd[kVectors] = {}; // even and odd corners: two shorter chains
#pragma GCC unroll 8
  for (int c = 0; c < 8; ++c) {
    const float wc = w[c] * inv;
    const float* l = v.coeffs + idx[c] * M;
    V* sum = (c & 1) ? odd : even;
    if (!gradient) {
#pragma GCC unroll 16
      for (std::size_t k = 0; k < kVectors; ++k) sum[k] += wc * load(l, k);
      continue;
    }
    const float h = float(kGradientBlendWeight) * wc;
    const float dx = h * (d0[0] - ((c & 1) ? s[0] : 0.0f)),
                dy = h * (d0[1] - ((c >> 1) & 1 ? s[1] : 0.0f)),
                dz = h * (d0[2] - ((c >> 2) & 1 ? s[2] : 0.0f));
    const float* gr = v.gradients + idx[c] * 3 * M;
#pragma GCC unroll 16
    for (std::size_t k = 0; k < kVectors; ++k)
      sum[k] +=
          wc * load(l, k) + dx * load(gr, k) + dy * load(gr + M, k) + dz * load(gr + 2 * M, k);
  }
#pragma GCC unroll 16
  for (std::size_t k = 0; k < kVectors; ++k) acc[k] = even[k] + odd[k];
}

// The common real-time case (no normal, no depth moments) in float, for a compile-time number of
// floats per probe M, so that the blend of the 8 corners stays in registers. Same weights as
// neighbourWeights (trilinear, 0 for invalid probes, renormalised) and the same gradient blend.
template <class V, std::size_t M>
[[gnu::always_inline]] inline void lookupPlain(const VolumeView& v, const glm::dvec3& qIn,
                                               bool gradient, float* __restrict out) {
  const VolumeGrid& g = v.grid;
  const std::size_t axisStride[3] = {1, std::size_t(g.dims.x), std::size_t(g.dims.x) * g.dims.y};
  std::size_t base = 0, stride[3];
  float t[3], d0[3], s[3];
  typedef double Double2 __attribute__((vector_size(16)));
  for (int a = 0; a < 3; ++a) {
    const int cells = g.dims[a] - 1;
    const double extent = g.boundsMax[a] - g.boundsMin[a];
    // Cells per unit and the spacing in one two-lane division, off the path from q.
    const Double2 ratios = Double2{double(cells), extent} / Double2{extent, double(cells)};
    // (q - min) in cells, clamped to the box as in cellCorners (NaN included, for a box of zero
    // extent); an axis with one probe stays at 0 with stride 0.
    double f = cells > 0 ? (qIn[a] - g.boundsMin[a]) * ratios[0] : 0.0;
    if (!(f >= 0.0)) f = 0.0;
    f = std::min(f, double(std::max(cells, 0)));
    const int i0 = std::min(int(f), std::max(cells - 1, 0));
    t[a] = float(f - i0);
    s[a] = cells > 0 ? float(ratios[1]) : 0.0f;
    stride[a] = cells > 0 ? axisStride[a] : 0;
    base += std::size_t(i0) * axisStride[a];
    // q - p along the axis for the corner at i0 (the one at i0 + 1 is s[a] closer).
    d0[a] = t[a] * s[a];
  }
  std::size_t idx[8];
  float w[8];
  bool allValid = true;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    idx[c] = base + di * stride[0] + dj * stride[1] + dk * stride[2];
    const bool valid = v.valid[idx[c]] != 0;
    allValid = allValid && valid;
    const float trilinear =
        (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]);
    w[c] = valid ? trilinear : 0.0f;
  }
  // The trilinear weights sum to 1 (to rounding) when every corner is valid: the division is
  // needed only for renormalisation, the uncommon case. Pairwise sums keep the chain short.
  const float wsum =
      allValid ? 1.0f : ((w[0] + w[1]) + (w[2] + w[3])) + ((w[4] + w[5]) + (w[6] + w[7]));
  // Vectors of 8 floats (GCC's vector extension: AVX in the x86-64-v3 clone, SSE pairs in the
  // default one) or 16 (AVX-512), so that the blend does not depend on the auto-vectoriser.
  using Row = RowVectors<V, M>;
  constexpr std::size_t kV = Row::kV, kFull = Row::kFull, kTail = Row::kTail,
                        kVectors = Row::kVectors;
  // A row's last vector reads kPast floats past its M into what follows (coefficients: the next
  // probes' rows; gradient rows: the next axis, or the next probe's), lanes that are never
  // stored. That stays inside the arrays when the probes after the highest corner, idx[7], hold
  // at least kPast floats of coefficients (the gradient rows, 3 per probe, then have room too);
  // otherwise the tails are read into a zeroed vector. Two instantiations, not a branch per load:
  // with one, the accumulators no longer stayed in registers.
  V acc[kVectors] = {};
  if (wsum > 0.0f) {
    const float inv = allValid ? 1.0f : 1.0f / wsum;
    if ((g.probeCount() - 1 - idx[7]) * M >= Row::kPast)
      blendCorners<V, M, true>(v, idx, w, inv, gradient, d0, s, acc);
    else
      blendCorners<V, M, false>(v, idx, w, inv, gradient, d0, s, acc);
  }
#pragma GCC unroll 16
  for (std::size_t k = 0; k < kVectors; ++k) {
    std::memcpy(out + kV * k, &acc[k], (k < kFull ? kV : kTail) * sizeof(float));
  }
}

// lookupPlain for the floats per probe of orders 1-5; false for other orders.
template <class V>
[[gnu::always_inline]] inline bool lookupPlainAnyOrder(const VolumeView& v, const glm::dvec3& q,
                                                       bool gradient, float* out) {
  switch (v.coeffsPerProbe() * 3) {
  case 3:
    return lookupPlain<V, 3>(v, q, gradient, out), true;
  case 12:
    return lookupPlain<V, 12>(v, q, gradient, out), true;
  case 27:
    return lookupPlain<V, 27>(v, q, gradient, out), true;
  case 48:
    return lookupPlain<V, 48>(v, q, gradient, out), true;
  case 75:
    return lookupPlain<V, 75>(v, q, gradient, out), true;
  default:
    return false;
  }
}

// 16-float vectors: half the loads of the 8-float build (order 3: 2 per row, not 4). Reached only
// when the CPU has AVX-512 (detail::kHasAvx512), like the projection kernels.
PRTLIGHT_AVX512_BEGIN
bool lookupPlainAvx512(const VolumeView& v, const glm::dvec3& q, bool gradient, float* out) {
  return lookupPlainAnyOrder<Float16>(v, q, gradient, out);
}
PRTLIGHT_AVX512_END

// No exceptions in here: they do not unwind through target_clones' dispatch (checks are in
// lookup()).
PRTLIGHT_TARGET_CLONES("arch=x86-64-v3", "default")
void lookupImpl(const VolumeView& v, const glm::dvec3& qIn, LookupMode mode,
                const glm::dvec3* normal, bool useDepth, float* out) {
  const VolumeGrid& g = v.grid;
  const std::size_t n = v.coeffsPerProbe();
  if (!normal && !(useDepth && v.depth) &&
      lookupPlainAnyOrder<Float8>(v, qIn, mode == LookupMode::Gradient, out))
    return;
  const glm::dvec3 q = glm::clamp(qIn, g.boundsMin, g.boundsMax);
  std::fill(out, out + n * 3, 0.0f);
  double w[8];
  std::size_t idx[8];
  glm::dvec3 pos[8];
  const double wsum = neighbourWeights(v, qIn, normal, useDepth, idx, w, pos);
  if (wsum <= 0.0) return;
  const std::size_t m = n * 3;
  for (int c = 0; c < 8; ++c) {
    if (w[c] == 0.0) continue;
    const float wc = float(w[c] / wsum);
    const float* l = v.coeffs + idx[c] * m;
    if (mode == LookupMode::Trilinear) {
      blendInto(out, l, wc, m);
    } else {
      // w (l + kGradientBlendWeight d . grad l), gradient rows x, y, z contiguous.
      const glm::vec3 dw = float(kGradientBlendWeight) * wc * glm::vec3(q - pos[c]);
      const float* gr = v.gradients + idx[c] * 3 * m;
      blendGradientInto(out, l, gr, gr + m, gr + 2 * m, wc, dw.x, dw.y, dw.z, m);
    }
  }
}

} // namespace

void lookup(const VolumeView& v, const glm::dvec3& q, const LookupOptions& o, float* out) {
  if (o.mode == LookupMode::Gradient && !v.gradients)
    throw Error("gradient lookup needs a volume with gradients");
  if (!v.coeffs || !v.valid) throw Error("lookup in an empty volume view");
  glm::dvec3 n;
  if (o.normal) {
    const double len = std::sqrt(glm::dot(*o.normal, *o.normal));
    if (!(len > 0.0) || !std::isfinite(len))
      throw Error("lookup normal must be finite and non-zero");
    n = *o.normal / len;
  }
  if (detail::kHasAvx512 && !o.normal && !(o.useDepth && v.depth) &&
      lookupPlainAvx512(v, q, o.mode == LookupMode::Gradient, out))
    return;
  lookupImpl(v, q, o.mode, o.normal ? &n : nullptr, o.useDepth, out);
}

ShRgb lookup(const RadianceVolume& v, const glm::dvec3& q, const LookupOptions& o) {
  std::vector<float> out(v.coeffsPerProbe() * 3);
  lookup(v.view(), q, o, out.data());
  ShRgb r(v.grid.order);
  for (std::size_t i = 0; i < v.coeffsPerProbe(); ++i)
    r.coeffs[i] = glm::dvec3(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
  return r;
}

void lookup(const VolumeView& v, const glm::dvec3& q, LookupMode mode, float* out) {
  LookupOptions o;
  o.mode = mode;
  lookup(v, q, o, out);
}

void lookup(const RadianceVolume& v, const glm::dvec3& q, LookupMode mode, float* out) {
  lookup(v.view(), q, mode, out);
}

void lookupGradient(const VolumeView& v, const glm::dvec3& q, float* out) {
  if (!v.gradients) throw Error("gradient lookup needs a volume with gradients");
  if (!v.coeffs || !v.valid) throw Error("lookup in an empty volume view");
  // The gradient rows blended with lookup()'s default weights, computed once for the three axes.
  const std::size_t m = v.coeffsPerProbe() * 3;
  std::fill(out, out + 3 * m, 0.0f);
  double w[8];
  std::size_t idx[8];
  glm::dvec3 pos[8];
  const double wsum = neighbourWeights(v, q, nullptr, true, idx, w, pos);
  if (wsum <= 0.0) return;
  for (int c = 0; c < 8; ++c) {
    if (w[c] == 0.0) continue;
    const float wc = float(w[c] / wsum);
    // Gradients are [probe][axis][coeff][rgb]: the three axes' rows are contiguous.
    const float* gr = v.gradients + idx[c] * 3 * m;
    for (std::size_t e = 0; e < 3 * m; ++e) out[e] += wc * gr[e];
  }
}

ShRgb lookup(const RadianceVolume& v, const glm::dvec3& q, LookupMode mode) {
  std::vector<float> out(v.coeffsPerProbe() * 3);
  lookup(v, q, mode, out.data());
  ShRgb r(v.grid.order);
  for (std::size_t i = 0; i < v.coeffsPerProbe(); ++i)
    r.coeffs[i] = glm::dvec3(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
  return r;
}

void gradientsFromNeighbours(RadianceVolume& v) {
  v.bake.gradients = GradientSource::Neighbours;
  const VolumeGrid& g = v.grid;
  if (v.gradients.empty()) v.gradients.assign(v.coeffs.size() * 3, 0.0f);
  const std::size_t n = v.coeffsPerProbe() * 3;
  const glm::dvec3 s = g.spacing();
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const std::size_t p = g.index(i, j, k);
        const int ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (g.dims[a] == 1) continue;
          int lo[3] = {i, j, k}, hi[3] = {i, j, k};
          lo[a] = std::max(0, ijk[a] - 1);
          hi[a] = std::min(g.dims[a] - 1, ijk[a] + 1);
          const std::size_t pl = g.index(lo[0], lo[1], lo[2]), ph = g.index(hi[0], hi[1], hi[2]);
          const double dist = (hi[a] - lo[a]) * s[a];
          for (std::size_t e = 0; e < n; ++e)
            v.gradients[(p * 3 + a) * n + e] =
                float((v.coeffs[ph * n + e] - v.coeffs[pl * n + e]) / dist);
        }
      }
}

// Measured on the gradient-safety scenes, the room drawn per pixel and the demo (docs/volume.md):
// 0.25 keeps all three at or under trilinear; 0.5 lets the room per pixel reach 1.01x, 0.9 the
// safety table's room at 9^3 1.18x; at 0.1 the demo keeps little of its gain (15.4 % against
// 9.3 % per pixel).
constexpr double kSmoothCellTolerance = 0.25;

void limitGradients(RadianceVolume& v) {
  if (v.gradients.empty()) throw Error("this volume stores no gradients");
  const VolumeGrid& g = v.grid;
  const std::size_t n = v.coeffsPerProbe() * 3;
  const glm::dvec3 s = g.spacing();
  auto minmod = [](double a, double b) {
    return a * b <= 0.0 ? 0.0 : (std::abs(a) < std::abs(b) ? a : b);
  };
  std::vector<float> limited = v.gradients;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const std::size_t p = g.index(i, j, k);
        const int ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (g.dims[a] == 1) continue;
          // One-sided differences to the valid neighbours along the axis (none: unlimited).
          std::size_t side[2] = {0, 0};
          bool has[2] = {false, false};
          for (int d = 0; d < 2; ++d) {
            int at[3] = {i, j, k};
            at[a] = ijk[a] + (d == 0 ? -1 : 1);
            if (at[a] < 0 || at[a] >= g.dims[a]) continue;
            side[d] = g.index(at[0], at[1], at[2]);
            has[d] = v.valid[side[d]] != 0;
          }
          for (std::size_t e = 0; e < n; ++e) {
            double out = v.gradients[(p * 3 + a) * n + e];
            const double here = v.coeffs[p * n + e];
            const double below = has[0] ? (here - v.coeffs[side[0] * n + e]) / s[a] : 0.0;
            const double above = has[1] ? (v.coeffs[side[1] * n + e] - here) / s[a] : 0.0;
            // Smooth across both cells: the secant slope to each neighbour agrees with the mean
            // of the two end slopes (the trapezoid rule, exact up to h^2 f'''/12), and the
            // gradients are left as they are. Only a cell where they disagree by more than
            // kSmoothCellTolerance of their size holds something the probes do not resolve (a
            // shadow edge, an occluder between them), and only then is the gradient limited.
            bool smooth = true;
            for (int d = 0; d < 2; ++d) {
              if (!has[d]) continue;
              const double secant = d == 0 ? below : above;
              const double there = v.gradients[(side[d] * 3 + a) * n + e];
              const double mismatch = std::abs(secant - 0.5 * (out + there));
              const double size = std::abs(secant) + 0.5 * (std::abs(out) + std::abs(there));
              if (mismatch > kSmoothCellTolerance * size) smooth = false;
            }
            const bool extremum = has[0] && has[1] && below * above < 0.0;
            if (!smooth && extremum) {
              // The three-point parabola's slope, the central difference, says which way the
              // peak lies between the probes. Minmod against the one-sided differences would
              // zero every such gradient, as if each extremum were a shadow edge; this keeps the
              // peak's side and bounds the overshoot by half the neighbours' difference.
              out = minmod(out, below + above);
            } else if (!smooth) {
              if (has[0]) out = minmod(out, 2.0 * below);
              if (has[1]) out = minmod(out, 2.0 * above);
            }
            limited[(p * 3 + a) * n + e] = float(out);
          }
        }
      }
  v.gradients = std::move(limited);
  v.bake.gradientLimiter = 1;
}

double maxRelativeDifference(const RadianceVolume& a, const RadianceVolume& b) {
  if (a.coeffs.size() != b.coeffs.size() || a.gradients.size() != b.gradients.size())
    throw Error("volumes of different shapes cannot be compared");
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.coeffs.size(); ++i) {
    diff = std::max(diff, std::abs(double(a.coeffs[i]) - b.coeffs[i]));
    scale = std::max(scale, std::abs(double(b.coeffs[i])));
  }
  for (std::size_t i = 0; i < a.gradients.size(); ++i)
    diff = std::max(diff, std::abs(double(a.gradients[i]) - b.gradients[i]));
  return scale > 0 ? diff / scale : diff;
}

namespace {

ShRgb combine(const ShRgb& a, double wa, const ShRgb& b, double wb, const ShRgb& c, double wc) {
  ShRgb out(a.order, a.convention);
  for (std::size_t i = 0; i < out.coeffs.size(); ++i)
    out.coeffs[i] = wa * a.coeffs[i] + wb * b.coeffs[i] + wc * c.coeffs[i];
  return out;
}

void checkSamples(const std::vector<ShRgb>& samples) {
  for (const auto& s : samples)
    if (s.order != samples[0].order || s.convention != samples[0].convention)
      throw Error("gradient samples must share order and convention");
}

} // namespace

std::vector<ShRgb> pathDerivative(const std::vector<glm::dvec3>& points,
                                  const std::vector<ShRgb>& samples) {
  const std::size_t n = points.size();
  if (n < 2 || samples.size() != n)
    throw Error("a path gradient needs >= 2 points, one sample each");
  checkSamples(samples);
  std::vector<double> h(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = glm::length(points[k + 1] - points[k]);
    if (!(h[k] > 0.0) || !std::isfinite(h[k]))
      throw Error("path points must be distinct and finite");
  }
  std::vector<ShRgb> out(n);
  const ShRgb zero(samples[0].order, samples[0].convention);
  out[0] = combine(samples[0], -1.0 / h[0], samples[1], 1.0 / h[0], zero, 0.0);
  out[n - 1] = combine(samples[n - 2], -1.0 / h[n - 2], samples[n - 1], 1.0 / h[n - 2], zero, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    // f'(x_k) for unequal steps a = h[k-1], b = h[k]: exact for quadratics.
    const double a = h[k - 1], b = h[k];
    out[k] = combine(samples[k - 1], -b / (a * (a + b)), samples[k], (b - a) / (a * b),
                     samples[k + 1], a / (b * (a + b)));
  }
  return out;
}

std::vector<PlaneGradient> planeGradient(int nu, int nv, double du, double dv,
                                         const std::vector<ShRgb>& samples) {
  if (nu < 2 || nv < 2 || samples.size() != std::size_t(nu) * nv || !(du > 0.0) || !(dv > 0.0))
    throw Error("a plane gradient needs a grid of >= 2 x 2 samples with positive spacings");
  checkSamples(samples);
  std::vector<PlaneGradient> out(samples.size());
  const ShRgb zero(samples[0].order, samples[0].convention);
  auto at = [&](int u, int v) -> const ShRgb& { return samples[std::size_t(v) * nu + u]; };
  for (int v = 0; v < nv; ++v)
    for (int u = 0; u < nu; ++u) {
      const int u0 = std::max(0, u - 1), u1 = std::min(nu - 1, u + 1);
      const int v0 = std::max(0, v - 1), v1 = std::min(nv - 1, v + 1);
      PlaneGradient& g = out[std::size_t(v) * nu + u];
      g.alongU =
          combine(at(u0, v), -1.0 / ((u1 - u0) * du), at(u1, v), 1.0 / ((u1 - u0) * du), zero, 0.0);
      g.alongV =
          combine(at(u, v0), -1.0 / ((v1 - v0) * dv), at(u, v1), 1.0 / ((v1 - v0) * dv), zero, 0.0);
    }
  return out;
}

std::size_t fillInvalidProbes(const VolumeGrid& g, const std::vector<std::uint8_t>& validIn,
                              std::vector<float>& data, std::size_t record) {
  if (validIn.size() != g.probeCount() || data.size() != g.probeCount() * record)
    throw Error("fillInvalidProbes: arrays do not match the grid");
  std::vector<std::uint8_t> valid = validIn;
  std::size_t filled = 0;
  std::vector<double> sum(record);
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::uint8_t> next = valid;
    for (int k = 0; k < g.dims.z; ++k)
      for (int j = 0; j < g.dims.y; ++j)
        for (int i = 0; i < g.dims.x; ++i) {
          const std::size_t p = g.index(i, j, k);
          if (valid[p]) continue;
          std::fill(sum.begin(), sum.end(), 0.0);
          int count = 0;
          for (int dk = -1; dk <= 1; ++dk)
            for (int dj = -1; dj <= 1; ++dj)
              for (int di = -1; di <= 1; ++di) {
                const int a = i + di, b = j + dj, c = k + dk;
                if (a < 0 || b < 0 || c < 0 || a >= g.dims.x || b >= g.dims.y || c >= g.dims.z)
                  continue;
                const std::size_t q = g.index(a, b, c);
                if (!valid[q]) continue;
                for (std::size_t e = 0; e < record; ++e) sum[e] += data[q * record + e];
                ++count;
              }
          if (count == 0) continue;
          for (std::size_t e = 0; e < record; ++e) data[p * record + e] = float(sum[e] / count);
          next[p] = 1;
          ++filled;
          changed = true;
        }
    valid = next;
  }
  return filled;
}

} // namespace prtlight
