#include <prtlight/core/error.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/volume/volume.hpp>

#include <atomic>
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

TEST(VolumeLookup, LinearFieldsAreExactAndQueriesClamp) {
  VolumeGrid g;
  g.boundsMin = {-1, 0, 2};
  g.boundsMax = {1, 3, 4};
  g.dims = {3, 4, 2};
  g.order = 2;
  RadianceVolume v(g, true);
  auto field = [](const glm::dvec3& p, int i) {
    return 0.5 + i + 2.0 * p.x - p.y + 0.25 * p.z * (i + 1);
  };
  for (std::size_t p = 0; p < g.probeCount(); ++p) {
    ShRgb c(2), dx(2), dy(2), dz(2);
    for (int i = 0; i < 4; ++i) {
      c.coeffs[i] = glm::dvec3(field(g.probePosition(p), i));
      dx.coeffs[i] = glm::dvec3(2.0), dy.coeffs[i] = glm::dvec3(-1.0),
      dz.coeffs[i] = glm::dvec3(0.25 * (i + 1));
    }
    v.setProbe(p, c);
    v.setGradient(p, 0, dx), v.setGradient(p, 1, dy), v.setGradient(p, 2, dz);
  }
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 100; ++k) {
    const glm::dvec3 q(-1 + 2 * u(rng), 3 * u(rng), 2 + 2 * u(rng));
    for (LookupMode mode : {LookupMode::Trilinear, LookupMode::Gradient}) {
      const ShRgb r = lookup(v, q, mode);
      for (int i = 0; i < 4; ++i)
        PRTLIGHT_ASSERT_NEAR_BOUND(r.coeffs[i].x, field(q, i), 1e-5,
                                   prtlight::test::bounds::kFloatRounding);
    }
  }
  // Outside: the value at the nearest point of the box.
  const ShRgb out = lookup(v, glm::dvec3(5, -2, 3), LookupMode::Gradient);
  PRTLIGHT_EXPECT_NEAR_BOUND(out.coeffs[1].x, field(glm::dvec3(1, 0, 3), 1), 1e-5,
                             prtlight::test::bounds::kFloatRounding);
  // Invalid probes drop out and the rest are renormalised.
  std::fill(v.valid.begin(), v.valid.end(), 0);
  v.valid[g.index(2, 0, 0)] = 1;
  PRTLIGHT_EXPECT_NEAR_BOUND(lookup(v, glm::dvec3(0.9, 0.1, 2.1)).coeffs[0].x,
                             field(g.probePosition(g.index(2, 0, 0)), 0), 1e-5,
                             prtlight::test::bounds::kFloatRounding);
  // The same through the leak-aware path (a normal given), which weighs the probes itself.
  const glm::dvec3 up(0, 1, 0);
  LookupOptions withNormal;
  withNormal.normal = &up;
  PRTLIGHT_EXPECT_NEAR_BOUND(lookup(v, glm::dvec3(0.9, 0.1, 2.1), withNormal).coeffs[0].x,
                             field(g.probePosition(g.index(2, 0, 0)), 0), 1e-5,
                             prtlight::test::bounds::kFloatRounding);
  RadianceVolume noGrad(g, false);
  EXPECT_THROW(lookup(noGrad, glm::dvec3(0), LookupMode::Gradient), Error);
}

