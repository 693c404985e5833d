#include <prtlight/bake/transfer.hpp>

#include "core/internal/parallel_for.hpp"
#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace prtlight::bake {

namespace {

constexpr float kOffset = 1e-4f;

bool powerOfTwo(int n) {
  return n > 0 && (n & (n - 1)) == 0;
}

struct CubeDirections {
  std::vector<glm::vec3> dirs;
  std::vector<float> solidAngle;
};

// Texel index face * F^2 + row * F + col, as CubeMap and HaarSelection number them.
CubeDirections cubeDirections(int size) {
  CubeDirections c;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        c.dirs.push_back(glm::vec3(glm::normalize(cubeTexelDirection(f, size, i, j))));
        c.solidAngle.push_back(float(cubeTexelSolidAngle(size, i, j)));
      }
  return c;
}

} // namespace

VertexTransfer computeTransfer(const RayScene& rays, const std::vector<glm::vec3>& positions,
                               const std::vector<glm::vec3>& normals, const TransferSettings& s) {
  if (positions.size() != normals.size())
    throw Error("transfer: positions and normals differ in count");
  if (s.shOrder < 0 || s.shOrder > 32) throw Error("transfer: SH order must be within 0..32");
  if (s.faceSize < 1 || s.faceSize > 256 || (s.haar && !powerOfTwo(s.faceSize)))
    throw Error("transfer: face size must be 1..256 (a power of two for Haar)");
  if (s.bounces < 0 || s.bounces > 8) throw Error("transfer: bounces must be within 0..8");
  if (s.bounces > 0 &&
      (!s.triangles || s.triangles->size() % 3 != 0 || !(s.albedo >= 0.0f) || !(s.albedo < 1.0f)))
    throw Error("transfer: interreflections need the mesh's triangles and an albedo in [0, 1)");
  if (s.bounces > 0)
    for (std::uint32_t i : *s.triangles)
      if (i >= positions.size()) throw Error("transfer: a triangle index is out of range");
  VertexTransfer t;
  t.shOrder = s.shOrder;
  t.faceSize = s.faceSize;
  t.vertexCount = positions.size();
  const CubeDirections cube = cubeDirections(s.faceSize);
  const std::size_t texels = cube.dirs.size(), nc = std::size_t(s.shOrder) * s.shOrder;
  if (double(t.vertexCount) * double((s.haar ? texels : 0) + nc) > double(1ull << 31))
    throw Error("transfer: " + std::to_string(t.vertexCount) +
                " vertices at this size exceed 2^31 floats");
  // y_i(w) Omega per texel, shared by all vertices.
  std::vector<float> weightedBasis(texels * nc);
  std::vector<double> y(nc);
  for (std::size_t k = 0; k < texels && nc > 0; ++k) {
    evalBasis(s.shOrder, glm::dvec3(cube.dirs[k]), y.data());
    for (std::size_t i = 0; i < nc; ++i)
      weightedBasis[k * nc + i] = float(y[i] * cube.solidAngle[k]);
  }
  t.sh.assign(t.vertexCount * nc, 0.0f);
  if (s.haar) t.haar.assign(t.vertexCount * texels, 0.0f);
  const std::size_t nv = t.vertexCount;
  detail::parallelFor(std::size_t(0), nv, [&](std::size_t v) {
    const glm::vec3 n = glm::normalize(normals[v]);
    const glm::vec3 origin = positions[v] + kOffset * n;
    std::vector<double> acc(nc, 0.0);
    std::vector<float> haar(s.haar ? texels : 0, 0.0f);
    for (std::size_t k = 0; k < texels; ++k) {
      const float c = glm::dot(n, cube.dirs[k]);
      if (c <= 0.0f || rays.occluded(origin, cube.dirs[k], 1e30f)) continue;
      const float* wb = &weightedBasis[k * nc];
      for (std::size_t i = 0; i < nc; ++i) acc[i] += double(c) * wb[i];
      if (s.haar) haar[k] = c * cube.solidAngle[k];
    }
    for (std::size_t i = 0; i < nc; ++i) t.sh[i * nv + v] = float(acc[i]);
    if (s.haar) {
      for (int f = 0; f < 6; ++f)
        haarForward(haar.data() + std::size_t(f) * s.faceSize * s.faceSize, s.faceSize);
      for (std::size_t k = 0; k < texels; ++k) t.haar[k * nv + v] = haar[k];
    }
  });
  // Interreflection passes: each adds one more reflection off the mesh, from the last total.
  const std::vector<float> direct = s.bounces > 0 ? t.sh : std::vector<float>();
  for (int b = 0; b < s.bounces && nc > 0; ++b) {
    const std::vector<float> previous = t.sh;
    const std::vector<std::uint32_t>& tri = *s.triangles;
    const float scale = s.albedo / float(std::numbers::pi);
    detail::parallelFor(std::size_t(0), nv, [&](std::size_t v) {
      const glm::vec3 n = glm::normalize(normals[v]);
      const glm::vec3 origin = positions[v] + kOffset * n;
      std::vector<double> acc(nc, 0.0);
      for (std::size_t k = 0; k < texels; ++k) {
        const float c = glm::dot(n, cube.dirs[k]);
        if (c <= 0.0f) continue;
        const RayScene::Hit h = rays.intersect(origin, cube.dirs[k], 1e30f);
        if (!h.hit || h.backFace || h.mesh != s.meshIndex) continue;
        const std::size_t i0 = tri[3 * std::size_t(h.triangle)],
                          i1 = tri[3 * std::size_t(h.triangle) + 1],
                          i2 = tri[3 * std::size_t(h.triangle) + 2];
        const double w = double(c) * cube.solidAngle[k] * scale, w0 = w * (1.0 - h.u - h.v),
                     w1 = w * h.u, w2 = w * h.v;
        for (std::size_t i = 0; i < nc; ++i)
          acc[i] +=
              w0 * previous[i * nv + i0] + w1 * previous[i * nv + i1] + w2 * previous[i * nv + i2];
      }
      for (std::size_t i = 0; i < nc; ++i) t.sh[i * nv + v] = float(direct[i * nv + v] + acc[i]);
    });
  }
  return t;
}

