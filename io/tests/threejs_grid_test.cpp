// The three.js grid export at its edges: orders other than 3, a single-probe axis, invalid probes
// and non-finite input. The layout itself is checked against prtlight's own probe reads by
// web/prtlight-three/test/reader_test.mjs, and in a browser by tests/web/browser_test.mjs.
#include <prtlight/core/error.hpp>
#include <prtlight/io/threejs_grid.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace prtlight;

namespace {

RadianceVolume numbered(glm::ivec3 dims, int order) {
  VolumeGrid g;
  g.boundsMin = {-1, 0, 2};
  g.boundsMax = {1, 3, 6};
  g.dims = dims;
  g.order = order;
  RadianceVolume v(g, false);
  for (std::size_t i = 0; i < v.coeffs.size(); ++i) v.coeffs[i] = float(1 + i % 97) * 0.01f;
  return v;
}

// Float f (0..26) of probe (i, j, k) where three.js's shader reads it.
float atlasAt(const io::ThreeJsGrid& g, int i, int j, int k, int f) {
  const int t = f / 4, z = t * (g.resolution.z + 2) + 1 + k;
  return g.atlas[std::size_t(((z * g.resolution.y + j) * g.resolution.x + i) * 4 + f % 4)];
}

// prtlight's coefficient i of probe p, with three.js's sign (no Condon-Shortley phase: the m odd
// coefficients 1, 3, 5 and 7 of L2 flip).
float expected(const RadianceVolume& v, std::size_t p, int i, int ch) {
  const float c = v.coeffs[(p * v.coeffsPerProbe() + std::size_t(i)) * 3 + std::size_t(ch)];
  return (i == 1 || i == 3 || i == 5 || i == 7) ? -c : c;
}

} // namespace

TEST(ThreeJsGrid, OrdersBelowAndAboveL2) {
  for (int order : {1, 2, 4, 5}) {
    const RadianceVolume v = numbered({3, 2, 2}, order);
    const io::ThreeJsGrid g = io::toThreeJsGrid(v);
    EXPECT_EQ(g.sourceOrder, order);
    for (std::size_t p = 0; p < v.grid.probeCount(); ++p) {
      const int i = int(p % 3), j = int(p / 3 % 2), k = int(p / 6);
      for (int c = 0; c < 9; ++c)
        for (int ch = 0; ch < 3; ++ch) {
          const float want = c < order * order ? expected(v, p, c, ch) : 0.0f;
          EXPECT_EQ(atlasAt(g, i, j, k, 3 * c + ch), want) << "order " << order << " coeff " << c;
        }
    }
  }
}

TEST(ThreeJsGrid, BoxPutsThreeJsCellCentresOnTheProbes) {
  const io::ThreeJsGrid g = io::toThreeJsGrid(numbered({3, 1, 5}, 3));
  // x: spacing 1, so the box is half a cell wider on each side; y: one probe, its cell takes the
  // largest spacing of the others (1) and its centre is the probe; z: spacing 1.
  EXPECT_DOUBLE_EQ(g.boxMin.x, -1.5);
  EXPECT_DOUBLE_EQ(g.boxMax.x, 1.5);
  EXPECT_DOUBLE_EQ(0.5 * (g.boxMin.y + g.boxMax.y), 0.0); // the probe sits at boundsMin.y
  EXPECT_DOUBLE_EQ(g.boxMax.y - g.boxMin.y, 1.0);
  EXPECT_DOUBLE_EQ(g.boxMin.z, 1.5);
  EXPECT_DOUBLE_EQ(g.boxMax.z, 6.5);
  EXPECT_EQ(g.atlasDepth(), 7 * 7);
}

TEST(ThreeJsGrid, InvalidProbesTakeTheirValidNeighboursMean) {
  RadianceVolume v = numbered({3, 1, 1}, 3);
  v.valid = {1, 0, 1};
  const io::ThreeJsGrid g = io::toThreeJsGrid(v);
  EXPECT_EQ(g.filledProbes, 1u);
  for (int f = 0; f < 27; ++f)
    EXPECT_FLOAT_EQ(atlasAt(g, 1, 0, 0, f),
                    0.5f * (atlasAt(g, 0, 0, 0, f) + atlasAt(g, 2, 0, 0, f)));
}

TEST(ThreeJsGrid, NonFiniteCoefficientsAreRefused) {
  RadianceVolume v = numbered({2, 2, 2}, 3);
  v.coeffs[40] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(io::toThreeJsGrid(v), Error);
}

TEST(ThreeJsGrid, FileHeaderDescribesTheAtlas) {
  RadianceVolume v = numbered({2, 3, 4}, 3);
  v.bake.content = VolumeContent::SkyAndIndirect;
  v.bake.perPixelLights = 0b101;
  const auto bytes = io::encodeThreeJsGridFile(io::toThreeJsGrid(v));
  ASSERT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "PRTLGRID");
  std::uint32_t version = 0, length = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&length, bytes.data() + 12, 4);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(length % 4, 0u);
  const auto h =
      nlohmann::json::parse(std::string(bytes.begin() + 16, bytes.begin() + 16 + length));
  EXPECT_EQ(h["atlas"]["depth"], 7 * 6);
  EXPECT_EQ(h["content"], "sky-indirect");
  EXPECT_EQ(h["per_pixel_lights"], nlohmann::json::array({0, 2}));
  EXPECT_EQ(bytes.size(), 16 + length + std::size_t(2 * 3 * 42 * 4) * 4);
}
