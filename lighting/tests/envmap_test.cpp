#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <random>

#include <gtest/gtest.h>

#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {
// Sums of exact solid angles: rounding only.
constexpr double kSolidAngleTol = 1e-12;
// A band-limited (order-4) map sampled at 256x128 / 6x64^2: the texel-centre rule integrates a
// degree-6 product with O(h^2) error, h ~ 1/100.
constexpr double kRoundTripTol = 1e-3;
// Fast (float, Fourier-separated) path vs the double per-texel reference.
constexpr double kFastVsReferenceTol = 2e-5;

// A smooth test function with known SH coefficients (orders < 4).
ShRgb knownCoefficients() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  ShRgb c(4);
  for (auto& v : c.coeffs) v = glm::dvec3(u(rng), u(rng), u(rng));
  c.coeffs[0] = glm::dvec3(3.0, 2.0, 1.0);
  return c;
}

glm::dvec3 evaluate(const ShRgb& c, const glm::dvec3& d) {
  std::vector<double> y(coeffCount(c.order));
  evalBasis(c.order, d, y.data());
  glm::dvec3 s(0.0);
  for (int i = 0; i < coeffCount(c.order); ++i) s += y[i] * c.coeffs[i];
  return s;
}

void expectNear(const ShRgb& a, const ShRgb& b, double tol, int count = -1) {
  const int n = count < 0 ? int(a.coeffs.size()) : count;
  for (int i = 0; i < n; ++i)
    for (int ch = 0; ch < 3; ++ch)
      PRTLIGHT_ASSERT_NEAR(a.coeffs[i][ch], b.coeffs[i][ch], tol) << "coeff " << i << " ch " << ch;
}
} // namespace

TEST(CubeMap, TexelSolidAnglesSumTo4PiAndMatchQuadrature) {
  for (int size : {1, 2, 7, 64}) {
    double sum = 0.0;
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) sum += cubeTexelSolidAngle(size, i, j);
    PRTLIGHT_EXPECT_NEAR_BOUND(6.0 * sum, 4.0 * std::numbers::pi, kSolidAngleTol,
                               prtlight::test::bounds::kDoubleRounding)
        << size;
  }
  // One texel against 2D Gauss-Legendre of dA / (1 + x^2 + y^2)^(3/2).
  test::GaussLegendre gl(40);
  const int size = 5, i = 3, j = 1;
  const double x0 = 2.0 * i / size - 1, y0 = 2.0 * j / size - 1, h = 2.0 / size;
  const double ref = gl.integrate(x0, x0 + h, [&](double x) {
    return gl.integrate(y0, y0 + h, [&](double y) { return std::pow(1 + x * x + y * y, -1.5); });
  });
  PRTLIGHT_EXPECT_NEAR_BOUND(cubeTexelSolidAngle(size, i, j), ref, 1e-13,
                             prtlight::test::bounds::kDoubleRounding);
}

TEST(CubeMap, FaceDirectionsFollowTheGlTable) {
  // Centre and the s = 0 / t = 0 edges of each face (GL spec, table "cube map face selection").
  const glm::dvec3 centre[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  const glm::dvec3 sMinus[6] = {{0, 0, 1},  {0, 0, -1}, {-1, 0, 0},
                                {-1, 0, 0}, {-1, 0, 0}, {1, 0, 0}};
  const glm::dvec3 tMinus[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}};
  for (int f = 0; f < 6; ++f) {
    const glm::dvec3 c = cubeFaceDirection(f, 0, 0), s = cubeFaceDirection(f, -1, 0) - c,
                     t = cubeFaceDirection(f, 0, -1) - c;
    EXPECT_EQ(c, centre[f]);
    EXPECT_EQ(s, sMinus[f]) << f;
    EXPECT_EQ(t, tMinus[f]) << f;
  }
}

