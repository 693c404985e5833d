#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {
// A_l against 400-point Gauss-Legendre of a polynomial: exact up to rounding.
constexpr double kFactorTol = 1e-12;
// The energy beyond band 40, which the bounds below cannot see, as a fraction of the mean
// irradiance: |A_l| < 2e-4 there, so its share is far below this.
constexpr double kUnseenTailRel = 1e-3;

const char* kWorldDir = "/usr/share/blender/datafiles/studiolights/world";

// Brute force E(n) = sum over texels of L max(0, n.w) dOmega.
glm::dvec3 bruteForceIrradiance(const Image& map, const glm::dvec3& n) {
  glm::dvec3 e(0.0);
  for (int row = 0; row < map.height; ++row) {
    const double w = latLongPixelSolidAngle(map.width, map.height, row);
    for (int col = 0; col < map.width; ++col) {
      const glm::dvec3 d = latLongDirection((col + 0.5) / map.width, (row + 0.5) / map.height);
      const double c = glm::dot(n, d);
      if (c > 0) {
        const float* p = map.pixel(col, row);
        e += w * c * glm::dvec3(p[0], p[1], p[2]);
      }
    }
  }
  return e;
}

double bandNorm(const ShRgb& c, int l, int ch) {
  double s = 0;
  for (int m = -l; m <= l; ++m) s += c.coeffs[shIndex(l, m)][ch] * c.coeffs[shIndex(l, m)][ch];
  return std::sqrt(s);
}
} // namespace

