// The reference renderer against closed forms and quadratures that share no code with it: a
// uniform sky on a plane, a spherical light over a plane, a white furnace, the band-limited
// kernel's polynomial, a small bright sun in a lat-long and in a cube map by brute-force
// quadrature, and the band-limited mode against the SH closed form of a spherical light
// (lighting/).
#include <prtlight/core/error.hpp>
#include <prtlight/core/image.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/testing/tolerance.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

using namespace prtlight;

namespace {

constexpr double kPi = std::numbers::pi;
// Monte Carlo estimates may differ from the truth by this many standard errors (a two-sided
// Gaussian tail of 6e-5 per channel; the tests draw a few dozen).
constexpr double kSigmas = 4.0;

Mesh plane(float half, float y = 0.0f) {
  Mesh m;
  m.positions = {{-half, y, -half}, {half, y, -half}, {half, y, half}, {-half, y, half}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.indices = {0, 2, 1, 0, 3, 2};
  return m;
}

EnvironmentSource constantMap(double radiance, int width = 64, int height = 32) {
  auto map = std::make_shared<Image>(width, height);
  for (float& v : map->rgb) v = float(radiance);
  EnvironmentSource s;
  s.kind = EnvironmentSource::Kind::LatLongMap;
  s.latLong = map;
  return s;
}

void expectWithinNoise(const reference::Renderer::Estimate& e, const glm::dvec3& truth,
                       double absolute, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    PRTLIGHT_EXPECT_LE(std::abs(e.value[c] - truth[c]), kSigmas * e.standardError[c] + absolute)
        << what << " channel " << c << ": " << e.value[c] << " vs " << truth[c] << " (sigma "
        << e.standardError[c] << ")";
}

// The small-sun tests' check: 8,192 unshadowed estimates at the origin agree with the quadrature
// `truth` within their noise, and importance sampling keeps that noise small.
void expectSunFound(const Scene& s, const glm::dvec3& n, double truth) {
  reference::Settings settings;
  settings.mode = reference::Mode::Unshadowed;
  const auto e = reference::Renderer(s, settings).irradiance({0, 0, 0}, n, 8192);
  expectWithinNoise(e, glm::dvec3(truth), 2e-3 * truth, "sun");
  PRTLIGHT_EXPECT_LT(e.standardError.x, 0.005 * truth)
      << "importance sampling should find the sun"; // measured 0.0022-0.0023
  ::testing::Test::RecordProperty("relative_error", std::to_string(e.value.x / truth - 1));
  ::testing::Test::RecordProperty("relative_standard_error",
                                  std::to_string(e.standardError.x / truth));
}

} // namespace

TEST(Reference, UniformSkyOnAPlaneIsPiL) {
  for (bool map : {false, true}) {
    Scene s;
    s.meshes.push_back(plane(2.0f));
    if (map) {
      s.environmentSources.push_back(constantMap(0.7));
    } else {
      EnvironmentSource h;
      h.kind = EnvironmentSource::Kind::Hemisphere;
      h.sky = h.ground = glm::dvec3(0.7);
      s.environmentSources.push_back(h);
    }
    reference::Settings settings;
    const reference::Renderer r(s, settings);
    const auto e = r.irradiance({0.3, 0.0, -0.2}, {0, 1, 0}, 4096);
    expectWithinNoise(e, glm::dvec3(kPi * 0.7), 1e-9, map ? "constant map" : "hemisphere");
    PRTLIGHT_EXPECT_LT(e.standardError.x, 0.015 * kPi * 0.7);
    RecordProperty(map ? "map_relative_error" : "sky_relative_error",
                   std::to_string(std::abs(e.value.x / (kPi * 0.7) - 1)));
  }
}

TEST(Reference, SphericalLightOverAPlaneIsPiLSin2TauCosAlpha) {
  // Fully above the horizon, the cap's irradiance is pi L sin^2(tau) cos(alpha), alpha the angle
  // of its centre from the normal (Snyder 1996, "Area light sources for real-time graphics").
  const double radius = 0.3, distance = 2.0, alpha = 0.6;
  const glm::dvec3 p(0.1, 0.0, 0.2);
  const glm::dvec3 centre = p + distance * glm::dvec3(std::sin(alpha), std::cos(alpha), 0.0);
  Scene s;
  s.meshes.push_back(plane(3.0f));
  s.sphericalLights.push_back({glm::vec3(centre), float(radius), glm::vec3(5.0f, 4.0f, 3.0f)});
  const double sinTau = radius / distance;
  const glm::dvec3 truth = kPi * glm::dvec3(5, 4, 3) * sinTau * sinTau * std::cos(alpha);
  for (auto mode : {reference::Mode::Unshadowed, reference::Mode::Full}) {
    reference::Settings settings;
    settings.mode = mode;
    const auto e = reference::Renderer(s, settings).irradiance(p, {0, 1, 0}, 4096);
    expectWithinNoise(e, glm::dvec3(truth), 1e-3 * truth.x, "spherical light");
  }
  // A blocker between them leaves nothing in Full mode: the shadow ray runs to the sphere.
  s.meshes.push_back(plane(0.5f, 0.8f));
  s.meshes.back().positions = {
      {-0.6f, 0.9f, -0.3f}, {1.5f, 0.9f, -0.3f}, {1.5f, 0.9f, 0.7f}, {-0.6f, 0.9f, 0.7f}};
  reference::Settings full;
  const auto blocked = reference::Renderer(s, full).irradiance(p, {0, 1, 0}, 512);
  EXPECT_EQ(blocked.value.x, 0.0);
}

TEST(Reference, WhiteFurnaceSumsTheBounces) {
  // Inside a closed sphere of emission L and albedo rho, light that has been reflected k times
  // carries L rho^k: a point at the centre with `bounces` = N sees pi L (1 + ... + rho^(N-1)).
  const double rho = 0.5, emitted = 1.0;
  Scene s;
  s.materials = {Material{"wall", glm::vec3(float(rho)), glm::vec3(float(emitted))}};
  s.meshes.push_back(makeSphere(glm::vec3(0.0f), 1.0f, 24));
  for (int bounces : {1, 2, 4}) {
    reference::Settings settings;
    settings.bounces = bounces;
    const auto e = reference::Renderer(s, settings).irradiance({0.1, -0.2, 0.05}, {0, 1, 0}, 2048);
    double series = 0;
    for (int k = 0; k < bounces; ++k) series += std::pow(rho, k);
    expectWithinNoise(e, glm::dvec3(kPi * emitted * series), 1e-9,
                      "furnace, bounces " + std::to_string(bounces));
  }
}

TEST(Reference, BandLimitedKernelIsTheTruncatedClampedCosine) {
  for (double x : {-1.0, -0.4, 0.0, 0.3, 0.9, 1.0}) {
    // A_0 / (4 pi) + A_1 3 / (4 pi) x + A_2 5 / (4 pi) P_2(x), with A = pi, 2 pi / 3, pi / 4.
    const double order3 = 0.25 + 0.5 * x + 5.0 / 16.0 * (3 * x * x - 1) / 2;
    PRTLIGHT_EXPECT_NEAR_BOUND(reference::bandLimitedCosine(3, x), order3, 1e-14,
                               prtlight::test::bounds::kDoubleRounding)
        << x;
  }
  // High orders approach max(0, x) away from the kink at 0.
  PRTLIGHT_EXPECT_NEAR(reference::bandLimitedCosine(16, 0.5), 0.5, 0.008);
  PRTLIGHT_EXPECT_NEAR(reference::bandLimitedCosine(16, -0.5), 0.0, 0.008);
}

TEST(Reference, SmallBrightSunInAMapMatchesBruteForceQuadrature) {
  // A dim sky with a 2 x 2 texel sun: importance sampling must find the sun, and MIS with the
  // cosine strategy must not count it twice. Truth: every texel's radiance x its exact solid
  // angle x the cosine, integrated over 16 x 16 sub-texels.
  const int w = 128, h = 64;
  auto map = std::make_shared<Image>(w, h);
  for (float& v : map->rgb) v = 0.05f;
  for (int j = 20; j < 22; ++j)
    for (int i = 80; i < 82; ++i)
      for (int c = 0; c < 3; ++c) map->pixel(i, j)[c] = 2000.0f;
  EnvironmentSource src;
  src.kind = EnvironmentSource::Kind::LatLongMap;
  src.latLong = map;
  Scene s;
  s.meshes.push_back(plane(2.0f));
  s.environmentSources.push_back(src);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, -0.2));
  double truth = 0;
  const int sub = 16;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int b = 0; b < sub; ++b)
        for (int a = 0; a < sub; ++a) {
          const double theta0 = kPi * (j + double(b) / sub) / h,
                       theta1 = kPi * (j + double(b + 1) / sub) / h;
          const double phi = 2 * kPi * ((i + (a + 0.5) / sub) / w - 0.5);
          const double theta = 0.5 * (theta0 + theta1);
          const glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta),
                             std::sin(theta) * std::sin(phi));
          const double omega = 2 * kPi / (w * sub) * (std::cos(theta0) - std::cos(theta1));
          truth += map->pixel(i, j)[0] * omega * std::max(0.0, glm::dot(n, d));
        }
  expectSunFound(s, n, truth);
}