TEST(LatLong, SolidAnglesAndDirections) {
  double sum = 0.0;
  for (int row = 0; row < 37; ++row) sum += 64 * latLongPixelSolidAngle(64, 37, row);
  PRTLIGHT_EXPECT_NEAR_BOUND(sum, 4 * std::numbers::pi, kSolidAngleTol,
                             prtlight::test::bounds::kDoubleRounding);
  // First row is +Y; u = 0.5 is +X; u = 0.75 is +Z (three.js equirect).
  PRTLIGHT_EXPECT_NEAR_BOUND(latLongDirection(0.3, 0.0).y, 1.0, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(latLongDirection(0.5, 0.5).x, 1.0, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(latLongDirection(0.75, 0.5).z, 1.0, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 100; ++k) {
    const glm::dvec3 d = test::randomUnit(rng);
    double u, v;
    directionToLatLong(d, u, v);
    const glm::dvec3 back = latLongDirection(u, v);
    PRTLIGHT_EXPECT_NEAR_BOUND(glm::length(back - d), 0.0, 1e-12,
                               prtlight::test::bounds::kDoubleRounding);
  }
}

TEST(Projection, LatLongRoundTripAndReference) {
  const ShRgb known = knownCoefficients();
  const Image map =
      latLongFromFunction(256, 128, [&](const glm::dvec3& d) { return evaluate(known, d); });
  for (int order : {1, 3, 4, 6}) {
    const ShRgb fast = projectLatLong(map, order);
    const ShRgb ref = projectLatLongReference(map, order);
    expectNear(fast, ref, kFastVsReferenceTol);
    ShRgb expected = withOrder(known, order);
    expectNear(fast, expected, kRoundTripTol);
  }
}

TEST(Projection, CubeMapRoundTripAndReference) {
  const ShRgb known = knownCoefficients();
  const CubeMap cube =
      cubeMapFromFunction(64, [&](const glm::dvec3& d) { return evaluate(known, d); });
  for (int order : {1, 2, 3, 4, 5, 7}) {
    const ShRgb fast = projectCubeMap(cube, order);
    const ShRgb ref = projectCubeMapReference(cube, order);
    expectNear(fast, ref, kFastVsReferenceTol);
    expectNear(fast, withOrder(known, order), kRoundTripTol);
  }
}

// The fused kernels fold mirror pixels together (cube rows j and size-1-j, lat-long columns pi
// apart): odd sizes (a middle row alone, an odd width unfolded) and partial vectors at every
// order they cover, against the per-texel reference.
TEST(Projection, FoldedKernelsMatchTheReferenceAtOddSizes) {
  const ShRgb known = knownCoefficients();
  auto field = [&](const glm::dvec3& d) {
    return evaluate(known, d) + glm::dvec3(d.x * d.y * d.z);
  };
  for (int size : {7, 18, 33}) {
    const CubeMap cube = cubeMapFromFunction(size, field);
    for (int order = 2; order <= 5; ++order)
      expectNear(projectCubeMap(cube, order), projectCubeMapReference(cube, order),
                 kFastVsReferenceTol);
  }
  for (int width : {150, 301, 64}) {
    const Image map = latLongFromFunction(width, width / 2, field);
    for (int order = 1; order <= 8; ++order)
      expectNear(projectLatLong(map, order), projectLatLongReference(map, order),
                 kFastVsReferenceTol);
  }
}

TEST(Projection, LatLongAndCubeAgreeOnADiscLight) {
  // Independent check of both layouts' orientation: a soft lobe towards +Z+X.
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 0.2, 1));
  auto lobe = [&](const glm::dvec3& d) {
    return glm::dvec3(std::pow(std::max(0.0, glm::dot(d, axis)), 4.0));
  };
  const ShRgb a = projectLatLong(latLongFromFunction(512, 256, lobe), 5);
  const ShRgb b = projectCubeMap(cubeMapFromFunction(128, lobe), 5);
  const ShRgb c = projectMonteCarlo(lobe, 5, 1'000'000, 2);
  expectNear(a, c, 1e-3);
  expectNear(b, c, 1e-3);
}

