// Transfer volumes (relighting a fixed scene) against re-bakes under the same sky, and furnaces
// with closed forms.
#include <prtlight/bake/bake.hpp>
#include <prtlight/bake/moving_lights.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
using namespace prtlight::testing;

namespace {

constexpr double kPi = std::numbers::pi;

// max |a - b| over every coefficient and gradient, relative to max |b|.
double relativeDifference(const RadianceVolume& a, const RadianceVolume& b) {
  EXPECT_EQ(a.coeffs.size(), b.coeffs.size());
  EXPECT_EQ(a.gradients.size(), b.gradients.size());
  double diff = 0.0, scale = 0.0;
  auto over = [&](const std::vector<float>& x, const std::vector<float>& y) {
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      diff = std::max(diff, std::abs(double(x[i]) - y[i]));
      scale = std::max(scale, std::abs(double(y[i])));
    }
  };
  over(a.coeffs, b.coeffs);
  over(a.gradients, b.gradients);
  return scale > 0.0 ? diff / scale : diff;
}

// A sky with every coefficient of order 3 set, brighter overhead (radiance stays positive).
ShRgb testSky(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  ShRgb sky(3);
  for (auto& c : sky.coeffs) c = {u(rng), u(rng), u(rng)};
  sky.coeffs[0] = glm::dvec3(4.0, 3.5, 3.0);
  sky.coeffs[2] += glm::dvec3(1.0); // y_1^0 ~ z
  return sky;
}

bake::BakeSettings roomSettings(int bounces) {
  bake::BakeSettings s;
  s.grid.boundsMin = {-0.8, 0.2, -0.8};
  s.grid.boundsMax = {0.8, 1.8, 0.8};
  s.grid.dims = {3, 3, 3};
  s.grid.order = 3;
  s.faceSize = 8;
  s.raysPerTexel = 1;
  s.lightSamples = 64;
  s.bounces = bounces;
  s.analyticGradients = true;
  return s;
}

Scene withSky(Scene s, const ShRgb& sky) {
  s.environment = sky;
  return s;
}

} // namespace

// The acceptance test of relighting: a relit volume is the volume a bake under that sky gives,
// coefficients and analytic gradients, in the room with a skylight (partly hidden sky, a light,
// coloured albedo) at one and two bounces.
TEST(TransferVolume, RelightEqualsARebakeUnderTheSameSky) {
  const Scene room = roomWithSkylight();
  for (int bounces : {1, 2}) {
    const bake::BakeSettings settings = roomSettings(bounces);
    const TransferVolume transfer = bake::bakeTransferVolume(room, settings, 3);
    ASSERT_NO_THROW(checkTransferVolume(transfer));
    const ShRgb sky = testSky(7);
    const RadianceVolume rebaked =
        bake::bakeVolume(withSky(room, sky), settings, 0, settings.grid.probeCount());
    const RadianceVolume relit = relight(transfer, sky);
    EXPECT_EQ(relit.valid, rebaked.valid);
    EXPECT_EQ(relit.depth, rebaked.depth);
    const double err = relativeDifference(relit, rebaked);
    std::printf("bounces %d: relit vs re-baked, max relative difference %.3g\n", bounces, err);
    PRTLIGHT_EXPECT_LE_BOUND(err, 1e-5, "issue 18's figure: float sums of 10 columns");
    // The sky's share is real: a sky twice as bright changes the volume.
    ShRgb brighter = sky;
    brighter *= 2.0;
    EXPECT_GT(relativeDifference(relight(transfer, brighter), rebaked), 0.05);
  }
}

// The decomposition rests on the bake being linear in the sky with fixed random streams: checked
// on re-bakes alone, with no transfer code involved.
TEST(TransferVolume, BakeIsLinearInTheSky) {
  const Scene room = roomWithSkylight();
  const bake::BakeSettings settings = roomSettings(2);
  const std::size_t all = settings.grid.probeCount();
  const ShRgb a = testSky(1), b = testSky(2);
  ShRgb sum = a;
  sum += b;
  RadianceVolume combined = bake::bakeVolume(withSky(room, a), settings, 0, all);
  const RadianceVolume vb = bake::bakeVolume(withSky(room, b), settings, 0, all);
  const RadianceVolume v0 = bake::bakeVolume(withSky(room, ShRgb(3)), settings, 0, all);
  for (std::size_t i = 0; i < combined.coeffs.size(); ++i)
    combined.coeffs[i] += vb.coeffs[i] - v0.coeffs[i];
  for (std::size_t i = 0; i < combined.gradients.size(); ++i)
    combined.gradients[i] += vb.gradients[i] - v0.gradients[i];
  const double err =
      relativeDifference(combined, bake::bakeVolume(withSky(room, sum), settings, 0, all));
  PRTLIGHT_EXPECT_LE_BOUND(err, 1e-5, prtlight::test::bounds::kFloatRounding);
  // And the transfer volume applied to the sum is the sum of its responses.
  const TransferVolume transfer = bake::bakeTransferVolume(room, settings, 3);
  RadianceVolume parts = relight(transfer, a);
  const RadianceVolume pb = relight(transfer, b), p0 = relight(transfer, ShRgb(3));
  for (std::size_t i = 0; i < parts.coeffs.size(); ++i)
    parts.coeffs[i] += pb.coeffs[i] - p0.coeffs[i];
  for (std::size_t i = 0; i < parts.gradients.size(); ++i)
    parts.gradients[i] += pb.gradients[i] - p0.gradients[i];
  PRTLIGHT_EXPECT_LE_BOUND(relativeDifference(parts, relight(transfer, sum)), 1e-5,
                           prtlight::test::bounds::kFloatRounding);
}

