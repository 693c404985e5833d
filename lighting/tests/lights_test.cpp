#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

#include "lighting/internal/cap_lights.hpp"

using namespace prtlight;

namespace {
// The seed prints its constants to 10 significant digits.
constexpr double kSeedTableTol = 5e-9;
// 200-point Gauss-Legendre of a smooth integrand: near machine precision.
constexpr double kQuadratureTol = 1e-11;
// Stratified Monte Carlo with 4M samples of a discontinuous (cap) integrand: error ~ 1e-4.
constexpr double kMonteCarloTol = 1.8e-4;
// Float fast path against the double path.
constexpr double kFastPathTol = 2e-5;

// The seed's table ("Analytical Solutions (SH)"), bands 0-4, as printed.
double seedDisc(int l, double t) {
  const double c = std::cos(t), s = std::sin(t);
  switch (l) {
  case 0:
    return -1.772453851 * c + 1.772453851;
  case 1:
    return 1.534990062 * s * s;
  case 2:
    return -1.981663648 * c * c * c + 1.981663648 * c;
  case 3:
    return -2.930920064 * std::pow(c, 4) + 3.517104076 * c * c - .5861840127;
  case 4:
    return -4.652691359 * std::pow(c, 5) + 6.646701941 * std::pow(c, 3) - 1.994010582 * c;
  }
  return NAN;
}
} // namespace

TEST(DiscLight, ReproducesSeedTable) {
  for (double tau = 0.0; tau <= std::numbers::pi + 1e-12; tau += std::numbers::pi / 64) {
    const auto z = discZonal(5, tau);
    for (int l = 0; l < 5; ++l)
      PRTLIGHT_EXPECT_NEAR_BOUND(z[l], seedDisc(l, tau), kSeedTableTol,
                                 "the seed table prints 9 decimals")
          << "l=" << l << " tau=" << tau;
  }
}

TEST(DiscLight, ZonalMatchesDefiningIntegralToBand40) {
  // z_l = 2 pi integral_0^tau y_l0(theta) sin(theta) dtheta, with y_l0 from std::sph_legendre.
  test::GaussLegendre gl(200);
  for (double tau : {0.01, 0.3, 1.0, 2.0, 3.1}) {
    const auto z = discZonal(41, tau);
    for (int l = 0; l < 41; ++l) {
      const double ref = 2 * std::numbers::pi * gl.integrate(0.0, tau, [&](double t) {
        return std::sph_legendre(unsigned(l), 0u, t) * std::sin(t);
      });
      PRTLIGHT_ASSERT_NEAR_BOUND(z[l], ref, kQuadratureTol, prtlight::test::bounds::kDoubleRounding)
          << "l=" << l << " tau=" << tau;
    }
  }
}

TEST(DiscLight, RotatedDiscMatchesMonteCarloOfCap) {
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  const double tau = 0.6;
  const glm::dvec3 color(1.0, 0.5, 2.0);
  const ShRgb analytic = discLight(6, axis, tau, color);
  const ShRgb mc = projectMonteCarlo(
      [&](const glm::dvec3& d) {
        return glm::dot(d, axis) > std::cos(tau) ? color : glm::dvec3(0.0);
      },
      6, 4'000'000, 11);
  for (int i = 0; i < 36; ++i)
    for (int ch = 0; ch < 3; ++ch)
      PRTLIGHT_EXPECT_NEAR(analytic.coeffs[i][ch], mc.coeffs[i][ch], kMonteCarloTol * color[ch])
          << i;
}

