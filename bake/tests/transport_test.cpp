// The bake's light transport against the reference renderer (prtlight::reference: Monte Carlo of
// the light itself, written apart from the bake). A probe's order-N SH gives its irradiance for
// any normal by Funk-Hecke; the reference's band-limited mode (bandLimit = N) estimates that very
// quantity from the true incident light, so the two differ by the bake's quadrature and the
// reference's noise alone.
#include <prtlight/bake/bake.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/reference/renderer.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>

using namespace prtlight;
using namespace prtlight::testing;

namespace {

const glm::dvec3 kNormals[] = {{0, 1, 0},  {0, -1, 0}, {1, 0, 0},          {-1, 0, 0},
                               {0, 0, 1},  {0, 0, -1}, {0.6, 0.8, 0},      {-0.6, 0.8, 0},
                               {0, 0.8, 0.6}, {0.48, 0.6, -0.64}};

ShRgb constantSky(double radiance) {
  ShRgb env(1);
  env.coeffs[0] = glm::dvec3(radiance * 2.0 * std::sqrt(std::numbers::pi));
  return env;
}

struct Comparison {
  double worst = 0;   // max over normals of |bake - reference| / mean reference irradiance
  double meanRef = 0; // mean reference irradiance (red channel) over the normals
  double worstNoise = 0; // the reference's largest standard error, same units as worst
};

// Probe at p baked with `settings` vs the reference's full-mode irradiance with `bounces + 1`
// reflections (the bake's N bounces light surfaces N times before the probe sees them).
Comparison compareProbe(const Scene& scene, const glm::dvec3& p, bake::BakeSettings settings,
                        int samples) {
  settings.grid.order = 3;
  const bake::RayScene rays(scene);
  const ShRgb probe = bake::incidentRadiance(rays, scene, p, 3, settings).radiance;
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = settings.bounces + 1;
  rs.bandLimit = 3;
  const reference::Renderer ref(scene, rs);
  Comparison c;
  std::vector<double> diff;
  std::uint64_t stream = 0;
  for (const glm::dvec3& n : kNormals) {
    const glm::dvec3 nn = glm::normalize(n);
    const auto truth = ref.irradiance(p, nn, samples, ++stream);
    const double got = evalIrradiance(probe, nn).x;
    c.meanRef += truth.value.x / std::size(kNormals);
    diff.push_back(std::abs(got - truth.value.x));
    // The reference's own noise must be far below what is asserted.
    c.worstNoise = std::max(c.worstNoise, truth.standardError.x);
  }
  for (double d : diff) c.worst = std::max(c.worst, d / c.meanRef);
  c.worstNoise /= c.meanRef;
  std::printf("worst %.4f noise %.4f mean %.4f\n", c.worst, c.worstNoise, c.meanRef);
  return c;
}

} // namespace

// A black plate hides most of a spherical light from the probe, its centre included: the old
// centre-ray test dropped the light; its visible sliver must be there.
TEST(BakeTransport, PartlyHiddenSphericalLightAgainstTheReference) {
  Scene s;
  s.materials = {Material{"black", glm::vec3(0.0f)}};
  s.meshes.push_back(box({-2.0f, 1.0f, -2.0f}, {0.05f, 1.05f, 2.0f}, false));
  s.sphericalLights.push_back({glm::vec3(0.0f, 2.0f, 0.0f), 0.3f, glm::vec3(50.0f)});
  bake::BakeSettings settings;
  settings.faceSize = 8; // nothing but the plate and the light: the texels see black
  const Comparison c = compareProbe(s, glm::dvec3(0.0), settings, 400000);
  RecordProperty("worst_relative_error", std::to_string(c.worst));
  // Measured 0.84 % (reference noise 0.58 %); the centre-ray test gave 0, a 100 % error.
  EXPECT_GT(c.meanRef, 0.2);
  EXPECT_LT(c.worst, 0.025);
}

// A large light in front of a constant sky: the sky behind the light is hidden, not added.
TEST(BakeTransport, TheSkyBehindALightIsHidden) {
  Scene s;
  s.environment = constantSky(1.0);
  s.sphericalLights.push_back({glm::vec3(0.0f, 1.0f, 0.0f), 0.5f, glm::vec3(4.0f)});
  bake::BakeSettings settings;
  const Comparison c = compareProbe(s, glm::dvec3(0.0), settings, 400000);
  RecordProperty("worst_relative_error", std::to_string(c.worst));
  // Measured 0.31 % (noise 0.15 %); adding the sky behind the light, as before, is 12 % at +y.
  EXPECT_LT(c.worst, 0.01);
}

// A floor half under a black roof, lit by a constant sky: the floor under the roof sees little
// sky, so the light it bounces to a probe under the roof is far below the unshadowed model's.
TEST(BakeTransport, ShadowedBounceUnderARoof) {
  Scene s;
  s.environment = constantSky(1.0);
  s.materials = {Material{"floor", glm::vec3(0.8f)}, Material{"black", glm::vec3(0.0f)}};
  s.meshes.push_back(box({-6.0f, -0.05f, -6.0f}, {6.0f, 0.0f, 6.0f}, false));
  Mesh roof = box({-6.0f, 1.0f, -6.0f}, {0.0f, 1.05f, 6.0f}, false);
  roof.material = 1;
  s.meshes.push_back(roof);
  bake::BakeSettings settings;
  settings.bounces = 1; // the defaults otherwise: face 32, 4 jittered rays per texel
  const Comparison c = compareProbe(s, glm::dvec3(-1.5, 0.5, 0.0), settings, 400000);
  RecordProperty("worst_relative_error", std::to_string(c.worst));
  // Measured 1.2 % against 4M reference samples (noise 0.3 %); texel-centre rays at face 16 were
  // 17.7 % off (the roof edge lines up with the texel grid).
  EXPECT_LT(c.worst, 0.04);
}