// Time of day: the sky turns about the vertical through 24 steps; each relight equals a re-bake
// with the turned sky.
TEST(TransferVolume, TurningTheSkyEqualsRebakingWithTheTurnedSky) {
  const Scene room = roomWithSkylight();
  bake::BakeSettings settings = roomSettings(1);
  settings.grid.dims = {2, 2, 2};
  const TransferVolume transfer = bake::bakeTransferVolume(room, settings, 3);
  const ShRgb sky = testSky(3);
  RadianceVolume relit; // reused: a per-frame relight allocates nothing after the first
  double worst = 0.0;
  for (int step = 0; step < 24; ++step) {
    const glm::dmat3 turn(
        glm::rotate(glm::dmat4(1.0), 2.0 * kPi * step / 24.0, glm::dvec3(0.2, 1.0, 0.1)));
    const ShRgb turned = rotate(sky, turn);
    relight(transfer, turned, relit);
    const double err = relativeDifference(
        relit, bake::bakeVolume(withSky(room, turned), settings, 0, settings.grid.probeCount()));
    worst = std::max(worst, err);
  }
  std::printf("24 steps: worst relative difference to a re-bake %.3g\n", worst);
  PRTLIGHT_EXPECT_LE_BOUND(worst, 1e-5, "issue 18's figure");
}

// White furnace: a closed room of albedo rho whose walls emit E. At B bounces (emission reaches
// other surfaces from the second on, bake.hpp) every probe sees E (1 + rho + ... + rho^(B-1)) from
// every direction; the sky, shut out, contributes nothing at all.
TEST(TransferVolume, WhiteFurnaceInAClosedRoom) {
  Scene closed;
  const double rho = 0.6, emitted = 1.5;
  closed.materials = {Material{"walls", glm::vec3(float(rho)), glm::vec3(float(emitted))}};
  closed.meshes.push_back(box({-1, -1, -1}, {1, 1, 1}, true));
  bake::BakeSettings settings;
  settings.grid.boundsMin = glm::dvec3(-0.8); // probes inside the room, off its walls
  settings.grid.boundsMax = glm::dvec3(0.8);
  settings.grid.dims = {3, 3, 3};
  settings.grid.order = 2;
  settings.faceSize = 8;
  settings.raysPerTexel = 0; // texel centres: their solid angles sum to 4 pi exactly
  for (int bounces : {1, 3}) {
    settings.bounces = bounces;
    const TransferVolume transfer = bake::bakeTransferVolume(closed, settings, 2);
    const double series = (1.0 - std::pow(rho, bounces)) / (1.0 - rho);
    const double expected = emitted * series * std::sqrt(4.0 * kPi); // integral of L y_0
    const RadianceVolume v = relight(transfer, testSky(5));
    double worst = 0.0, rest = 0.0;
    for (std::size_t p = 0; p < settings.grid.probeCount(); ++p) {
      const ShRgb probe = v.probe(p);
      for (int c = 0; c < 3; ++c) {
        worst = std::max(worst, std::abs(probe.coeffs[0][c] - expected) / expected);
        for (std::size_t i = 1; i < probe.coeffs.size(); ++i)
          rest = std::max(rest, std::abs(probe.coeffs[i][c]) / expected);
      }
    }
    std::printf("bounces %d: furnace relative error %.3g, non-constant terms %.3g\n", bounces,
                worst, rest);
    PRTLIGHT_EXPECT_LE_BOUND(worst, 1e-5, prtlight::test::bounds::kFloatRounding);
    PRTLIGHT_EXPECT_LE_BOUND(rest, 1e-5, prtlight::test::bounds::kFloatRounding);
    EXPECT_TRUE(std::all_of(transfer.transfer.begin(), transfer.transfer.end(), [](float f) {
      return f == 0.0f;
    })) << "a closed room sees no sky";
  }
}

