#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

#include "sh/internal/sh_bands.hpp"

using namespace prtlight;
using prtlight::test::referenceSh;

namespace {
// Double basis vs std::sph_legendre: both are accurate to a few ulps times the recurrence length.
constexpr double kBasisTolDouble = 1e-11;
// Float basis: single precision over up to 30 recurrence steps.
constexpr double kBasisTolFloat = 2e-4;
// Unrolled float polynomials vs the double reference: float rounding of ~10 operations.
constexpr double kUnrolledTol = 2e-6;
// Orthonormality by exact quadrature: only rounding remains.
constexpr double kOrthoTol = 1e-11;
} // namespace

TEST(ShBasis, MatchesStdSphLegendreUpToOrder30) {
  std::mt19937_64 rng(7);
  constexpr int order = 30;
  std::vector<double> y(coeffCount(order));
  std::vector<float> yf(coeffCount(order));
  for (int k = 0; k < 200; ++k) {
    const glm::dvec3 d = test::randomUnit(rng);
    evalBasis(order, d, y.data());
    evalBasis(order, glm::vec3(d), yf.data());
    for (int l = 0; l < order; ++l)
      for (int m = -l; m <= l; ++m) {
        const double ref = referenceSh(l, m, d);
        PRTLIGHT_ASSERT_NEAR_BOUND(y[shIndex(l, m)], ref, kBasisTolDouble,
                                   prtlight::test::bounds::kDoubleRounding)
            << "l=" << l << " m=" << m;
        PRTLIGHT_ASSERT_NEAR_BOUND(yf[shIndex(l, m)], ref, kBasisTolFloat,
                                   prtlight::test::bounds::kFloatRounding)
            << "l=" << l << " m=" << m;
      }
  }
}

TEST(ShBasis, ConventionSignsOfBandOne) {
  // design.md: y1-1 = -0.488603 y, y10 = +0.488603 z, y11 = -0.488603 x.
  double y[4];
  evalBasis(2, glm::dvec3(0, 1, 0), y);
  PRTLIGHT_EXPECT_NEAR(y[1], -0.488603, 1e-6);
  evalBasis(2, glm::dvec3(0, 0, 1), y);
  PRTLIGHT_EXPECT_NEAR(y[2], 0.488603, 1e-6);
  evalBasis(2, glm::dvec3(1, 0, 0), y);
  PRTLIGHT_EXPECT_NEAR(y[3], -0.488603, 1e-6);
}

TEST(ShBasis, OrthonormalByQuadratureAtOrder30) {
  constexpr int order = 30;
  const int n = coeffCount(order);
  std::vector<double> gram(std::size_t(n) * n, 0.0), y(n);
  test::sphereQuadrature(order + 2, 2 * order + 2, [&](const glm::dvec3& d, double w) {
    evalBasis(order, d, y.data());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) gram[i * n + j] += w * y[i] * y[j];
  });
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j)
      PRTLIGHT_ASSERT_NEAR_BOUND(gram[i * n + j], i == j ? 1.0 : 0.0, kOrthoTol,
                                 prtlight::test::bounds::kDoubleRounding)
          << i << "," << j;
}

TEST(ShBasis, HighOrderStaysFiniteAndNormalised) {
  // At kMaxOrder the float path must not overflow or lose normalisation near the poles.
  std::vector<float> y(coeffCount(kMaxOrder));
  for (const glm::vec3 d :
       {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::normalize(glm::vec3(1e-4f, 0, 1))}) {
    evalBasis(kMaxOrder, d, y.data());
    // Addition theorem: sum_m y_lm(d)^2 = (2l+1)/(4 pi) for every band.
    for (int l = 0; l < kMaxOrder; ++l) {
      double s = 0;
      for (int m = -l; m <= l; ++m) {
        ASSERT_TRUE(std::isfinite(y[shIndex(l, m)]));
        s += double(y[shIndex(l, m)]) * y[shIndex(l, m)];
      }
      PRTLIGHT_ASSERT_NEAR(s, (2 * l + 1) / (4 * std::numbers::pi), 6e-6 * (2 * l + 1))
          << "l=" << l;
    }
  }
}

TEST(ShBasis, UnrolledOrders2To5MatchGeneralPath) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 500; ++k) {
    const glm::dvec3 d = test::randomUnit(rng);
    std::vector<double> ref(25);
    evalBasis(5, d, ref.data());
    float out[25];
    void (*fns[4])(const glm::vec3&, float*) = {evalBasis2, evalBasis3, evalBasis4, evalBasis5};
    for (int order = 2; order <= 5; ++order) {
      fns[order - 2](glm::vec3(d), out);
      for (int i = 0; i < order * order; ++i)
        PRTLIGHT_ASSERT_NEAR_BOUND(out[i], ref[i], kUnrolledTol,
                                   prtlight::test::bounds::kFloatRounding)
            << order << ":" << i;
      evalBasisFast(order, glm::vec3(d), out);
      for (int i = 0; i < order * order; ++i)
        PRTLIGHT_ASSERT_NEAR_BOUND(out[i], ref[i], kUnrolledTol,
                                   prtlight::test::bounds::kFloatRounding);
      // The portable path too (orders 3 and 5 take an AVX-512 kernel where the CPU has one).
      detail::evalBasisPortable(order, float(d.x), float(d.y), float(d.z), out);
      for (int i = 0; i < order * order; ++i)
        PRTLIGHT_ASSERT_NEAR_BOUND(out[i], ref[i], kUnrolledTol,
                                   prtlight::test::bounds::kFloatRounding)
            << "portable " << order << ":" << i;
    }
  }
}