TEST(Projection, DeterministicAcrossThreadCounts) {
  const Image map = latLongFromFunction(
      300, 150, [](const glm::dvec3& d) { return glm::dvec3(d.x * d.x, 1 + d.y, d.z); });
  ProjectOptions one;
  one.threads = 1;
  const ShRgb a = projectLatLong(map, 5, one), b = projectLatLong(map, 5);
  for (int i = 0; i < 25; ++i) EXPECT_EQ(a.coeffs[i], b.coeffs[i]);
  const CubeMap cube =
      cubeMapFromFunction(33, [](const glm::dvec3& d) { return glm::dvec3(d.x, d.y * d.z, 1); });
  const ShRgb c = projectCubeMap(cube, 4, one), e = projectCubeMap(cube, 4);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(c.coeffs[i], e.coeffs[i]);
}

TEST(Projection, CrossLayoutsRoundTripAndProjectLikeFaces) {
  const CubeMap cube = cubeMapFromFunction(
      16, [](const glm::dvec3& d) { return glm::dvec3(d.x + 2, d.y + 2, d.z + 2); });
  const ShRgb faces = projectCubeMap(cube, 3);
  for (auto layout : {io::EnvLayout::HorizontalCross, io::EnvLayout::VerticalCross}) {
    const Image cross = io::crossFromCube(cube, layout);
    const CubeMap back = io::cubeFromCross(cross, layout);
    for (int f = 0; f < 6; ++f) EXPECT_EQ(back.faces[f].rgb, cube.faces[f].rgb);
    expectNear(projectCubeMap(back, 3), faces, 0.0);
  }
  // Seams are continuous: in the horizontal cross, +Z's right column meets +X's left column.
  const Image cross = io::crossFromCube(cube, io::EnvLayout::HorizontalCross);
  const float* a = cross.pixel(2 * 16 - 1, 16 + 5);
  const float* b = cross.pixel(2 * 16, 16 + 5);
  PRTLIGHT_EXPECT_NEAR(a[0], b[0], 0.1);
  PRTLIGHT_EXPECT_NEAR(a[2], b[2], 0.1);
  EXPECT_THROW(io::cubeFromCross(Image(10, 7), io::EnvLayout::HorizontalCross), Error);
}

TEST(Projection, NonFiniteTexelsAreRejectedWithCountOrSkipped) {
  Image map = latLongFromFunction(64, 32, [](const glm::dvec3&) { return glm::dvec3(1.0); });
  map.pixel(3, 3)[1] = NAN;
  map.pixel(10, 20)[0] = INFINITY;
  try {
    projectLatLong(map, 3);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 non-finite"), std::string::npos) << e.what();
  }
  ProjectOptions skip;
  skip.skipNonFinite = true;
  const ShRgb s = projectLatLong(map, 3, skip);
  EXPECT_TRUE(std::isfinite(s.coeffs[0].x) && std::isfinite(s.coeffs[0].y));
  PRTLIGHT_EXPECT_NEAR_BOUND(s.coeffs[0].z, std::sqrt(4 * std::numbers::pi), 1e-6,
                             prtlight::test::bounds::kFloatRounding);
  CubeMap cube = cubeMapFromFunction(8, [](const glm::dvec3&) { return glm::dvec3(1.0); });
  cube.faces[2].pixel(1, 1)[2] = NAN;
  EXPECT_THROW(projectCubeMap(cube, 3), Error);
  EXPECT_NO_THROW(projectCubeMap(cube, 3, skip));
}

TEST(Projection, RejectsMalformedInput) {
  EXPECT_THROW(projectLatLong(Image(), 3), Error);
  EXPECT_THROW(projectLatLong(Image(4, 2), 0), Error);
  CubeMap bad;
  bad.size = 4;
  EXPECT_THROW(projectCubeMap(bad, 3), Error);
}