TEST(Reference, SmallBrightSunInACubeMapMatchesBruteForceQuadrature) {
  // The cube sampler's twin of the lat-long test: a 2 x 2 texel sun on +Y near an edge of the
  // face. Truth: each texel's radiance x the cosine, integrated over 16 x 16 sub-texels with the
  // face's area element ds dt / (1 + s^2 + t^2)^(3/2).
  const int size = 32;
  CubeMap cube;
  cube.size = size;
  for (Image& face : cube.faces) {
    face = Image(size, size);
    for (float& v : face.rgb) v = 0.05f;
  }
  for (int j = 3; j < 5; ++j)
    for (int i = 20; i < 22; ++i)
      for (int c = 0; c < 3; ++c) cube.faces[2].pixel(i, j)[c] = 2000.0f;
  EnvironmentSource src;
  src.kind = EnvironmentSource::Kind::CubeMap;
  src.cube = std::make_shared<CubeMap>(cube);
  Scene s;
  s.meshes.push_back(plane(2.0f));
  s.environmentSources.push_back(src);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, -0.2));
  double truth = 0;
  const int sub = 16;
  const double step = 2.0 / (size * sub);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i)
        for (int b = 0; b < sub; ++b)
          for (int a = 0; a < sub; ++a) {
            const double sc = -1.0 + (i * sub + a + 0.5) * step;
            const double tc = -1.0 + (j * sub + b + 0.5) * step;
            const glm::dvec3 d = cubeFaceDirection(f, sc, tc);
            const double r2 = glm::dot(d, d);
            const double omega = step * step / (r2 * std::sqrt(r2));
            truth += cube.faces[f].pixel(i, j)[0] * omega *
                     std::max(0.0, glm::dot(n, d / std::sqrt(r2)));
          }
  expectSunFound(s, n, truth);
}

