#include <prtlight/core/error.hpp>
#include <prtlight/gpu/volume_texture.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/volume/volume.hpp>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
using namespace prtlight::testing;

// The GPU layout (c_k = l_k - grad l_k . p_k, filtered like the gradients) gives the gradient
// lookup's irradiance: a different evaluation of the same blend, in float.
TEST(VolumeTexture, PackedLookupEqualsTheGradientLookup) {
  RadianceVolume v = noisyVolume({5, 4, 6}, 3);
  std::fill(v.valid.begin(), v.valid.end(), 1);
  const VolumeTexture t = packVolumeTexture(v, 3);
  EXPECT_EQ(t.slabs, 27);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> x(-2.6, 2.6), y(-1.5, 1.5), z(-0.4, 3.4);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    const glm::dvec3 q(x(rng), y(rng), z(rng));
    const glm::dvec3 n = glm::normalize(glm::dvec3(x(rng), y(rng), z(rng) - 1.5));
    const glm::dvec3 expect = evalIrradiance(lookup(v, q, LookupMode::Gradient), n);
    const glm::vec3 got = shadeVolumeTexture(t, glm::vec3(q), glm::vec3(n));
    worst = std::max(worst, glm::length(glm::dvec3(got) - expect) / (1.0 + glm::length(expect)));
  }
  PRTLIGHT_EXPECT_LT(worst, 5e-5);
  RecordProperty("worst_relative", std::to_string(worst));
  // Invalid probes are filled from their neighbours: a field constant over valid probes stays so.
  RadianceVolume flat = noisyVolume({4, 4, 4}, 2);
  for (std::size_t p = 0; p < flat.grid.probeCount(); ++p) {
    for (std::size_t i = 0; i < 4 * 3; ++i)
      flat.coeffs[p * 12 + i] = flat.valid[p] ? (i < 3 ? 1.0f : 0.0f) : 50.0f;
  }
  std::fill(flat.gradients.begin(), flat.gradients.end(), 0.0f);
  const VolumeTexture ft = packVolumeTexture(flat, 2);
  const glm::vec3 e = shadeVolumeTexture(ft, glm::vec3(0.1f, 0.2f, 1.3f), glm::vec3(0, 1, 0));
  PRTLIGHT_EXPECT_NEAR_BOUND(e.x, 1.0 * std::numbers::pi * 0.28209479177387814, 1e-5,
                             prtlight::test::bounds::kFloatRounding); // A_0 l_0 y_0
  EXPECT_THROW(packVolumeTexture(RadianceVolume(flat.grid, false), 3), Error);
}

// The records hold c = l - grad l . (p - corner): relative to the volume's corner, not the world
// origin, so a volume 1 km away is looked up as precisely as one at the origin. Stored in world
// coordinates, c and grad l . q are each about 1000 times the result there and cancel in float.
TEST(VolumeTexture, FarFromTheOriginLooksUpAsPreciselyAsAtIt) {
  auto worstError = [](const glm::dvec3& offset) {
    RadianceVolume v = noisyVolume({5, 4, 6}, 3);
    std::fill(v.valid.begin(), v.valid.end(), 1);
    v.grid.boundsMin += offset;
    v.grid.boundsMax += offset;
    const VolumeTexture t = packVolumeTexture(v, 3);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(-2.0, 2.0), y(-1.0, 1.0), z(0.0, 3.0);
    double worst = 0;
    for (int k = 0; k < 500; ++k) {
      const glm::dvec3 q = offset + glm::dvec3(x(rng), y(rng), z(rng));
      const glm::dvec3 n = glm::normalize(glm::dvec3(x(rng), y(rng), z(rng) - 1.5));
      // The query as a float position, as the GPU receives it: its own rounding (6e-5 m at 1 km)
      // is part of any float pipeline, so the reference looks up the same rounded point.
      const glm::vec3 qf(q);
      const glm::dvec3 expectAtQf =
          evalIrradiance(lookup(v, glm::dvec3(qf), LookupMode::Gradient), n);
      const glm::vec3 got = shadeVolumeTexture(t, qf, glm::vec3(n));
      worst = std::max(worst,
                       glm::length(glm::dvec3(got) - expectAtQf) / (1.0 + glm::length(expectAtQf)));
    }
    return worst;
  };
  const double atOrigin = worstError(glm::dvec3(0.0));
  const double farAway = worstError(glm::dvec3(1000.0, -1000.0, 1000.0));
  RecordProperty("worst_relative_at_origin", std::to_string(atOrigin));
  RecordProperty("worst_relative_at_1km", std::to_string(farAway));
  std::printf("worst relative error: %.3g at the origin, %.3g at 1 km\n", atOrigin, farAway);
  // Measured: 2.6e-5 at the origin, 8.6e-5 at 1 km; world-origin records gave 1.4e-2 at 1 km.
  PRTLIGHT_EXPECT_LT(farAway, 2e-4); // the tolerance of PackedLookupEqualsTheGradientLookup
  PRTLIGHT_EXPECT_LT(farAway, 10 * atOrigin);
}
