#include <prtlight/gpu/volume_texture.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/gpu/shading.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

namespace prtlight {

VolumeTexture packVolumeTexture(const RadianceVolume& v, int order) {
  if (order < 2 || order > 5) throw Error("volume texture: shading order must be 2..5");
  if (v.gradients.empty()) throw Error("volume texture: the volume needs gradients");
  const VolumeGrid& g = v.grid;
  const std::size_t probes = g.probeCount(), nv = v.coeffsPerProbe(),
                    n = std::size_t(order) * order;
  const std::size_t record = 12 * n; // c (3n) then grad x, y, z (3n each)
  // Per probe: irradiance coefficients l and gradients, at the shading order, then c = l - g.p
  // with p relative to the volume's corner: in world coordinates, far from the origin, the two
  // large terms of c + g.q would cancel in float (about 1e-4 relative at 1 km).
  std::vector<float> data(probes * record, 0.0f);
  for (std::size_t p = 0; p < probes; ++p) {
    const glm::dvec3 pos = g.probePosition(p) - g.boundsMin;
    for (std::size_t i = 0; i < std::min(n, nv); ++i) {
      const double a = clampedCosineFactor(int(std::sqrt(double(i))));
      for (int ch = 0; ch < 3; ++ch) {
        double c = a * v.coeffs[(p * nv + i) * 3 + ch];
        for (int axis = 0; axis < 3; ++axis) {
          // Half the gradient: the blend's weight (volume.hpp, kGradientBlendWeight).
          const double grad =
              kGradientBlendWeight * a * v.gradients[((p * 3 + axis) * nv + i) * 3 + ch];
          data[p * record + 3 * n * (1 + axis) + 3 * i + ch] = float(grad);
          c -= grad * pos[axis];
        }
        data[p * record + 3 * i + ch] = float(c);
      }
    }
  }
  fillInvalidProbes(g, v.valid, data, record);
  VolumeTexture t;
  t.dims = g.dims;
  t.order = order;
  t.slabs = int(3 * n);
  t.boundsMin = glm::vec3(g.boundsMin);
  t.boundsMax = glm::vec3(g.boundsMax);
  const glm::dvec3 s = g.spacing();
  for (int a = 0; a < 3; ++a) t.invSpacing[a] = s[a] > 0 ? float(1.0 / s[a]) : 0.0f;
  const std::size_t sx = g.dims.x, sy = g.dims.y, sz = g.dims.z;
  t.texels.assign(sx * sy * sz * t.slabs * 4, 0.0f);
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const std::size_t p = g.index(i, j, k);
        for (int slab = 0; slab < t.slabs; ++slab) {
          const std::size_t z = std::size_t(slab) * sz + k;
          float* texel = &t.texels[((z * sy + j) * sx + i) * 4];
          std::copy_n(&data[p * record + 4 * slab], 4, texel);
        }
      }
  return t;
}

namespace {

// GL_LINEAR with GL_CLAMP_TO_EDGE at normalised coordinate tc of a size-texel axis.
void linearTaps(float tc, int size, int& i0, int& i1, float& w1) {
  const float u = tc * float(size) - 0.5f;
  const float f = std::floor(u);
  w1 = u - f;
  i0 = std::clamp(int(f), 0, size - 1);
  i1 = std::clamp(int(f) + 1, 0, size - 1);
}

} // namespace

glm::vec3 shadeVolumeTexture(const VolumeTexture& t, const glm::vec3& qIn, const glm::vec3& nrm) {
  const glm::vec3 q = glm::clamp(qIn, t.boundsMin, t.boundsMax);
  const int n = t.order * t.order;
  float y[25];
  shBasisF(t.order, nrm, y);
  const glm::vec3 dims(t.dims);
  const glm::vec3 local = q - t.boundsMin;
  const glm::vec3 f = glm::clamp(local * t.invSpacing, glm::vec3(0.0f), dims - 1.0f);
  const float tx = (f.x + 0.5f) / dims.x, ty = (f.y + 0.5f) / dims.y;
  int x0, x1, y0, y1;
  float wx, wy;
  linearTaps(tx, t.dims.x, x0, x1, wx);
  linearTaps(ty, t.dims.y, y0, y1, wy);
  const int depth = t.dims.z * t.slabs;
  const std::size_t sx = t.dims.x, sy = t.dims.y;
  float rec[12 * 25];
  for (int s = 0; s < t.slabs; ++s) {
    const float tz = (float(s) * dims.z + f.z + 0.5f) / (dims.z * float(t.slabs));
    int z0, z1;
    float wz;
    linearTaps(tz, depth, z0, z1, wz);
    auto at = [&](int x, int yy, int z, int c) {
      return t.texels[((std::size_t(z) * sy + yy) * sx + x) * 4 + c];
    };
    for (int c = 0; c < 4; ++c) {
      const float a = at(x0, y0, z0, c) + wx * (at(x1, y0, z0, c) - at(x0, y0, z0, c));
      const float b = at(x0, y1, z0, c) + wx * (at(x1, y1, z0, c) - at(x0, y1, z0, c));
      const float d = at(x0, y0, z1, c) + wx * (at(x1, y0, z1, c) - at(x0, y0, z1, c));
      const float e = at(x0, y1, z1, c) + wx * (at(x1, y1, z1, c) - at(x0, y1, z1, c));
      const float lo = a + wy * (b - a), hi = d + wy * (e - d);
      rec[4 * s + c] = lo + wz * (hi - lo);
    }
  }
  glm::vec3 e(0.0f);
  for (int i = 0; i < n; ++i) {
    const glm::vec3 c(rec[3 * i], rec[3 * i + 1], rec[3 * i + 2]);
    const glm::vec3 gx(rec[3 * n + 3 * i], rec[3 * n + 3 * i + 1], rec[3 * n + 3 * i + 2]);
    const glm::vec3 gy(rec[6 * n + 3 * i], rec[6 * n + 3 * i + 1], rec[6 * n + 3 * i + 2]);
    const glm::vec3 gz(rec[9 * n + 3 * i], rec[9 * n + 3 * i + 1], rec[9 * n + 3 * i + 2]);
    e += y[i] * (c + local.x * gx + local.y * gy + local.z * gz);
  }
  return e;
}

} // namespace prtlight