TEST(Reference, BandLimitedModeEqualsTheShClosedForm) {
  // E from the SH of a spherical light (lighting/'s zonal closed form, then A_l) equals the
  // reference's integral of the light against the order-N kernel: the level-(b) identity.
  const glm::dvec3 centre(0.8, 1.4, -0.3), p(0.0, 0.0, 0.0);
  const double radius = 0.5;
  Scene s;
  s.sphericalLights.push_back({glm::vec3(centre), float(radius), glm::vec3(3.0f, 2.0f, 1.0f)});
  // Nothing to shadow here, so the full mode's band-limited estimate (a perfect order-N probe at
  // p) is the same integral.
  for (int order : {2, 3, 5})
    for (auto mode : {reference::Mode::Unshadowed, reference::Mode::Full}) {
      reference::Settings settings;
      settings.mode = mode;
      settings.bandLimit = order;
      const reference::Renderer r(s, settings);
      for (const glm::dvec3 n :
           {glm::dvec3(0, 1, 0), glm::normalize(glm::dvec3(1, -0.3, 0.2)), glm::dvec3(0, -1, 0)}) {
        const glm::dvec3 sh =
            evalIrradiance(sphereLight(order, centre, radius, p, glm::dvec3(3, 2, 1)), n);
        const auto e = r.irradiance(p, n, 8192);
        expectWithinNoise(e, sh, 1e-9, "order " + std::to_string(order));
      }
    }
}

TEST(Reference, DeterministicPerSeedAndRejectsBadSettings) {
  Scene s;
  s.meshes.push_back(makeSphere(glm::vec3(0.0f), 1.0f, 24));
  s.sphericalLights.push_back({glm::vec3(2, 2, 2), 0.3f, glm::vec3(10.0f)});
  s.camera.position = {0, 0, 4};
  reference::Settings settings;
  settings.samplesPerPixel = 8;
  const auto a = reference::render(s, 24, 24, settings), b = reference::render(s, 24, 24, settings);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  settings.seed = 2;
  const auto c = reference::render(s, 24, 24, settings);
  EXPECT_NE(a.image.rgb, c.image.rgb);
  EXPECT_GT(a.meanRadiance, 0.0);
  settings.samplesPerPixel = 0;
  EXPECT_THROW(reference::Renderer(s, settings), Error);
  settings.samplesPerPixel = 4;
  settings.bandLimit = 40;
  EXPECT_THROW(reference::Renderer(s, settings), Error);
}

// The score on images worked by hand: a 2 x 1 truth (1, 3 in every channel) with standard error
// 0.1, against got = 1.1 x truth: brightness ratio 1.1; squared difference 3 x (0.01 + 0.09) =
// 0.3, noise 6 x 0.01 = 0.06, truth 3 x (1 + 9) = 30, so RMS sqrt(0.24 / 30). Noise larger than the
// difference floors at 0; a size mismatch is an error.
TEST(Reference, ScoreTakesTheNoiseOutInQuadrature) {
  reference::Result truth;
  truth.image = Image(2, 1);
  truth.standardError = Image(2, 1);
  Image got(2, 1);
  for (int c = 0; c < 3; ++c) {
    truth.image.rgb[c] = 1.0f, truth.image.rgb[3 + c] = 3.0f;
    truth.standardError.rgb[c] = truth.standardError.rgb[3 + c] = 0.1f;
    got.rgb[c] = 1.1f, got.rgb[3 + c] = 3.3f;
  }
  const reference::Score s = reference::score(got, truth);
  EXPECT_NEAR(s.brightnessRatio, 1.1, 1e-6);
  EXPECT_NEAR(s.relativeRms, std::sqrt(0.24 / 30.0), 1e-6);
  Image loud(2, 1);
  std::fill(loud.rgb.begin(), loud.rgb.end(), 1.0f);
  EXPECT_EQ(reference::score(got, truth, &loud).relativeRms, 0.0);
  EXPECT_THROW(reference::score(Image(1, 1), truth), Error);
}