namespace {

// out[v] += sum_k w_k row_k[v] over a list of (row, weight) pairs: rows streamed, one per channel
// accumulator, vectorised over vertices.
std::vector<glm::vec3> accumulateRows(const std::vector<const float*>& rows,
                                      const std::vector<glm::vec3>& weights, std::size_t nv) {
  std::vector<float> r(nv, 0.0f), g(nv, 0.0f), b(nv, 0.0f);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const float* __restrict row = rows[k];
    const float wr = weights[k].x, wg = weights[k].y, wb = weights[k].z;
    for (std::size_t v = 0; v < nv; ++v) {
      r[v] += wr * row[v];
      g[v] += wg * row[v];
      b[v] += wb * row[v];
    }
  }
  std::vector<glm::vec3> out(nv);
  for (std::size_t v = 0; v < nv; ++v) out[v] = {r[v], g[v], b[v]};
  return out;
}

} // namespace

std::vector<glm::vec3> relightSh(const VertexTransfer& t, const ShRgb& lightIn) {
  const ShRgb light = toConvention(lightIn, ShConvention::CondonShortley);
  const std::size_t nc = std::size_t(t.shOrder) * t.shOrder;
  const std::size_t m = std::min<std::size_t>(nc, light.coeffs.size());
  std::vector<const float*> rows(m);
  std::vector<glm::vec3> weights(m);
  for (std::size_t i = 0; i < m; ++i) {
    rows[i] = &t.sh[i * t.vertexCount];
    weights[i] = glm::vec3(light.coeffs[i]);
  }
  return accumulateRows(rows, weights, t.vertexCount);
}