TEST(Irradiance, ClampedCosineFactorsMatchQuadrature) {
  PRTLIGHT_EXPECT_NEAR_BOUND(clampedCosineFactor(0), std::numbers::pi, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(clampedCosineFactor(1), 2 * std::numbers::pi / 3, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(clampedCosineFactor(2), std::numbers::pi / 4, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  test::GaussLegendre gl(400);
  for (int l = 0; l < 60; ++l) {
    const double ref = 2 * std::numbers::pi * gl.integrate(0, 1, [&](double x) {
      return x * std::legendre(unsigned(l), x);
    });
    PRTLIGHT_EXPECT_NEAR_BOUND(clampedCosineFactor(l), ref, kFactorTol,
                               prtlight::test::bounds::kDoubleRounding)
        << l;
  }
}

TEST(Irradiance, DirectionalLightGivesClampedCosine) {
  // E(n) of a unit directional light is max(0, n.d). The truncation error of order N is at most
  // sum_{l>=N} |A_l| (2l+1)/(4pi) (addition theorem, |P_l| <= 1), summed here numerically.
  constexpr int order = 40;
  double tail = 0.0;
  for (int l = order; l < 200000; ++l)
    tail += std::abs(clampedCosineFactor(l)) * (2 * l + 1) / (4 * std::numbers::pi);
  const glm::dvec3 d = glm::normalize(glm::dvec3(1, 1, 0));
  const ShRgb l = directionalLight(order, d);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 50; ++k) {
    const glm::dvec3 n = test::randomUnit(rng);
    PRTLIGHT_EXPECT_NEAR_BOUND(evalIrradiance(l, n).x, std::max(0.0, glm::dot(n, d)), tail,
                               "the addition theorem's tail: sum_{l>=N} |A_l| (2l+1)/(4 pi)");
  }
}

TEST(Irradiance, RealBlenderMapOrder3AgainstBruteForce) {
  const std::string path = std::string(kWorldDir) + "/forest.exr";
  ASSERT_TRUE(std::filesystem::exists(path))
      << "blender-data is not installed (scripts/install-deps.sh)";
  const Image map = io::loadImage(path);
  const ShRgb l3 = projectLatLong(map, 3), l16 = projectLatLong(map, 16);
  const ShRgb l40 = projectLatLong(map, 40);
  // Bound on the order-3 irradiance error from the energy in the higher bands: by Cauchy-Schwarz
  // and the addition theorem, |sum_m A_l L_lm y_lm(n)| <= |A_l| ||L_l|| sqrt((2l+1)/4pi).
  glm::dvec3 bound3(0.0), bound16(0.0);
  for (int l = 3; l < 40; ++l)
    for (int ch = 0; ch < 3; ++ch) {
      const double t = std::abs(clampedCosineFactor(l)) * bandNorm(l40, l, ch) *
                       std::sqrt((2 * l + 1) / (4 * std::numbers::pi));
      bound3[ch] += t;
      if (l >= 16) bound16[ch] += t;
    }
  glm::dvec3 mean(0.0);
  std::vector<glm::dvec3> normals, brute;
  std::mt19937_64 rng(8);
  for (int k = 0; k < 48; ++k) {
    normals.push_back(test::randomUnit(rng));
    brute.push_back(bruteForceIrradiance(map, normals.back()));
    mean += brute.back() / 48.0;
  }
  double worst3 = 0, worst16 = 0;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const glm::dvec3 e3 = evalIrradiance(l3, normals[k]), e16 = evalIrradiance(l16, normals[k]);
    for (int ch = 0; ch < 3; ++ch) {
      PRTLIGHT_EXPECT_LE_BOUND(std::abs(e3[ch] - brute[k][ch]),
                               bound3[ch] + kUnseenTailRel * mean[ch],
                               "the a-priori truncation bound of the test's header")
          << k;
      PRTLIGHT_EXPECT_LE_BOUND(std::abs(e16[ch] - brute[k][ch]),
                               bound16[ch] + kUnseenTailRel * mean[ch],
                               "the a-priori truncation bound of the test's header")
          << k;
      worst3 = std::max(worst3, std::abs(e3[ch] - brute[k][ch]) / mean[ch]);
      worst16 = std::max(worst16, std::abs(e16[ch] - brute[k][ch]) / mean[ch]);
    }
  }
  // Measured, for the record (docs/benchmarks.md).
  RecordProperty("order3_worst_rel", std::to_string(worst3));
  RecordProperty("order3_bound_rel", std::to_string(bound3.x / mean.x));
  RecordProperty("order16_worst_rel", std::to_string(worst16));
  RecordProperty("order16_bound_rel", std::to_string(bound16.x / mean.x));
  // Convergence: more bands, less error, by a wide margin on a real map.
  EXPECT_LT(worst16, 0.25 * worst3);
}

TEST(Irradiance, MapPixelsMatchPointEvaluation) {
  const ShRgb l = discLight(4, glm::dvec3(0.2, 1, 0.1), 0.4, glm::dvec3(1, 2, 3));
  const Image img = irradianceMap(l, 32, 16);
  for (int row : {0, 7, 15})
    for (int col : {0, 13, 31}) {
      const glm::dvec3 e = evalIrradiance(l, latLongDirection((col + 0.5) / 32, (row + 0.5) / 16));
      PRTLIGHT_EXPECT_NEAR_BOUND(img.pixel(col, row)[0], e.x, 1e-6,
                                 prtlight::test::bounds::kFloatRounding);
      PRTLIGHT_EXPECT_NEAR_BOUND(img.pixel(col, row)[2], e.z, 1e-6,
                                 prtlight::test::bounds::kFloatRounding);
    }
  EXPECT_THROW(irradianceMap(l, 0, 16), Error);
}

TEST(Windowing, HanningLanczosFactorsAndAutoRemovesNegativeLobes) {
  EXPECT_DOUBLE_EQ(windowFactor(WindowKind::Hanning, 0, 4), 1.0);
  PRTLIGHT_EXPECT_NEAR_BOUND(windowFactor(WindowKind::Hanning, 2, 4), 0.5, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(windowFactor(WindowKind::Lanczos, 2, 4),
                             std::sin(std::numbers::pi / 2) / (std::numbers::pi / 2), 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  EXPECT_EQ(windowFactor(WindowKind::Hanning, 4, 4), 0.0);
  // A small bright disc at order 9 rings: radiance goes negative far from it.
  const ShRgb ring = discLight(9, glm::dvec3(0, 1, 0), 0.15, glm::dvec3(10.0));
  auto minRadiance = [](const ShRgb& c) {
    double lo = INFINITY;
    std::mt19937_64 rng(77); // a direction set independent of the window search's Fibonacci set
    for (int k = 0; k < 20000; ++k) lo = std::min(lo, evalSh(c, test::randomUnit(rng)).x);
    return lo;
  };
  ASSERT_LT(minRadiance(ring), -1e-3);
  const double w = autoWindowCutoff(ring, false);
  ASSERT_GT(w, 1.0);
  ShRgb windowed = ring;
  for (int l = 0; l < 9; ++l)
    for (int m = -l; m <= l; ++m)
      windowed.coeffs[shIndex(l, m)] *= windowFactor(WindowKind::Hanning, l, w);
  EXPECT_GT(minRadiance(windowed), -1e-6 * ring.coeffs[0].x);
  // ... and it is the widest such window, to the search's resolution: 5% wider rings again.
  ShRgb wider = ring;
  for (int l = 0; l < 9; ++l)
    for (int m = -l; m <= l; ++m)
      wider.coeffs[shIndex(l, m)] *= windowFactor(WindowKind::Hanning, l, w * 1.05);
  EXPECT_LT(minRadiance(wider), 0.0);
  // A non-negative irradiance needs no window.
  EXPECT_EQ(autoWindowCutoff(ambientLight(3, glm::dvec3(1)), true), 0.0);
  EXPECT_THROW(parseWindowKind("gauss"), Error);
}

TEST(Irradiance, BruteForceReferenceOfAConstantMapIsPiTimesRadiance) {
  const Image map =
      latLongFromFunction(256, 128, [](const glm::dvec3&) { return glm::dvec3(2.0); });
  // Texel-centre sampling of max(0, n.w) over exact solid angles: O(h) error at the horizon.
  for (const glm::dvec3 n : {glm::dvec3(0, 1, 0), glm::normalize(glm::dvec3(1, 1, 1))})
    PRTLIGHT_EXPECT_NEAR(latLongIrradiance(map, n).x, 2.0 * std::numbers::pi, 1.2e-3);
  EXPECT_THROW(latLongIrradiance(map, glm::dvec3(0.0)), Error);
}