// Open furnace for the sky's part: probes above a wide floor of coloured albedo rho under a
// constant sky L see L above the horizon and the floor's rho L below (its irradiance pi L, seen
// through no shadow at 1 bounce and more). The expected SH is that step projected by a dense
// quadrature of the defining integral, which shares nothing with the bake's texels.
TEST(TransferVolume, OpenFurnaceAboveAFloor) {
  Scene open;
  const glm::dvec3 rho(0.2, 0.5, 0.8);
  open.materials = {Material{"floor", glm::vec3(rho)}};
  Mesh floor;
  const float w = 1e4f;
  floor.positions = {{-w, 0, -w}, {-w, 0, w}, {w, 0, w}, {w, 0, -w}};
  floor.normals.assign(4, glm::vec3(0, 1, 0));
  floor.indices = {0, 1, 2, 0, 2, 3};
  open.meshes.push_back(floor);
  bake::BakeSettings settings;
  settings.grid.boundsMin = {-1, 0.5, -1};
  settings.grid.boundsMax = {1, 1.5, 1};
  settings.grid.dims = {2, 2, 2};
  settings.grid.order = 3;
  settings.faceSize = 16;
  settings.raysPerTexel = 16;
  settings.bounces = 2;
  const TransferVolume transfer = bake::bakeTransferVolume(open, settings, 3);
  const double L = 2.0;
  ShRgb sky(3);
  sky.coeffs[0] = glm::dvec3(L * std::sqrt(4.0 * kPi));
  // Midpoint rule in (cos theta about +y, phi): equal solid angles, exact at the horizon split.
  const int nt = 400, np = 400;
  std::vector<glm::dvec3> expected(9, glm::dvec3(0.0));
  double y[9];
  for (int a = 0; a < nt; ++a)
    for (int b = 0; b < np; ++b) {
      const double cy = -1.0 + 2.0 * (a + 0.5) / nt, s = std::sqrt(1.0 - cy * cy),
                   phi = 2.0 * kPi * (b + 0.5) / np;
      evalBasis(3, glm::dvec3(s * std::cos(phi), cy, s * std::sin(phi)), y);
      const glm::dvec3 radiance = cy > 0.0 ? glm::dvec3(L) : rho * L;
      for (int i = 0; i < 9; ++i)
        expected[std::size_t(i)] += radiance * y[i] * (4.0 * kPi / (nt * np));
    }
  const RadianceVolume v = relight(transfer, sky);
  double worst = 0.0;
  for (std::size_t p = 0; p < settings.grid.probeCount(); ++p) {
    const ShRgb probe = v.probe(p);
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst,
                         std::abs(probe.coeffs[std::size_t(i)][c] - expected[std::size_t(i)][c]) /
                             expected[0][c]);
  }
  std::printf("open furnace: worst error %.3g of the constant term\n", worst);
  PRTLIGHT_EXPECT_LT(worst, 1e-3);
}

TEST(TransferVolume, BadInputIsRefused) {
  const Scene room = roomWithSkylight();
  bake::BakeSettings settings = roomSettings(0);
  settings.grid.dims = {1, 1, 2};
  EXPECT_THROW(bake::bakeTransferVolume(room, settings, 0), Error);
  EXPECT_THROW(bake::bakeTransferVolume(room, settings, kMaxOrder + 1), Error);
  TransferVolume t = bake::bakeTransferVolume(room, settings, 2);
  ShRgb nan(2);
  nan.coeffs[1].y = std::nan("");
  EXPECT_THROW(relight(t, nan), Error);
  ShRgb malformed(2);
  malformed.coeffs.pop_back();
  EXPECT_THROW(relight(t, malformed), Error);
  t.transfer.pop_back();
  EXPECT_THROW(checkTransferVolume(t), Error);
  EXPECT_THROW(relight(t, ShRgb(2)), Error);
}