// Reference: the seed's closed-form zonal table rotated to the axis with std::sph_legendre
// (l_lm = sqrt(4 pi / (2l+1)) z_l y_lm(axis), Sloan05), nothing from prtlight.
TEST(DiscLight, FastFloatPathMatchesTheSeedTableRotated) {
  std::mt19937_64 rng(21);
  for (int k = 0; k < 40; ++k) {
    const glm::dvec3 axis = test::randomUnit(rng);
    const double tau = std::numbers::pi * (k + 0.5) / 40.0;
    const glm::dvec3 color(1.0, 2.0, 3.0);
    for (int order = 1; order <= 5; ++order) {
      // The entry point (the AVX-512 order-3 kernel where the CPU has it) and the portable path.
      glm::vec3 out[25], portable[25];
      discLightFast(order, glm::vec3(axis * 3.0), float(tau), glm::vec3(color), out); // not unit
      detail::discLightFastPortable(order, glm::vec3(axis * 0.5), float(tau), glm::vec3(color),
                                    portable);
      for (int l = 0; l < order; ++l)
        for (int m = -l; m <= l; ++m) {
          const double want = std::sqrt(4.0 * std::numbers::pi / (2 * l + 1)) * seedDisc(l, tau) *
                              test::referenceSh(l, m, axis);
          for (int ch = 0; ch < 3; ++ch) {
            PRTLIGHT_ASSERT_NEAR_BOUND(out[l * (l + 1) + m][ch], want * color[ch],
                                       kFastPathTol * color[ch],
                                       prtlight::test::bounds::kFloatRounding)
                << "order " << order << " l " << l << " m " << m << " tau " << tau;
            PRTLIGHT_ASSERT_NEAR_BOUND(portable[l * (l + 1) + m][ch], want * color[ch],
                                       kFastPathTol * color[ch],
                                       prtlight::test::bounds::kFloatRounding)
                << "portable: order " << order << " l " << l << " m " << m << " tau " << tau;
          }
        }
    }
  }
  glm::vec3 out[36];
  EXPECT_THROW(discLightFast(6, glm::vec3(0, 0, 1), 0.5f, glm::vec3(1), out), Error);
  discLightFast(3, glm::vec3(0, 0, 1), 10.0f, glm::vec3(1), out); // clamped to pi: uniform
  PRTLIGHT_EXPECT_NEAR_BOUND(out[0].x, 2.0 * std::sqrt(std::numbers::pi), 1e-5,
                             prtlight::test::bounds::kFloatRounding);
  for (int i = 1; i < 9; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(out[i].x, 0.0, 1e-5, prtlight::test::bounds::kFloatRounding);
}

// Small caps keep their relative precision on every fast path: a sun 4.65 mrad across has
// 1 - cos tau = 1.1e-5, which float cos tau carries to 0.5 % only. Reference: the defining
// integral 2 pi int_{cos tau}^1 P_l by 3-point Gauss-Legendre (exact for degree 5) over
// s = 1 - t in [0, 2 sin^2(tau/2)], P_l by its recurrence in double, times std::sph_legendre's y.
double capBand(int l, double tau) {
  const double span = 2.0 * std::sin(0.5 * tau) * std::sin(0.5 * tau);
  const double nodes[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)},
               weights[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double t = 1.0 - 0.5 * span * (nodes[k] + 1.0);
    double p0 = 1.0, p1 = t;
    double pl = l == 0 ? 1.0 : t;
    for (int n = 2; n <= l; ++n) {
      pl = ((2 * n - 1) * t * p1 - (n - 1) * p0) / n;
      p0 = p1;
      p1 = pl;
    }
    sum += weights[k] * pl;
  }
  return 2.0 * std::numbers::pi * 0.5 * span * sum;
}

TEST(CapLights, SmallCapsKeepTheirRelativePrecisionOnEveryFastPath) {
  std::mt19937_64 rng(33);
  for (double tau : {1e-3, 4.65e-3, 0.05}) {
    const glm::dvec3 axis = test::randomUnit(rng);
    const glm::vec3 color(1.0f, 2.0f, 3.0f);
    const double d = 7.0, r = d * std::sin(tau);
    const glm::vec3 at(0.25f, -0.5f, 1.0f);
    const glm::vec3 center = at + glm::vec3(axis * d);
    for (int order = 1; order <= 5; ++order) {
      glm::vec3 out[4][25];
      discLightFast(order, glm::vec3(axis), float(tau), color, out[0]);
      detail::discLightFastPortable(order, glm::vec3(axis), float(tau), color, out[1]);
      sphereLightFast(order, center, float(r), at, color, out[2]);
      detail::sphereLightFastPortable(order, center, float(r), at, color, out[3]);
      for (int l = 0; l < order; ++l) {
        const double band = capBand(l, tau);
        for (int m = -l; m <= l; ++m)
          for (int path = 0; path < 4; ++path)
            for (int ch = 0; ch < 3; ++ch) {
              const double want = band * test::referenceSh(l, m, axis) * color[ch];
              // 2e-4 of the band's own size: float rounding is about 1e-6 of it; the sphere's
              // centre, rounded to float at distance 7, moves its axis by about 1e-7.
              PRTLIGHT_ASSERT_NEAR_BOUND(out[path][l * (l + 1) + m][ch], want,
                                         2e-4 * band * color[ch],
                                         prtlight::test::bounds::kFloatRounding)
                  << "path " << path << " order " << order << " l " << l << " m " << m << " tau "
                  << tau;
            }
      }
    }
  }
}