SparseHaarLight sparseHaarLight(const CubeMap& light, std::size_t keep) {
  HaarCube h = haarTransform(light);
  keepLargest(h, keep);
  SparseHaarLight out;
  out.faceSize = light.size;
  const std::size_t f2 = std::size_t(light.size) * light.size;
  for (int f = 0; f < 6; ++f)
    for (std::size_t k = 0; k < f2; ++k) {
      const float* c = &h.coeffs.faces[f].rgb[3 * k];
      if (c[0] == 0.0f && c[1] == 0.0f && c[2] == 0.0f) continue;
      out.position.push_back(std::uint32_t(f * f2 + k));
      out.value.push_back({c[0], c[1], c[2]});
    }
  return out;
}

std::vector<glm::vec3> relightHaar(const VertexTransfer& t, const SparseHaarLight& light) {
  if (t.haar.empty()) throw Error("relightHaar: the transfer has no Haar part");
  if (light.faceSize != t.faceSize)
    throw Error("relightHaar: light and transfer face sizes differ");
  std::vector<const float*> rows(light.position.size());
  for (std::size_t k = 0; k < rows.size(); ++k)
    rows[k] = &t.haar[light.position[k] * t.vertexCount];
  return accumulateRows(rows, light.value, t.vertexCount);
}

ShadowedReference::ShadowedReference(const RayScene& rays, const std::vector<glm::vec3>& positions,
                                     const std::vector<glm::vec3>& normals, int faceSize)
    : faceSize_(faceSize), vertexCount_(positions.size()) {
  if (positions.size() != normals.size())
    throw Error("reference: positions and normals differ in count");
  if (faceSize < 1 || faceSize > 512) throw Error("reference: face size must be within 1..512");
  CubeDirections cube = cubeDirections(faceSize);
  dirs_ = std::move(cube.dirs);
  solidAngle_ = std::move(cube.solidAngle);
  visibleTexels_.resize(vertexCount_);
  detail::parallelFor(std::size_t(0), vertexCount_, [&](std::size_t v) {
    const glm::vec3 n = glm::normalize(normals[v]);
    const glm::vec3 origin = positions[v] + kOffset * n;
    for (std::size_t k = 0; k < dirs_.size(); ++k) {
      const float c = glm::dot(n, dirs_[k]);
      if (c > 0.0f && !rays.occluded(origin, dirs_[k], 1e30f))
        visibleTexels_[v].push_back({std::uint32_t(k), c * solidAngle_[k]});
    }
  });
}

std::vector<glm::vec3> ShadowedReference::irradiance(const Image& latLong,
                                                     const glm::dmat3& R) const {
  // L_rotated(w) = L(R^T w), averaged over 4 x 4 sub-texels weighted by their solid angles: a
  // point sample per texel would alias a sun of a few map texels.
  constexpr int kSub = 4;
  const int fine = faceSize_ * kSub;
  std::vector<glm::vec3> radiance(dirs_.size());
  const glm::dmat3 inverse = glm::transpose(R);
  detail::parallelFor(std::size_t(0), dirs_.size(), [&](std::size_t k) {
    const int f = int(k / (std::size_t(faceSize_) * faceSize_));
    const int j = int(k / faceSize_ % faceSize_), i = int(k % faceSize_);
    glm::dvec3 sum(0.0);
    double weight = 0.0;
    for (int b = 0; b < kSub; ++b)
      for (int a = 0; a < kSub; ++a) {
        const int fi = i * kSub + a, fj = j * kSub + b;
        const double w = cubeTexelSolidAngle(fine, fi, fj);
        sum += w * sampleLatLong(latLong,
                                 inverse * glm::normalize(cubeTexelDirection(f, fine, fi, fj)));
        weight += w;
      }
    radiance[k] = glm::vec3(sum / weight);
  });
  std::vector<glm::vec3> out(vertexCount_);
  for (std::size_t v = 0; v < vertexCount_; ++v) {
    glm::dvec3 s(0.0);
    for (const auto& [k, w] : visibleTexels_[v]) s += double(w) * glm::dvec3(radiance[k]);
    out[v] = glm::vec3(s);
  }
  return out;
}

} // namespace prtlight::bake
