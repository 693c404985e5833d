#pragma once
// A radiance volume as three.js r187's LightProbeGridWebGL holds it (docs/web.md): L2 radiance SH
// in three.js's basis (no Condon-Shortley phase, world axes unchanged), at cell centres of a box
// that reaches half a cell beyond prtlight's outer probes, packed in its RGBA atlas of seven
// sub-volumes stacked along Z with one padding slice at each end of each.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/volume/volume.hpp>

namespace prtlight::io {

inline constexpr int kThreeJsGridSubVolumes = 7; // 27 floats (9 RGB coefficients) in 7 RGBA texels
inline constexpr int kThreeJsGridPadding = 1;    // slices at each end of a sub-volume

struct ThreeJsGrid {
  glm::dvec3 boxMin{0.0}, boxMax{0.0}; // LightProbeGridWebGL's boundingBox
  glm::ivec3 resolution{1};            // probes per axis: prtlight's dims
  // atlas texels, RGBA, x fastest, then y, then the 7 (nz + 2) atlas slices
  std::vector<float> atlas;
  int sourceOrder = 3;          // the volume's order; three.js reads bands 0..2
  std::size_t filledProbes = 0; // invalid probes filled from their neighbours (fillInvalidProbes)
  VolumeContent content = VolumeContent::Everything;
  std::uint32_t perPixelLights = 0; // BakeRecord::perPixelLights
  int atlasDepth() const {
    return kThreeJsGridSubVolumes * (resolution.z + 2 * kThreeJsGridPadding);
  }
};

// Throws Error for a volume with non-finite coefficients. Orders 1 and 2 leave the missing bands
// zero; orders 4 and 5 are cut to L2.
ThreeJsGrid toThreeJsGrid(const RadianceVolume& volume);

// The file that web/prtlight-three reads: "PRTLGRID", a little-endian uint32 version (1) and
// header length, the JSON header (padded with spaces to 4 bytes), then the atlas as float32.
std::vector<unsigned char> encodeThreeJsGridFile(const ThreeJsGrid& grid);

} // namespace prtlight::io