TEST(DirectionalLight, IsTheBasisAtTheDirection) {
  const glm::dvec3 d(-1, 0, 0);
  const ShRgb l = directionalLight(4, d, glm::dvec3(2, 3, 4));
  std::vector<double> y(16);
  evalBasis(4, d, y.data());
  for (int i = 0; i < 16; ++i) {
    EXPECT_DOUBLE_EQ(l.coeffs[i].x, 2 * y[i]);
    EXPECT_DOUBLE_EQ(l.coeffs[i].z, 4 * y[i]);
  }
  // Non-unit directions are normalised.
  const ShRgb l2 = directionalLight(4, glm::dvec3(-5, 0, 0), glm::dvec3(2, 3, 4));
  for (int i = 0; i < 16; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(l.coeffs[i].y, l2.coeffs[i].y, 1e-15,
                               prtlight::test::bounds::kDoubleRounding);
}

TEST(SphereLight, IsADiscWithSinTauEqualsROverD) {
  const glm::dvec3 c(1, 2, 3), p(-1, 0.5, 0.25);
  const double r = 0.7, d = glm::length(c - p);
  const ShRgb s = sphereLight(5, c, r, p, glm::dvec3(1));
  const ShRgb disc = discLight(5, c - p, std::asin(r / d), glm::dvec3(1));
  for (int i = 0; i < 25; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(s.coeffs[i].x, disc.coeffs[i].x, 1e-14,
                               prtlight::test::bounds::kDoubleRounding);
  // Independently: the cap seen from p by Monte Carlo of the ray-sphere test.
  const ShRgb mc = projectMonteCarlo(
      [&](const glm::dvec3& w) {
        const glm::dvec3 oc = c - p;
        const double b = glm::dot(oc, w), disc2 = b * b - glm::dot(oc, oc) + r * r;
        return (disc2 >= 0 && b > 0) ? glm::dvec3(1) : glm::dvec3(0);
      },
      5, 4'000'000, 5);
  for (int i = 0; i < 25; ++i) PRTLIGHT_EXPECT_NEAR(s.coeffs[i].x, mc.coeffs[i].x, 5e-5);
}

TEST(SphereLight, OnOrInsideIsDocumentedAndFinite) {
  const glm::dvec3 c(0, 0, 0);
  // Inside: uniform radiance everywhere, only the DC term, sqrt(4 pi).
  for (const glm::dvec3 p : {glm::dvec3(0.0), glm::dvec3(0.2, 0, 0)}) {
    const ShRgb s = sphereLight(4, c, 1.0, p, glm::dvec3(1));
    PRTLIGHT_EXPECT_NEAR_BOUND(s.coeffs[0].x, std::sqrt(4 * std::numbers::pi), 1e-12,
                               prtlight::test::bounds::kDoubleRounding);
    for (int i = 1; i < 16; ++i)
      PRTLIGHT_EXPECT_NEAR_BOUND(s.coeffs[i].x, 0.0, 1e-12,
                                 prtlight::test::bounds::kDoubleRounding);
  }
  // On the surface: a hemisphere (tau = pi/2), the limit from outside.
  const ShRgb on = sphereLight(4, c, 1.0, glm::dvec3(1, 0, 0), glm::dvec3(1));
  const ShRgb hemi = discLight(4, glm::dvec3(-1, 0, 0), std::numbers::pi / 2, glm::dvec3(1));
  for (int i = 0; i < 16; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(on.coeffs[i].x, hemi.coeffs[i].x, 1e-12,
                               prtlight::test::bounds::kDoubleRounding);
  // Zero radius: nothing.
  const ShRgb none = sphereLight(3, c, 0.0, glm::dvec3(0, 0, 5), glm::dvec3(1));
  for (int i = 0; i < 9; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(none.coeffs[i].x, 0.0, 1e-15,
                               prtlight::test::bounds::kDoubleRounding);
}

TEST(SphereLight, FastFloatPathMatches) {
  std::mt19937_64 rng(9);
  for (int k = 0; k < 200; ++k) {
    const glm::dvec3 c = 3.0 * test::randomUnit(rng), p = 0.5 * test::randomUnit(rng);
    const double r = 0.2 + 0.01 * k; // crosses inside at large k
    for (int order = 1; order <= 5; ++order) {
      const ShRgb ref = sphereLight(order, c, r, p, glm::dvec3(1, 2, 3));
      // The entry point (the AVX-512 order-3 kernel where the CPU has it) and the portable path.
      glm::vec3 out[25], portable[25];
      sphereLightFast(order, glm::vec3(c), float(r), glm::vec3(p), glm::vec3(1, 2, 3), out);
      detail::sphereLightFastPortable(order, glm::vec3(c), float(r), glm::vec3(p),
                                      glm::vec3(1, 2, 3), portable);
      for (int i = 0; i < order * order; ++i)
        for (int ch = 0; ch < 3; ++ch) {
          PRTLIGHT_ASSERT_NEAR_BOUND(out[i][ch], ref.coeffs[i][ch], kFastPathTol * (ch + 1),
                                     prtlight::test::bounds::kFloatRounding)
              << order << ":" << i;
          PRTLIGHT_ASSERT_NEAR_BOUND(portable[i][ch], ref.coeffs[i][ch], kFastPathTol * (ch + 1),
                                     prtlight::test::bounds::kFloatRounding)
              << "portable " << order << ":" << i;
        }
    }
  }
  // Both paths at the edges: zero radius gives nothing; at the centre, the whole sphere (band 0
  // only, finite, whatever the axis).
  for (int order = 1; order <= 5; ++order) {
    const glm::vec3 c(0.5f, -1.0f, 2.0f);
    glm::vec3 out[4][25];
    sphereLightFast(order, c, 0.0f, glm::vec3(1, 1, 1), glm::vec3(1, 2, 3), out[0]);
    detail::sphereLightFastPortable(order, c, 0.0f, glm::vec3(1, 1, 1), glm::vec3(1, 2, 3), out[1]);
    sphereLightFast(order, c, 0.3f, c, glm::vec3(1, 2, 3), out[2]);
    detail::sphereLightFastPortable(order, c, 0.3f, c, glm::vec3(1, 2, 3), out[3]);
    for (int i = 0; i < order * order; ++i)
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_EQ(out[0][i][ch], 0.0f) << order << ":" << i;
        EXPECT_EQ(out[1][i][ch], 0.0f) << order << ":" << i;
        const double whole = i == 0 ? 2.0 * std::sqrt(std::numbers::pi) * (ch + 1) : 0.0;
        for (int path : {2, 3})
          PRTLIGHT_EXPECT_NEAR_BOUND(out[path][i][ch], whole, kFastPathTol * (ch + 1),
                                     prtlight::test::bounds::kFloatRounding)
              << "path " << path << " order " << order << ":" << i;
      }
  }
}

TEST(HemisphereAndAmbient, MatchMonteCarlo) {
  const glm::dvec3 up(0, 1, 0), sky(0.5, 0.7, 1.0), ground(0.3, 0.2, 0.1);
  const ShRgb h = hemisphereLight(5, up, sky, ground);
  const ShRgb mc = projectMonteCarlo([&](const glm::dvec3& d) { return d.y > 0 ? sky : ground; }, 5,
                                     4'000'000, 3);
  for (int i = 0; i < 25; ++i)
    for (int ch = 0; ch < 3; ++ch) PRTLIGHT_EXPECT_NEAR(h.coeffs[i][ch], mc.coeffs[i][ch], 1.8e-5);
  const ShRgb a = ambientLight(3, glm::dvec3(2.0));
  const ShRgb amc =
      projectMonteCarlo([](const glm::dvec3&) { return glm::dvec3(2.0); }, 3, 1'000'000, 1);
  PRTLIGHT_EXPECT_NEAR_BOUND(a.coeffs[0].x, amc.coeffs[0].x, 1e-9,
                             prtlight::test::bounds::kDoubleRounding); // the DC weight sum is exact
  for (int i = 1; i < 9; ++i) PRTLIGHT_EXPECT_NEAR(a.coeffs[i].x, amc.coeffs[i].x, kMonteCarloTol);
}

TEST(Lights, RejectBadInput) {
  EXPECT_THROW(discLight(3, glm::dvec3(0, 0, 1), -0.1), Error);
  EXPECT_THROW(discLight(3, glm::dvec3(0, 0, 1), 4.0), Error);
  EXPECT_THROW(discLight(3, glm::dvec3(0, 0, 1), NAN), Error);
  EXPECT_THROW(discLight(3, glm::dvec3(0, 0, 0), 0.5), Error);
  EXPECT_THROW(directionalLight(0, glm::dvec3(0, 0, 1)), Error);
  EXPECT_THROW(directionalLight(3, glm::dvec3(NAN, 0, 1)), Error);
  EXPECT_THROW(sphereLight(3, glm::dvec3(0), -1.0, glm::dvec3(1)), Error);
  EXPECT_THROW(sphereLight(3, glm::dvec3(0), 1.0, glm::dvec3(INFINITY)), Error);
  EXPECT_THROW(directionalLight(3, glm::dvec3(0, 0, 1), glm::dvec3(NAN)), Error);
}

// The closed-form gradient of a spherical light against central differences of the exact
// sphereLight (its value at p +- h e_a), where the closed form is exact.
TEST(SphereLight, ClosedFormGradientMatchesCentralDifferences) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const int order = 1 + trial % 5;
    const glm::dvec3 c(u(rng), u(rng), u(rng)), color(1.0, 0.5, 2.0);
    const double r = 0.1 + 0.3 * (u(rng) + 1.0);
    glm::dvec3 p =
        c + (r * 1.3 + 1.5 * (u(rng) + 1.0)) * glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    const auto g = sphereLightGradient(order, c, r, p, color);
    constexpr double h = 1e-5;
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 e(0.0);
      e[a] = h;
      const ShRgb hi = sphereLight(order, c, r, p + e, color),
                  lo = sphereLight(order, c, r, p - e, color);
      for (int i = 0; i < order * order; ++i) {
        const glm::dvec3 fd = (hi.coeffs[i] - lo.coeffs[i]) / (2 * h);
        worst = std::max(worst, glm::length(fd - g[a].coeffs[i]) / (1e-3 + glm::length(fd)));
      }
    }
  }
  PRTLIGHT_EXPECT_LT_BOUND(worst, 1e-5, prtlight::test::bounds::kFloatRounding);
  // Inside the sphere the field is constant.
  const auto inside = sphereLightGradient(3, glm::dvec3(0), 1.0, glm::dvec3(0.2, 0, 0));
  for (const auto& g : inside)
    for (const auto& c : g.coeffs) EXPECT_EQ(glm::length(c), 0.0);
  EXPECT_THROW(sphereLightGradient(6, glm::dvec3(0), 1.0, glm::dvec3(3, 0, 0)), Error);
}