// Every order the vectorised lookups unroll (1-5: 3 to 75 floats per probe, full vectors and
// tails) and one past them, on a grid with a one-probe axis: a field linear in position is exact
// both ways, in every cell, the last included (whose highest corner is the last probe, read
// without running past the arrays).
TEST(VolumeLookup, LinearFieldsAreExactAtEveryOrder) {
  for (int order = 1; order <= 6; ++order) {
    VolumeGrid g;
    g.boundsMin = {-2, 1, 0};
    g.boundsMax = {2, 1, 1.5};
    g.dims = {5, 1, 3};
    g.order = order;
    RadianceVolume v(g, true);
    const int n = order * order;
    auto field = [](const glm::dvec3& p, int i, int ch) {
      return 0.1 * (i + 1) + ch - 0.3 * p.x * (ch + 1) + 0.7 * p.z * ((i % 3) - 1);
    };
    for (std::size_t p = 0; p < g.probeCount(); ++p) {
      ShRgb c(order), dx(order), dy(order), dz(order);
      for (int i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch) {
          c.coeffs[i][ch] = field(g.probePosition(p), i, ch);
          dx.coeffs[i][ch] = -0.3 * (ch + 1), dz.coeffs[i][ch] = 0.7 * ((i % 3) - 1);
        }
      v.setProbe(p, c);
      v.setGradient(p, 0, dx), v.setGradient(p, 1, dy), v.setGradient(p, 2, dz);
    }
    std::mt19937_64 rng(order);
    std::uniform_real_distribution<double> ux(-2, 2), uz(0, 1.5), ulast(0.5, 1.5);
    std::vector<glm::dvec3> queries = {g.boundsMax, g.boundsMin, {2, 1, 1.2}, {1.7, 1, 1.5}};
    for (int k = 0; k < 40; ++k) queries.push_back({ux(rng), 1, k % 2 ? uz(rng) : ulast(rng)});
    for (const glm::dvec3& q : queries)
      for (LookupMode mode : {LookupMode::Trilinear, LookupMode::Gradient}) {
        const ShRgb r = lookup(v, q, mode);
        for (int i = 0; i < n; ++i)
          for (int ch = 0; ch < 3; ++ch)
            PRTLIGHT_ASSERT_NEAR_BOUND(r.coeffs[i][ch], field(q, i, ch), 1e-5,
                                       prtlight::test::bounds::kFloatRounding)
                << "order " << order << " coefficient " << i << " channel " << ch;
      }
  }
}

TEST(VolumeLookup, HugeGridsAreRefusedBeforeAllocation) {
  VolumeGrid g;
  g.dims = {1000000, 1000000, 1000000};
  EXPECT_THROW(checkGrid(g), Error);
  EXPECT_THROW(RadianceVolume{g}, Error);
  g.dims = {4, 4, 4};
  g.order = 100000;
  EXPECT_THROW(checkGrid(g), Error);
}