TEST(ShBasis, BatchMatchesSingle) {
  std::mt19937_64 rng(5);
  // Directions in 64-direction tiles of vectors, then one by one: a count below one tile, and
  // two tiles and a remainder that is not a multiple of any vector width.
  for (std::size_t n : {37, 2 * 64 + 21}) {
    std::vector<float> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 d = test::randomUnit(rng);
      x[i] = float(d.x), y[i] = float(d.y), z[i] = float(d.z);
    }
    for (int order : {1, 2, 3, 4, 5, 6, 9}) {
      std::vector<float> out(coeffCount(order) * n), single(coeffCount(order));
      evalBasisBatch(order, n, x.data(), y.data(), z.data(), out.data());
      for (std::size_t i = 0; i < n; ++i) {
        evalBasis(order, glm::vec3(x[i], y[i], z[i]), single.data());
        for (int k = 0; k < coeffCount(order); ++k)
          PRTLIGHT_ASSERT_NEAR_BOUND(out[k * n + i], single[k], kUnrolledTol,
                                     prtlight::test::bounds::kFloatRounding)
              << "n " << n << " order " << order << " direction " << i << " coefficient " << k;
      }
    }
  }
}

TEST(ShBasis, LegendreMatchesStd) {
  double p[41];
  for (double x : {-1.0, -0.3, 0.0, 0.7, 1.0}) {
    legendreP(41, x, p);
    for (int l = 0; l < 41; ++l)
      PRTLIGHT_ASSERT_NEAR_BOUND(p[l], std::legendre(unsigned(l), x), 1e-12,
                                 prtlight::test::bounds::kDoubleRounding);
  }
}

TEST(ShBasis, RejectsBadOrderAndDirection) {
  EXPECT_THROW(checkOrder(0), Error);
  EXPECT_THROW(checkOrder(kMaxOrder + 1), Error);
  EXPECT_NO_THROW(checkOrder(kMaxOrder));
  EXPECT_THROW(unitDirection(glm::dvec3(0.0)), Error);
  EXPECT_THROW(unitDirection(glm::dvec3(NAN, 0, 1)), Error);
  EXPECT_THROW(unitDirection(glm::dvec3(INFINITY, 0, 1)), Error);
  const glm::dvec3 u = unitDirection(glm::dvec3(0, 3, 4));
  EXPECT_DOUBLE_EQ(u.y, 0.6);
}

// The basis gradient on the sphere against central differences of evalBasis along two tangent
// directions (a great-circle step of +-h).
TEST(ShBasis, GradientMatchesCentralDifferencesOnTheSphere) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const glm::dvec3 w = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    glm::dvec3 t = glm::normalize(glm::cross(w, glm::dvec3(n(rng), n(rng), n(rng))));
    double y[25], yp[25], ym[25];
    glm::dvec3 g[25];
    evalBasisGradient(5, w, y, g);
    constexpr double h = 1e-5;
    evalBasis(5, std::cos(h) * w + std::sin(h) * t, yp);
    evalBasis(5, std::cos(h) * w - std::sin(h) * t, ym);
    for (int i = 0; i < 25; ++i) {
      PRTLIGHT_EXPECT_NEAR_BOUND(glm::dot(g[i], w), 0.0, 1e-12,
                                 prtlight::test::bounds::kDoubleRounding); // tangential
      worst = std::max(worst, std::abs((yp[i] - ym[i]) / (2 * h) - glm::dot(g[i], t)));
    }
  }
  PRTLIGHT_EXPECT_LT(worst, 1.8e-9);
  double y[36];
  glm::dvec3 g[36];
  EXPECT_THROW(evalBasisGradient(6, glm::dvec3(0, 0, 1), y, g), Error);
}

// docs/conventions.md claims DirectXMath's convention. Its XMSHEvalDirection, written out here
// from its published constants (not from prtlight's code): bands 0-2 in index order l(l+1)+m with
// the Condon-Shortley phase on odd m.
TEST(ShBasis, MatchesDirectXMathsEvalDirection) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 100; ++k) {
    const glm::dvec3 d = test::randomUnit(rng);
    const double x = d.x, y = d.y, z = d.z;
    const double dxm[9] = {0.2820947917738781,
                           -0.48860251190292 * y,
                           0.4886025119029199 * z,
                           -0.48860251190292 * x,
                           0.5462742152960395 * 2.0 * x * y,
                           -1.092548430592079 * z * y,
                           0.9461746957575601 * z * z - 0.3153915652525201,
                           -1.092548430592079 * z * x,
                           0.5462742152960395 * (x * x - y * y)};
    double ours[9];
    evalBasis(3, d, ours);
    for (int i = 0; i < 9; ++i)
      PRTLIGHT_EXPECT_NEAR_BOUND(ours[i], dxm[i], 1e-12, prtlight::test::bounds::kDoubleRounding)
          << "coefficient " << i;
  }
}