// discIrradiance against midpoint quadrature of the defining integral over the cap, in (cos a,
// phi) about the cap's axis, for caps wholly above, crossing and wholly below the horizon.
TEST(DiscLight, ClosedFormIrradianceMatchesQuadratureAcrossTheHorizon) {
  for (double tau : {0.05, 0.4, 1.1, 1.5707963267948966})
    for (double theta = 0.0; theta <= 3.1416; theta += 0.13) {
      const glm::dvec3 n(std::sin(theta), std::cos(theta), 0.0); // cap axis +y
      const int steps = 600;
      double e = 0;
      for (int i = 0; i < steps; ++i)
        for (int j = 0; j < steps; ++j) {
          const double ca = 1.0 - (i + 0.5) / steps * (1.0 - std::cos(tau));
          const double sa = std::sqrt(1.0 - ca * ca),
                       phi = 2 * std::numbers::pi * (j + 0.5) / steps;
          const glm::dvec3 w(sa * std::cos(phi), ca, sa * std::sin(phi));
          e += std::max(0.0, glm::dot(n, w));
        }
      e *= 2 * std::numbers::pi * (1.0 - std::cos(tau)) / (double(steps) * steps);
      PRTLIGHT_EXPECT_NEAR(discIrradiance(std::cos(theta), tau), e, 3e-6 + 1e-5 * e)
          << "tau " << tau << " theta " << theta;
    }
  EXPECT_THROW(discIrradiance(0.5, 0.0), Error);
  EXPECT_THROW(discIrradiance(0.5, 2.0), Error);
  EXPECT_THROW(discIrradiance(std::nan(""), 0.3), Error);
}
