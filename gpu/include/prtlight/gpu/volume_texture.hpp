#pragma once
// A radiance volume packed for per-pixel lookup on the GPU with hardware trilinear filtering
// (gpu/shaders/volume.glsl), and the CPU mirror of that shader. The gradient-aware blend
// sum_k w_k (l_k + g_k . (q - p_k)), g_k = kGradientBlendWeight grad l_k (volume.hpp), is linear
// in the probe data, so each probe stores
//   c_k = l_k - g_k . (p_k - m)   and   g_k,
// with m the volume's corner (boundsMin), both filtered with the same trilinear weights, and the
// lookup is c(q) + g(q) . (q - m) (the volume issue's "precompute c_k"). Relative to m, not
// the world origin, so that the terms do not cancel in float far from the origin. Coefficients are
// irradiance (convolved with A_l) at the shading order. Hardware filtering cannot renormalise
// around invalid probes, so packing replaces each invalid probe by the mean of its valid neighbours
// (repeated outwards; zero if none).
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/volume/volume.hpp>

namespace prtlight {

struct VolumeTexture {
  glm::ivec3 dims{1}; // probes per axis
  int order = 0;      // shading order 2..5
  int slabs = 0;      // RGBA texels per probe: 3 order^2 (c: order^2 RGB, then grad x, y, z)
  glm::vec3 boundsMin{0.0f}, boundsMax{0.0f}; // q is clamped to the box, as lookup() does
  glm::vec3 invSpacing{0.0f};                 // 0 on an axis with one probe
  // RGBA32F texels of a dims.x x dims.y x (dims.z * slabs) 3D texture, x fastest; slab s of probe
  // (i, j, k) is at z = s * dims.z + k, so filtering in z never crosses slabs.
  std::vector<float> texels;
};

// Throws Error when the volume has no gradients or the order is not 2..5.
VolumeTexture packVolumeTexture(const RadianceVolume& volume, int shadeOrder);

// Irradiance at q with normal n, as gpu/shaders/volume.glsl computes it (same texel addressing,
// clamp-to-edge trilinear filtering in float, same order of operations).
glm::vec3 shadeVolumeTexture(const VolumeTexture& texture, const glm::vec3& q, const glm::vec3& n);

} // namespace prtlight
