#include <prtlight/io/threejs_grid.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::io {

namespace {

constexpr int kL2 = 9;

// A single-probe axis has no spacing of its own: its cell takes the largest spacing of the others
// (1 when every axis has one probe), so three.js's normal offset of half a cell stays finite.
glm::dvec3 cellSize(const VolumeGrid& g) {
  glm::dvec3 s = g.spacing();
  const double fallback = std::max({s.x, s.y, s.z}) > 0 ? std::max({s.x, s.y, s.z}) : 1.0;
  for (int a = 0; a < 3; ++a)
    if (g.dims[a] < 2) s[a] = fallback;
  return s;
}

} // namespace

ThreeJsGrid toThreeJsGrid(const RadianceVolume& v) {
  const VolumeGrid& g = v.grid;
  ThreeJsGrid out;
  out.resolution = g.dims;
  out.sourceOrder = g.order;
  out.content = v.bake.content;
  out.perPixelLights = v.bake.perPixelLights;
  // three.js puts probe i at min + (i + 1/2) size / n: a box half a cell beyond prtlight's
  // outer probes puts them where prtlight's are.
  const glm::dvec3 cell = cellSize(g);
  out.boxMin = g.boundsMin - 0.5 * cell;
  out.boxMax = g.boundsMax + 0.5 * cell;
  if (g.dims.x < 2) out.boxMax.x = out.boxMin.x + cell.x;
  if (g.dims.y < 2) out.boxMax.y = out.boxMin.y + cell.y;
  if (g.dims.z < 2) out.boxMax.z = out.boxMin.z + cell.z;

  const std::size_t probes = g.probeCount();
  std::vector<float> records(probes * 3 * kL2, 0.0f);
  for (std::size_t p = 0; p < probes; ++p) {
    const ShRgb sh = withOrder(toConvention(v.probe(p), ShConvention::NoCondonShortley), 3);
    for (int i = 0; i < kL2; ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double c = sh.coeffs[std::size_t(i)][ch];
        if (!std::isfinite(c))
          throw Error("the volume's probe " + std::to_string(p) + " has a non-finite coefficient");
        records[p * 3 * kL2 + 3 * std::size_t(i) + ch] = float(c);
      }
  }
  out.filledProbes = fillInvalidProbes(g, v.valid, records, 3 * kL2);

  // Sub-volume t's texel holds floats 4t .. 4t + 3 of the 27 (the last one's alpha is 0).
  const std::size_t nx = std::size_t(g.dims.x), ny = std::size_t(g.dims.y);
  const int nz = g.dims.z, padded = nz + 2 * kThreeJsGridPadding;
  out.atlas.assign(nx * ny * std::size_t(out.atlasDepth()) * 4, 0.0f);
  for (int t = 0; t < kThreeJsGridSubVolumes; ++t)
    for (int slice = 0; slice < padded; ++slice) {
      const int k = std::clamp(slice - kThreeJsGridPadding, 0, nz - 1); // padding copies the edge
      const std::size_t z = std::size_t(t * padded + slice);
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::size_t p = g.index(int(i), int(j), k);
          float* texel = &out.atlas[((z * ny + j) * nx + i) * 4];
          for (int c = 0; c < 4; ++c) {
            const int f = 4 * t + c;
            texel[c] = f < 3 * kL2 ? records[p * 3 * kL2 + std::size_t(f)] : 0.0f;
          }
        }
    }
  return out;
}

std::vector<unsigned char> encodeThreeJsGridFile(const ThreeJsGrid& grid) {
  using nlohmann::json;
  json lights = json::array();
  for (int i = 0; i < 32; ++i)
    if (grid.perPixelLights >> i & 1u) lights.push_back(i);
  const glm::dvec3 size = grid.boxMax - grid.boxMin, centre = 0.5 * (grid.boxMin + grid.boxMax);
  const json header = {{"format", "prtlight-threejs-grid"},
                       {"version", 1},
                       {"three", "LightProbeGridWebGL (r187 atlas layout)"},
                       {"box",
                        {{"min", {grid.boxMin.x, grid.boxMin.y, grid.boxMin.z}},
                         {"max", {grid.boxMax.x, grid.boxMax.y, grid.boxMax.z}}}},
                       {"position", {centre.x, centre.y, centre.z}},
                       {"size", {size.x, size.y, size.z}},
                       {"resolution", {grid.resolution.x, grid.resolution.y, grid.resolution.z}},
                       {"atlas",
                        {{"width", grid.resolution.x},
                         {"height", grid.resolution.y},
                         {"depth", grid.atlasDepth()},
                         {"padding", kThreeJsGridPadding},
                         {"texel", "rgba float32"}}},
                       {"sh",
                        {{"quantity", "radiance"},
                         {"order", 3},
                         {"source_order", grid.sourceOrder},
                         {"convention", "no-condon-shortley"}}},
                       {"content", volumeContentName(grid.content)},
                       {"per_pixel_lights", lights},
                       {"filled_probes", grid.filledProbes}};
  std::string text = header.dump();
  text.append((4 - text.size() % 4) % 4, ' ');
  std::vector<unsigned char> bytes(16 + text.size() + grid.atlas.size() * 4);
  std::memcpy(bytes.data(), "PRTLGRID", 8);
  const std::uint32_t version = 1, length = std::uint32_t(text.size());
  static_assert(std::endian::native == std::endian::little, "the file is little-endian");
  std::memcpy(bytes.data() + 8, &version, 4);
  std::memcpy(bytes.data() + 12, &length, 4);
  std::memcpy(bytes.data() + 16, text.data(), text.size());
  std::memcpy(bytes.data() + 16 + text.size(), grid.atlas.data(), grid.atlas.size() * 4);
  return bytes;
}

} // namespace prtlight::io
