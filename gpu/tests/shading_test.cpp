// Ground truth for the shading terms that the GLSL mirrors: numerical integration of the visible
// cap of a spherical light with horizon clipping, brute force over an env map's texels, and the
// first-order accuracy of probe-sample extrapolation. SH truncation error is reported per order
// against an a-priori bound.
#include <prtlight/gpu/shading.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {
// Product Gauss-Legendre over the cap with 600 x 1200 points; the horizon kink limits it to ~1e-6.
constexpr double kCapQuadratureTol = 1e-5;
// The float shading path against the double SH path of the same order.
constexpr double kFloatVsDoubleRel = 1e-5;

// E = integral over the cap (half-angle tau about d) of max(0, n.w) dw, unit radiance.
double capIrradiance(const glm::dvec3& d, double tau, const glm::dvec3& n) {
  const glm::dvec3 t1 = glm::normalize(
      glm::cross(d, std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  const glm::dvec3 t2 = glm::cross(d, t1);
  static const test::GaussLegendre gl(600);
  double e = 0.0;
  const int nphi = 1200;
  for (std::size_t i = 0; i < gl.x.size(); ++i) {
    const double c = std::cos(tau) + (1.0 - std::cos(tau)) * 0.5 * (gl.x[i] + 1.0); // cos theta'
    const double wc = gl.w[i] * 0.5 * (1.0 - std::cos(tau));
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j + 0.5) / nphi;
      const glm::dvec3 w = c * d + s * (std::cos(phi) * t1 + std::sin(phi) * t2);
      e += wc * (2.0 * std::numbers::pi / nphi) * std::max(0.0, glm::dot(n, w));
    }
  }
  return e;
}
} // namespace

TEST(ShadingGroundTruth, SphericalLightCapWithHorizonClipping) {
  const glm::dvec3 c(0.0, 0.0, 0.0);
  const double r = 0.6;
  const glm::dvec3 p(0.0, -0.2, 1.5);
  const double dist = glm::length(c - p), tau = std::asin(r / dist);
  const glm::dvec3 d = (c - p) / dist;
  std::vector<double> zTail(400); // beyond kMaxOrder: the closed form itself has no limit
  discZonalFromCos(400, std::cos(tau), zTail.data());
  for (double angle : {0.0, 0.6, 1.2, 1.5, 1.8, 2.2}) { // normal vs light axis: grazing cases clip
    const glm::dvec3 n =
        glm::normalize(std::cos(angle) * d + std::sin(angle) * glm::dvec3(1, 0, 0));
    const double truth = capIrradiance(d, tau, n);
    if (angle + tau < std::numbers::pi / 2) // cap fully above the horizon: closed form
      PRTLIGHT_EXPECT_NEAR_BOUND(truth,
                                 std::numbers::pi * std::sin(tau) * std::sin(tau) * std::cos(angle),
                                 kCapQuadratureTol, prtlight::test::bounds::kDoubleRounding);
    for (int order = 2; order <= 5; ++order) {
      double bound = 0.0;
      for (int l = order; l < 400; ++l)
        bound += std::abs(clampedCosineFactor(l) * zTail[l]) *
                 std::sqrt((2 * l + 1) / (4 * std::numbers::pi));
      const double sh = evalIrradiance(sphereLight(order, c, r, p), n).x;
      Std140SphericalLight l{{float(c.x), float(c.y), float(c.z), float(r)}, {1, 1, 1, 0}};
      const double shader = shadeSphericalLight(order, l, glm::vec3(p), glm::vec3(n)).x;
      PRTLIGHT_EXPECT_NEAR_BOUND(shader, sh, kFloatVsDoubleRel * std::max(1.0, std::abs(sh)),
                                 prtlight::test::bounds::kFloatRounding)
          << "order " << order;
      PRTLIGHT_EXPECT_LE(std::abs(sh - truth), bound + kCapQuadratureTol)
          << "order " << order << " angle " << angle;
      RecordProperty("cap_order" + std::to_string(order) + "_angle" +
                         std::to_string(angle).substr(0, 3) + "_err",
                     std::to_string(std::abs(sh - truth)) + " (bound " + std::to_string(bound) +
                         ")");
    }
  }
}

// Small caps keep their relative precision: a sun 4.65 mrad across has 1 - cos tau = 1.1e-5,
// which cos tau in float carries to 0.5 % only (the zonal terms as P_{l-1} - P_{l+1} had that
// error). The float shading path against the double SH path, relative to the irradiance at normal
// incidence (pi sin^2 tau), where the test above's tolerance is absolute.
TEST(ShadingGroundTruth, SmallSphericalLightsKeepTheirRelativePrecision) {
  const glm::dvec3 p(0.3, -0.2, 1.0), d = glm::normalize(glm::dvec3(0.2, 0.3, 0.9));
  for (double tau : {1e-3, 4.65e-3, 0.05}) {
    const double dist = 50.0, r = dist * std::sin(tau);
    const glm::dvec3 c = p + dist * d;
    const double scale = std::numbers::pi * std::sin(tau) * std::sin(tau);
    for (double angle : {0.0, 0.7, 1.3}) {
      const glm::dvec3 n =
          glm::normalize(std::cos(angle) * d + std::sin(angle) * glm::dvec3(1, 0, 0));
      for (int order = 2; order <= 5; ++order) {
        const double sh = evalIrradiance(sphereLight(order, c, r, p), n).x;
        Std140SphericalLight l{{float(c.x), float(c.y), float(c.z), float(r)}, {1, 1, 1, 0}};
        const double shader = shadeSphericalLight(order, l, glm::vec3(p), glm::vec3(n)).x;
        // 2e-6: 3e-7 measured (float rounding, the light at distance 50); the old form was off by
        // 5 % at tau = 1e-3.
        PRTLIGHT_EXPECT_NEAR_BOUND(shader, sh, 2e-6 * scale, prtlight::test::bounds::kFloatRounding)
            << "tau " << tau << " angle " << angle << " order " << order;
      }
    }
  }
}