// 1D-path and 2D-plane numerical gradients (the seed's "Numerical Gradient") against the
// closed-form spherical-light gradient projected on the path tangent / the plane's axes, and
// exactness of the unequal-step path formula on a quadratic field.
TEST(VolumeGradients, PathAndPlaneDerivativesMatchTheClosedForm) {
  const glm::dvec3 c(0.0, 1.5, 0.0);
  std::vector<glm::dvec3> path;
  std::vector<ShRgb> samples;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.025 * k + 0.004 * (k % 3); // unequal steps along an arc
    path.push_back({std::cos(t), 0.3 * t, std::sin(t)});
    samples.push_back(sphereLight(3, c, 0.2, path.back(), glm::dvec3(5.0)));
  }
  const auto d = pathDerivative(path, samples);
  double worst = 0;
  for (int k = 1; k < 40; ++k) {
    const glm::dvec3 tangent = glm::normalize(path[k + 1] - path[k - 1]);
    const auto g = sphereLightGradient(3, c, 0.2, path[k], glm::dvec3(5.0));
    for (int i = 0; i < 9; ++i) {
      const double exact = tangent.x * g[0].coeffs[i].x + tangent.y * g[1].coeffs[i].x +
                           tangent.z * g[2].coeffs[i].x;
      worst = std::max(worst, std::abs(d[k].coeffs[i].x - exact) / (0.05 + std::abs(exact)));
    }
  }
  PRTLIGHT_EXPECT_LT(worst, 0.03); // second order in the step (0.025-0.033 here): measured 1.4 %
  // Quadratic field along a straight line with unequal steps: exact inside.
  std::vector<glm::dvec3> line = {{0, 0, 0}, {0.1, 0, 0}, {0.35, 0, 0}, {0.4, 0, 0}};
  std::vector<ShRgb> quad;
  for (const auto& p : line) {
    ShRgb s(1);
    s.coeffs[0] = glm::dvec3(2 * p.x * p.x - p.x + 1);
    quad.push_back(s);
  }
  const auto dq = pathDerivative(line, quad);
  for (int k = 1; k < 3; ++k)
    PRTLIGHT_EXPECT_NEAR_BOUND(dq[k].coeffs[0].x, 4 * line[k].x - 1, 1e-12,
                               prtlight::test::bounds::kDoubleRounding);
  // Plane y = 0, u = x, v = z, 21 x 21 samples 0.02 apart.
  std::vector<ShRgb> plane;
  for (int v = 0; v < 21; ++v)
    for (int u = 0; u < 21; ++u)
      plane.push_back(sphereLight(3, c, 0.2, glm::dvec3(-0.2 + 0.02 * u, 0.0, -0.2 + 0.02 * v),
                                  glm::dvec3(5.0)));
  const auto pg = planeGradient(21, 21, 0.02, 0.02, plane);
  const auto g = sphereLightGradient(3, c, 0.2, glm::dvec3(0.0), glm::dvec3(5.0));
  for (int i = 0; i < 9; ++i) {
    PRTLIGHT_EXPECT_NEAR(pg[10 * 21 + 10].alongU.coeffs[i].x, g[0].coeffs[i].x,
                         1.5e-4 * (1 + std::abs(g[0].coeffs[i].x)));
    PRTLIGHT_EXPECT_NEAR(pg[10 * 21 + 10].alongV.coeffs[i].x, g[2].coeffs[i].x,
                         1.5e-4 * (1 + std::abs(g[2].coeffs[i].x)));
  }
  EXPECT_THROW(pathDerivative({{0, 0, 0}, {0, 0, 0}}, {ShRgb(2), ShRgb(2)}), Error);
  EXPECT_THROW(planeGradient(1, 3, 0.1, 0.1, std::vector<ShRgb>(3, ShRgb(2))), Error);
}

// lookupGradient blends the stored gradients with lookup's weights: a constant gradient field
// comes back exactly, also with invalid probes and depth moments (weights renormalise).
TEST(VolumeLookup, GradientLookupReturnsAConstantGradientField) {
  RadianceVolume v = noisyVolume({4, 5, 3}, 2);
  for (std::size_t p = 0; p < v.grid.probeCount(); ++p)
    for (int a = 0; a < 3; ++a)
      for (std::size_t e = 0; e < 12; ++e)
        v.gradients[(p * 3 + a) * 12 + e] = float(a + 1) * 0.5f + float(e);
  v.depth.assign(v.grid.probeCount() * 12, 0.3f);
  std::vector<float> g(36);
  lookupGradient(v.view(), glm::dvec3(0.3, -0.2, 1.1), g.data());
  for (int a = 0; a < 3; ++a)
    for (int e = 0; e < 12; ++e)
      PRTLIGHT_EXPECT_NEAR_BOUND(g[a * 12 + e], float(a + 1) * 0.5f + float(e), 1e-5,
                                 prtlight::test::bounds::kFloatRounding);
}

TEST(VolumeCompare, MaxRelativeDifferenceIsTheWorstEntryOverTheLargestCoefficient) {
  const RadianceVolume a = noisyVolume({3, 2, 2}, 2);
  double largest = 0;
  for (float c : a.coeffs) largest = std::max(largest, std::abs(double(c)));
  EXPECT_EQ(maxRelativeDifference(a, a), 0.0);
  RadianceVolume b = a;
  b.coeffs[7] += 0.25f;
  EXPECT_DOUBLE_EQ(maxRelativeDifference(b, a), double(b.coeffs[7] - a.coeffs[7]) / largest);
  RadianceVolume c = a;
  c.gradients[11] -= 0.5f;
  EXPECT_DOUBLE_EQ(maxRelativeDifference(c, a),
                   double(a.gradients[11] - c.gradients[11]) / largest);
  EXPECT_THROW(maxRelativeDifference(a, noisyVolume({3, 2, 3}, 2)), Error);
}

