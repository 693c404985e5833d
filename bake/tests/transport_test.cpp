// The bake's light transport against the reference renderer (prtlight::reference: Monte Carlo of
// the light itself, written apart from the bake). A probe's order-N SH gives its irradiance for
// any normal by Funk-Hecke; the reference's band-limited mode (bandLimit = N) estimates that very
// quantity from the true incident light, so the two differ by the bake's quadrature and the
// reference's noise alone.
#include <prtlight/bake/bake.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/volume/volume.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
using namespace prtlight::testing;

namespace {

const glm::dvec3 kNormals[] = {{0, 1, 0},     {0, -1, 0},        {1, 0, 0},     {-1, 0, 0},
                               {0, 0, 1},     {0, 0, -1},        {0.6, 0.8, 0}, {-0.6, 0.8, 0},
                               {0, 0.8, 0.6}, {0.48, 0.6, -0.64}};

ShRgb constantSky(double radiance) {
  ShRgb env(1);
  env.coeffs[0] = glm::dvec3(radiance * 2.0 * std::sqrt(std::numbers::pi));
  return env;
}

struct Comparison {
  double worst = 0;      // max over normals of |bake - reference| / mean reference irradiance
  double meanRef = 0;    // mean reference irradiance (red channel) over the normals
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
  PRTLIGHT_EXPECT_LT(c.worst, 0.025);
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
  PRTLIGHT_EXPECT_LT(c.worst, 0.008);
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
  // Measured 0.81 % against 4M reference samples (noise 0.3 %); texel-centre rays at face 16 were
  // 17.7 % off (the roof edge lines up with the texel grid).
  PRTLIGHT_EXPECT_LT(c.worst, 0.04);
}

// End to end: a closed room lit through a skylight by a constant sky, with a block and a small
// spherical light inside, drawn by cpu_ref looking the baked volume up per pixel (nothing else
// lights it), against the reference in full mode with the same bounces. The unshadowed bounce of
// the old bake lit the walls with the whole sky (3.3x too bright against a path tracer). The grid
// runs from wall to wall: lookups beyond the outer probes are clamped, and a grid 0.2 inside the
// walls measured 1.14x.
TEST(BakeTransport, RoomWithASkylightThroughTheVolume) {
  const Scene s = roomWithSkylight();
  const int bounces = 2, size = 48;
  bake::BakeSettings settings;
  settings.grid.boundsMin = {-0.98, 0.02, -0.98};
  settings.grid.boundsMax = {0.98, 1.98, 0.98};
  settings.grid.dims = {5, 5, 5};
  settings.grid.order = 3;
  settings.faceSize = 16;
  settings.bounces = bounces;
  RadianceVolume baked = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  gradientsFromNeighbours(baked);
  limitGradients(baked);
  Scene throughVolume = s;
  throughVolume.environment = ShRgb();
  throughVolume.sphericalLights.clear();
  throughVolume.lightingVolume = std::make_shared<RadianceVolume>(std::move(baked));
  const Image got = cpu_ref::render(throughVolume, size, size);
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = bounces + 1;
  rs.samplesPerPixel = 256;
  const reference::Result truth = reference::render(s, size, size, rs);
  double sumGot = 0, sumTruth = 0, sq = 0, sqTruth = 0;
  for (std::size_t i = 0; i < got.rgb.size(); ++i) {
    sumGot += got.rgb[i];
    sumTruth += truth.image.rgb[i];
    sq += std::pow(got.rgb[i] - truth.image.rgb[i], 2);
    sqTruth += std::pow(truth.image.rgb[i], 2);
  }
  const double ratio = sumGot / sumTruth, relRms = std::sqrt(sq / sqTruth);
  // The reference's own noise, taken out of the RMS in quadrature.
  double noise2 = 0;
  for (float e : truth.standardError.rgb) noise2 += double(e) * e;
  const double errorRms = std::sqrt(std::max(0.0, sq - noise2) / sqTruth);
  RecordProperty("mean_brightness_ratio", std::to_string(ratio));
  RecordProperty("relative_rms", std::to_string(relRms));
  RecordProperty("relative_rms_without_noise", std::to_string(errorRms));
  // Measured here: mean 1.0021 (1.005 before the ray casting was made watertight: light leaked
  // in through the room's edges), relative RMS 3.4 % without the noise (1.0012 and 3.1 % with the
  // plain slope limiter; docs/volume.md has the 1024-spp figures and an ideal probe grid's).
  PRTLIGHT_EXPECT_NEAR(ratio, 1.0, 0.0035);
  PRTLIGHT_EXPECT_LT(errorRms, 0.08);
}

// Gradient safety across a shadow edge: a light above a black plate whose edge casts a shadow
// across a 5^3 grid. Off-grid lookups against the reference's order-3 irradiance (each point's
// relative error over the 6 axis normals, averaged; norm floored at 1 % of the mean for points
// in full shadow). Unlimited neighbour differences overshoot across the edge and lose to
// trilinear; the slope limiter must bring them back to trilinear or better. Measured here (32
// points): trilinear 16.0 %, neighbours 34.1 %, limited 11.3 % (12.2 % with the plain limiter;
// 64 points in bench/volume_lookup_report.cpp: 20.6, 32.6, 15.7 %).
TEST(BakeTransport, SlopeLimitedGradientsAreSafeAcrossAShadowEdge) {
  Scene s;
  s.materials = {Material{"black", glm::vec3(0.0f)}};
  s.meshes.push_back(box({-2.0f, 0.6f, -2.0f}, {0.1f, 0.65f, 2.0f}, false));
  s.sphericalLights.push_back({glm::vec3(0.0f, 1.6f, 0.0f), 0.2f, glm::vec3(20.0f)});
  bake::BakeSettings settings;
  settings.grid.boundsMin = {-0.5, -0.5, -0.5};
  settings.grid.boundsMax = {0.5, 0.4, 0.5};
  settings.grid.dims = {5, 5, 5};
  settings.grid.order = 3;
  settings.faceSize = 8;
  RadianceVolume neighbours = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  gradientsFromNeighbours(neighbours);
  RadianceVolume limited = neighbours;
  limitGradients(limited);
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = 1;
  rs.bandLimit = 3;
  const reference::Renderer ref(s, rs);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const glm::dvec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<glm::dvec3> points;
  std::vector<double> truth, norms;
  std::uint64_t stream = 0;
  for (int k = 0; k < 32; ++k) {
    const glm::dvec3 q =
        settings.grid.boundsMin +
        glm::dvec3(u(rng), u(rng), u(rng)) * (settings.grid.boundsMax - settings.grid.boundsMin);
    points.push_back(q);
    double norm = 0;
    for (const auto& n : axes) {
      truth.push_back(ref.irradiance(q, n, 4000, ++stream).value.x);
      norm += truth.back() * truth.back();
    }
    norms.push_back(norm);
  }
  double meanNorm = 0;
  for (double v : norms) meanNorm += v / double(norms.size());
  auto error = [&](const RadianceVolume& v, LookupMode mode) {
    double err = 0;
    std::size_t k = 0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const ShRgb l = lookup(v, points[p], mode);
      double e2 = 0;
      for (const auto& n : axes) e2 += std::pow(evalIrradiance(l, n).x - truth[k++], 2);
      err += std::sqrt(e2 / std::max(norms[p], 0.01 * meanNorm)) / double(points.size());
    }
    return err;
  };
  const double tri = error(neighbours, LookupMode::Trilinear),
               raw = error(neighbours, LookupMode::Gradient),
               safe = error(limited, LookupMode::Gradient);
  RecordProperty("trilinear", std::to_string(tri));
  RecordProperty("gradient_neighbours", std::to_string(raw));
  RecordProperty("gradient_neighbours_limited", std::to_string(safe));
  EXPECT_GT(raw, tri);                 // the hazard is real here
  PRTLIGHT_EXPECT_LE(safe, 1.0 * tri); // and the limiter removes it
  PRTLIGHT_EXPECT_LT(safe, 0.8 * raw);
}