TEST(ShadingGroundTruth, EnvironmentByBruteForcePerOrder) {
  const Image map = io::loadImage("/usr/share/blender/datafiles/studiolights/world/sunset.exr");
  const ShRgb l40 = projectLatLong(map, 40);
  std::mt19937_64 rng(4);
  std::vector<glm::dvec3> normals;
  for (int k = 0; k < 24; ++k) normals.push_back(test::randomUnit(rng));
  std::vector<double> truth;
  double mean = 0.0;
  for (const auto& n : normals) {
    double e = 0.0;
    for (int row = 0; row < map.height; ++row) {
      const double w = latLongPixelSolidAngle(map.width, map.height, row);
      for (int col = 0; col < map.width; ++col) {
        const glm::dvec3 d = latLongDirection((col + 0.5) / map.width, (row + 0.5) / map.height);
        e += w * std::max(0.0, glm::dot(n, d)) * map.pixel(col, row)[0];
      }
    }
    truth.push_back(e);
    mean += e / double(normals.size());
  }
  for (int order = 2; order <= 5; ++order) {
    Scene s;
    s.shOrder = order;
    s.environment = l40;
    const ShadingBlocks b = makeShadingBlocks(s);
    double bound = 0.0;
    for (int l = order; l < 40; ++l) {
      double norm = 0.0;
      for (int m = -l; m <= l; ++m)
        norm += l40.coeffs[shIndex(l, m)].x * l40.coeffs[shIndex(l, m)].x;
      bound += std::abs(clampedCosineFactor(l)) * std::sqrt(norm) *
               std::sqrt((2 * l + 1) / (4 * std::numbers::pi));
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < normals.size(); ++k) {
      const double e = shadeEnvironment(order, b.environment, glm::vec3(normals[k])).x;
      worst = std::max(worst, std::abs(e - truth[k]));
      PRTLIGHT_EXPECT_LE(std::abs(e - truth[k]), bound + 1e-3 * mean) << "order " << order;
    }
    RecordProperty("env_order" + std::to_string(order) + "_worst_rel",
                   std::to_string(worst / mean));
    RecordProperty("env_order" + std::to_string(order) + "_bound_rel",
                   std::to_string(bound / mean));
  }
}

TEST(ShadingGroundTruth, ProbeGradientExtrapolationIsFirstOrder) {
  Scene s;
  s.shOrder = 3;
  s.sphericalLights.push_back({glm::vec3(1.5f, 1.0f, 0.5f), 0.3f, glm::vec3(10.0f)});
  const glm::vec3 p(0.0f);
  Scene withProbe = s;
  withProbe.probeSamples.push_back(probeSampleFromLights(s, p));
  Scene noGradient = withProbe;
  for (auto& g : noGradient.probeSamples[0].gradient) g = glm::dvec3(0.0);
  const ShadingBlocks direct = makeShadingBlocks(s), probe = makeShadingBlocks(withProbe),
                      flat = makeShadingBlocks(noGradient);
  const glm::vec3 n = glm::normalize(glm::vec3(1, 1, 0));
  double errPrev = 0.0;
  for (float h : {0.2f, 0.1f, 0.05f}) {
    const glm::vec3 q = p + h * glm::normalize(glm::vec3(1, 0.5f, 0.2f));
    const double exact = shadeSphericalLights(3, direct.lights, q, n).x;
    const double ext = shadeProbeSamples(3, probe.probes, q, n).x;
    const double constant = shadeProbeSamples(3, flat.probes, q, n).x;
    PRTLIGHT_EXPECT_LT(std::abs(ext - exact), 0.25 * std::abs(constant - exact))
        << "the gradient must help at h=" << h;
    if (errPrev > 0)
      PRTLIGHT_EXPECT_LT(std::abs(ext - exact), 0.35 * errPrev)
          << "second-order error expected at h=" << h;
    errPrev = std::abs(ext - exact);
  }
}

// The scene's environment window is applied before the convolution: each block coefficient is
// A_l h_l c_i, with the clamped-cosine A_l = pi, 2pi/3, pi/4 and Hanning's h_l = (1 + cos(pi l /
// w)) / 2, both written out here; a scene file names the window the same way.
TEST(ShadingBlocks, EnvironmentWindowIsAppliedBeforeTheConvolution) {
  Scene scene;
  scene.shOrder = 3;
  scene.environment = ShRgb(3);
  for (int i = 0; i < 9; ++i) scene.environment.coeffs[std::size_t(i)] = glm::dvec3(1.0 + 0.25 * i);
  scene.environmentWindow = WindowKind::Hanning;
  scene.environmentWindowCutoff = 2.5;
  const ShadingBlocks b = makeShadingBlocks(scene);
  const double pi = std::numbers::pi, lobe[3] = {pi, 2 * pi / 3, pi / 4};
  for (int i = 0; i < 9; ++i) {
    const int l = i == 0 ? 0 : i < 4 ? 1 : 2;
    const double hanning = (1.0 + std::cos(pi * l / 2.5)) / 2.0;
    PRTLIGHT_EXPECT_NEAR_BOUND(b.environment.irradiance[i].x, lobe[l] * hanning * (1.0 + 0.25 * i),
                               1e-6 * (1.0 + 0.25 * i), prtlight::test::bounds::kFloatRounding)
        << i;
  }
  scene.environmentWindow = WindowKind::None; // band 2 is untouched without a window
  EXPECT_FLOAT_EQ(makeShadingBlocks(scene).environment.irradiance[8].x, float(pi / 4 * 3.0));
}