// Moving lights: the sky relit from a transfer volume of the room without its light, plus the
// light's probes refreshed where it has moved, is the bake of the room with the light there (at
// 0 bounces: a moving light's bounces are not in the probes). Without a sky the two share their
// light quadrature and agree to float rounding. With one, the light hides the sky behind it: the
// moving path takes that share out along its cap samples, the bake along its jittered texel
// rays, and they differ by the bake's quadrature of the light's silhouette (docs/relighting.md).
// Probes take a move in round-robin: after one call of budget 10, exactly 10 of 27 have it.
TEST(TransferVolume, MovingALightEqualsRebakingWithTheLightMoved) {
  Scene room = roomWithSkylight();
  const SphericalLightSource light = room.sphericalLights.front();
  Scene fixed = room;
  fixed.sphericalLights.clear();
  bake::BakeSettings settings = roomSettings(0);
  settings.lightSamples = 64;
  settings.faceSize = 16;
  settings.raysPerTexel = 4;
  const TransferVolume transfer = bake::bakeTransferVolume(fixed, settings, 3);
  bake::MovingLightProbes moving(fixed, settings.grid, settings.lightSamples, true, 3),
      ignoresHiddenSky(fixed, settings.grid, settings.lightSamples, true, 0);
  double worstWithSky = 0.0, worstIgnoring = 0.0;
  for (const glm::vec3 where : {glm::vec3(0.5f, 1.2f, 0.4f), glm::vec3(-0.3f, 0.4f, -0.9f)}) {
    SphericalLightSource moved = light;
    moved.position = where; // the second is just past the block, partly hidden from some probes
    for (auto* m : {&moving, &ignoresHiddenSky}) {
      m->setLights({moved});
      m->updateAll();
    }
    for (const ShRgb& sky : {ShRgb(3), testSky(11)}) {
      RadianceVolume relit = relight(transfer, sky), plain = relit;
      moving.addTo(relit, sky);
      ignoresHiddenSky.addTo(plain, sky);
      Scene rebakeScene = room;
      rebakeScene.environment = sky;
      rebakeScene.sphericalLights = {moved};
      const RadianceVolume rebaked =
          bake::bakeVolume(rebakeScene, settings, 0, settings.grid.probeCount());
      const double err = relativeDifference(relit, rebaked);
      if (sky.coeffs[0] == glm::dvec3(0.0)) {
        PRTLIGHT_EXPECT_LE_BOUND(err, 1e-5, prtlight::test::bounds::kFloatRounding);
      } else {
        worstWithSky = std::max(worstWithSky, err);
        worstIgnoring = std::max(worstIgnoring, relativeDifference(plain, rebaked));
      }
    }
  }
  std::printf("moved light under a sky: %.3g (%.3g without the hidden-sky term)\n", worstWithSky,
              worstIgnoring);
  PRTLIGHT_EXPECT_LT(worstWithSky, 5.5e-4);
  EXPECT_GT(worstIgnoring, 3.0 * worstWithSky);
  // Latency: a move reaches 10 probes per call.
  const ShRgb sky = testSky(11);
  RadianceVolume before = relight(transfer, sky);
  moving.addTo(before, sky);
  SphericalLightSource far = light;
  far.position = {0.7f, 1.7f, -0.7f};
  moving.setLights({far});
  EXPECT_EQ(moving.update(10), 10u);
  RadianceVolume after = relight(transfer, sky);
  moving.addTo(after, sky);
  const std::size_t n3 = 27;
  int changed = 0;
  for (std::size_t p = 0; p < settings.grid.probeCount(); ++p)
    changed += !std::equal(before.coeffs.begin() + std::ptrdiff_t(p * n3),
                           before.coeffs.begin() + std::ptrdiff_t((p + 1) * n3),
                           after.coeffs.begin() + std::ptrdiff_t(p * n3));
  EXPECT_EQ(changed, 10);
  EXPECT_THROW(
      moving.setLights({SphericalLightSource{glm::vec3(std::nanf("")), 0.1f, glm::vec3(1)}}),
      Error);
  EXPECT_THROW(bake::MovingLightProbes(fixed, settings.grid, 0), Error);
  RadianceVolume other(VolumeGrid{}, true);
  EXPECT_THROW(moving.addTo(other, sky), Error);
}

// The visibility error stated in docs/relighting.md: a partly hidden light's SH at the default 64
// shadow rays per probe and light against 16,384, at the probes where the block hides part of it.
TEST(TransferVolume, MovingLightVisibilityErrorAtTheDefaultSamples) {
  Scene fixed = roomWithSkylight();
  fixed.sphericalLights.clear();
  const bake::BakeSettings settings = roomSettings(0);
  SphericalLightSource light{glm::vec3(-0.25f, 0.35f, 0.1f), 0.15f, glm::vec3(40.0f)};
  bake::MovingLightProbes coarse(fixed, settings.grid, 64, false),
      fine(fixed, settings.grid, 16384, false);
  coarse.setLights({light});
  fine.setLights({light});
  coarse.updateAll();
  fine.updateAll();
  RadianceVolume a(settings.grid, false), b(settings.grid, false);
  coarse.addTo(a);
  fine.addTo(b);
  const double err = relativeDifference(a, b);
  std::printf("visibility error at 64 samples: %.3g of the largest coefficient\n", err);
  PRTLIGHT_EXPECT_LT(err, 3e-3);
  EXPECT_GT(err, 0.0); // some probe sees the light partly hidden
}
