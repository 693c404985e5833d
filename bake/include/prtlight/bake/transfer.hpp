#pragma once
// Shadowed diffuse transfer of a static mesh for relighting under distant lighting (Sloan et al.
// 2002 in SH, Ng et al. 2003 in Haar): per vertex the transfer function
//   T(w) = max(0, n . w) V(x, w)
// with V the visibility of the whole scene (self-shadowing included) cast by Embree through the
// texel directions of a virtual cube of face size F. Exit radiance under lighting L is
// albedo / pi * integral L(w) T(w) dw, and relighting is a dot product of coefficients: dense in
// SH (order^2 terms), sparse in Haar over the light's K kept terms (the cube's Haar transform is
// orthonormal, so sum_texels L T Omega = sum_k H(L)_k H(T Omega)_k).
#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <prtlight/bake/bake.hpp>
#include <prtlight/core/image.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::bake {

struct TransferSettings {
  int shOrder = 10;  // 1..32; 0: no SH transfer
  int faceSize = 32; // virtual cube per vertex; a power of two for Haar
  bool haar = true;  // keep the Haar transfer (6 F^2 floats per vertex)
  // Interreflections (Sloan et al. 2002, "interreflected transfer"), SH only: light that reaches
  // the vertex after up to `bounces` reflections off the transfer mesh itself, of grey albedo
  // `albedo`. A texel ray that meets the mesh's front at x' sees its exit radiance
  // albedo/pi integral L T_x', so the pass adds cos Omega albedo/pi times T_x' (interpolated over
  // the hit triangle) to T_x: T_b = T_0 + K T_(b-1), the Neumann series to b terms. Needs
  // `triangles` (the mesh's indices into positions) and `meshIndex` (the mesh in the RayScene);
  // rays that meet other meshes see them black. 0..8.
  int bounces = 0;
  float albedo = 0.0f;
  const std::vector<std::uint32_t>* triangles = nullptr;
  int meshIndex = 0;
};

struct VertexTransfer {
  int shOrder = 0, faceSize = 0;
  std::size_t vertexCount = 0;
  // Coefficient-major, so that relighting streams one contiguous row per light coefficient:
  std::vector<float> sh;   // [order^2][vertex]: t_i = sum_texels T y_i Omega
  std::vector<float> haar; // [6 F^2][vertex]: per face, the Haar coefficients of T Omega
};

// Throws Error for sizes out of range, positions and normals of different counts, or bounces
// without triangles (or an albedo outside [0, 1)). Multithreaded, deterministic.
VertexTransfer computeTransfer(const RayScene& rays, const std::vector<glm::vec3>& positions,
                               const std::vector<glm::vec3>& normals,
                               const TransferSettings& settings);

// integral L T dw per vertex from the light's radiance SH (any order; terms past the transfer's
// order are dropped, missing ones are zero).
std::vector<glm::vec3> relightSh(const VertexTransfer& transfer, const ShRgb& light);

// A light's K most significant Haar coefficients (area-weighted, per channel) at the transfer's
// face size: positions face * F^2 + row * F + col with their RGB values.
struct SparseHaarLight {
  int faceSize = 0;
  std::vector<std::uint32_t> position;
  std::vector<glm::vec3> value;
};
SparseHaarLight sparseHaarLight(const CubeMap& light, std::size_t keep);
std::vector<glm::vec3> relightHaar(const VertexTransfer& transfer, const SparseHaarLight& light);

// Ground truth for relighting, by a different quadrature: visibility cast through the texels of a
// finer cube (face `faceSize`, 128 by default, 16x the directions of a 32 transfer), radiance
// from the full-resolution lat-long map turned by `rotation` (light from d comes from
// rotation * d), averaged over 4 x 4 bilinear sub-samples per texel so small suns do not alias.
// Returns integral L T dw for each vertex. Visibility is cast once per vertex and reused for every
// map and rotation given.
class ShadowedReference {
public:
  ShadowedReference(const RayScene& rays, const std::vector<glm::vec3>& positions,
                    const std::vector<glm::vec3>& normals, int faceSize = 128);
  std::vector<glm::vec3> irradiance(const Image& latLong, const glm::dmat3& rotation) const;

private:
  int faceSize_;
  std::size_t vertexCount_;
  std::vector<glm::vec3> dirs_;
  std::vector<float> solidAngle_;
  std::vector<std::vector<std::pair<std::uint32_t, float>>> visibleTexels_; // (texel, cos * Omega)
};

} // namespace prtlight::bake