namespace {

// Five probes along x at 0..4 (order 1, grey), values and x-gradients given.
RadianceVolume line(const std::vector<double>& values, const std::vector<double>& slopes) {
  VolumeGrid g;
  g.boundsMin = {0, 0, 0};
  g.boundsMax = {4, 1, 1};
  g.dims = {5, 1, 1};
  g.order = 1;
  RadianceVolume v(g, true);
  for (std::size_t p = 0; p < 5; ++p) {
    ShRgb c(1), d(1);
    c.coeffs[0] = glm::dvec3(values[p]);
    d.coeffs[0] = glm::dvec3(slopes[p]);
    v.setProbe(p, c);
    v.setGradient(p, 0, d);
  }
  return v;
}

double slopeAt(const RadianceVolume& v, std::size_t probe) {
  return v.gradients[probe * 9];
}

} // namespace

// The limiter's rule (volume.hpp), on values worked by hand: across a step the gradient goes to
// zero, at a one-probe band too, and a smooth peak's exact slopes all pass.
TEST(VolumeGradients, TheLimiterStopsStepsAndKeepsPeaks) {
  // A shadow edge between probes 2 and 3 with a steep penumbra slope at both: no overshoot, so a
  // gradient lookup stays within [0, 1] along the line.
  RadianceVolume step = line({0, 0, 0, 1, 1}, {0, 0, 3, 3, 0});
  limitGradients(step);
  EXPECT_EQ(slopeAt(step, 2), 0.0);
  EXPECT_EQ(slopeAt(step, 3), 0.0);
  for (double x = 0; x <= 4; x += 0.125) {
    const double l = lookup(step, {x, 0.5, 0.5}, LookupMode::Gradient).coeffs[0].x;
    EXPECT_GE(l, 0.0);
    EXPECT_LE(l, 1.0);
  }
  // A lit band one probe wide: the central difference is zero, so is the gradient.
  RadianceVolume band = line({0, 0, 1, 0, 0}, {0, 0, 2, 0, 0});
  limitGradients(band);
  EXPECT_EQ(slopeAt(band, 2), 0.0);

  // A smooth peak at x = 2.3, f = 1 - (x - 2.3)^2 / 4, with exact slopes: every cell passes the
  // trapezoid test (the secants 0.4 and -0.1 are the means of the end slopes), so every slope
  // stays and between probes 2 and 3 the gradient lookup is exact where trilinear is 0.0625 low.
  // A slope at probe 2 that the cell above contradicts (-1: the mean of the end slopes, -0.675,
  // against a secant of -0.1) is limited, by the extremum rule to minmod(-1, 0.4 - 0.1) = 0.
  auto f = [](double x) { return 1.0 - (x - 2.3) * (x - 2.3) / 4.0; };
  auto df = [](double x) { return -(x - 2.3) / 2.0; };
  std::vector<double> values, slopes;
  for (int i = 0; i < 5; ++i) values.push_back(f(i)), slopes.push_back(df(i));
  RadianceVolume peak = line(values, slopes);
  limitGradients(peak);
  EXPECT_NEAR(slopeAt(peak, 2), 0.15, 1e-6);
  const glm::dvec3 q{2.5, 0.5, 0.5};
  const double tri = std::abs(lookup(peak, q, LookupMode::Trilinear).coeffs[0].x - f(2.5));
  const double grad = std::abs(lookup(peak, q, LookupMode::Gradient).coeffs[0].x - f(2.5));
  // The half-gradient blend is exact for a quadratic (volume.hpp): what is left is rounding.
  PRTLIGHT_EXPECT_LT_BOUND(grad, 1e-6, prtlight::test::bounds::kFloatRounding);
  EXPECT_GT(tri, 0.06);
  EXPECT_NEAR(slopeAt(peak, 3), -0.35, 1e-6);
  slopes[2] = -1.0;
  RadianceVolume wrongSide = line(values, slopes);
  limitGradients(wrongSide);
  EXPECT_EQ(slopeAt(wrongSide, 2), 0.0);
}
