#include <prtlight/core/error.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

#include "sh/internal/rotation_avx512.hpp"

using namespace prtlight;

namespace {
// Issue contract: an order-30 rotation in double stays orthogonal to 1e-9.
constexpr double kOrthogonalityTol = 1e-9;
// y(R d) = M y(d) in double; rounding grows slowly with the band.
constexpr double kDoubleTol = 1e-10;
// Float fast path through up to 8 bands.
constexpr double kFloatTol = 5e-5;

glm::dmat3 randomRotation(std::mt19937_64& rng) {
  const glm::dvec3 axis = test::randomUnit(rng);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  return glm::dmat3(glm::rotate(glm::dmat4(1.0), angle(rng), axis));
}
} // namespace

TEST(ShRotation, BasisAtRotatedDirectionToOrder30) {
  std::mt19937_64 rng(1);
  constexpr int order = 30;
  std::vector<double> yr(coeffCount(order)), y(coeffCount(order)), my(coeffCount(order));
  for (int k = 0; k < 10; ++k) {
    const glm::dmat3 R = randomRotation(rng);
    const ShRotation rot = ShRotation::fromMatrix(order, R);
    for (int j = 0; j < 5; ++j) {
      const glm::dvec3 d = test::randomUnit(rng);
      evalBasis(order, R * d, yr.data());
      evalBasis(order, d, y.data());
      rot.apply(y.data(), my.data());
      for (int i = 0; i < coeffCount(order); ++i)
        PRTLIGHT_ASSERT_NEAR_BOUND(my[i], yr[i], kDoubleTol * 10,
                                   prtlight::test::bounds::kDoubleRounding)
            << i;
    }
  }
}

TEST(ShRotation, OrthogonalAtOrder30) {
  std::mt19937_64 rng(2);
  constexpr int order = 30;
  const ShRotation rot = ShRotation::fromMatrix(order, randomRotation(rng));
  double worst = 0.0;
  for (int l = 0; l < order; ++l)
    for (int a = -l; a <= l; ++a)
      for (int b = -l; b <= l; ++b) {
        double s = 0.0;
        for (int k = -l; k <= l; ++k) s += rot.element(l, a, k) * rot.element(l, b, k);
        worst = std::max(worst, std::abs(s - (a == b ? 1.0 : 0.0)));
      }
  PRTLIGHT_EXPECT_LT_BOUND(worst, kOrthogonalityTol, prtlight::test::bounds::kDoubleRounding);
}

TEST(ShRotation, RotatedDirectionalLightIsLightAtRotatedDirection) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const glm::dmat3 R = randomRotation(rng);
    const glm::dvec3 d = test::randomUnit(rng);
    const ShRgb moved = rotate(directionalLight(8, d, glm::dvec3(1, 2, 3)), R);
    const ShRgb expected = directionalLight(8, R * d, glm::dvec3(1, 2, 3));
    for (int i = 0; i < 64; ++i)
      for (int ch = 0; ch < 3; ++ch)
        PRTLIGHT_ASSERT_NEAR_BOUND(moved.coeffs[i][ch], expected.coeffs[i][ch], kDoubleTol * 3,
                                   prtlight::test::bounds::kDoubleRounding);
  }
}

TEST(ShRotation, FastPathMatchesMatrixDoubleAndFloat) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 30; ++k) {
    glm::dmat3 R = randomRotation(rng);
    if (k == 0) R = glm::dmat3(1.0); // beta = 0
    if (k == 1) R = glm::dmat3(glm::rotate(glm::dmat4(1.0), 1.0, glm::dvec3(0, 0, 1)));
    if (k == 2)
      R = glm::dmat3(
          glm::rotate(glm::dmat4(1.0), std::numbers::pi, glm::dvec3(1, 0, 0))); // beta = pi
    if (k == 3) R = glm::dmat3(glm::rotate(glm::dmat4(1.0), 1e-9, glm::dvec3(1, 0, 0))); // near 0
    for (int order : {1, 2, 3, 4, 5, 8, 12}) {
      const int n = coeffCount(order);
      std::vector<double> in(n), ref(n), fast(n);
      std::vector<float> inf(n), fastf(n);
      for (int i = 0; i < n; ++i) inf[i] = float(in[i] = u(rng));
      ShRotation::fromMatrix(order, R).apply(in.data(), ref.data());
      rotateCoeffs(order, R, in.data(), fast.data());
      rotateCoeffs(order, glm::mat3(R), inf.data(), fastf.data());
      for (int i = 0; i < n; ++i) {
        PRTLIGHT_ASSERT_NEAR_BOUND(fast[i], ref[i], kDoubleTol,
                                   prtlight::test::bounds::kDoubleRounding)
            << "k=" << k << " order=" << order << " i=" << i;
        if (order <= 8)
          PRTLIGHT_ASSERT_NEAR_BOUND(fastf[i], ref[i], kFloatTol,
                                     prtlight::test::bounds::kFloatRounding)
              << "k=" << k << " order=" << order << " i=" << i;
      }
    }
  }
}

TEST(ShRotation, CompositionInverseAndBandEnergy) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr int order = 10, n = order * order;
  const glm::dmat3 A = randomRotation(rng), B = randomRotation(rng);
  std::vector<double> c(n), t(n), ab(n), composed(n), back(n);
  for (auto& v : c) v = u(rng);
  const ShRotation ra = ShRotation::fromMatrix(order, A), rb = ShRotation::fromMatrix(order, B);
  rb.apply(c.data(), t.data());
  ra.apply(t.data(), ab.data());
  ShRotation::fromMatrix(order, A * B).apply(c.data(), composed.data());
  for (int i = 0; i < n; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(ab[i], composed[i], kDoubleTol,
                               prtlight::test::bounds::kDoubleRounding);
  ShRotation::fromMatrix(order, glm::transpose(A)).apply(ab.data(), t.data());
  ShRotation::fromMatrix(order, glm::transpose(B)).apply(t.data(), back.data());
  for (int i = 0; i < n; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(back[i], c[i], kDoubleTol, prtlight::test::bounds::kDoubleRounding);
  for (int l = 0; l < order; ++l) {
    double e0 = 0, e1 = 0;
    for (int m = -l; m <= l; ++m)
      e0 += c[shIndex(l, m)] * c[shIndex(l, m)], e1 += ab[shIndex(l, m)] * ab[shIndex(l, m)];
    PRTLIGHT_EXPECT_NEAR_BOUND(e0, e1, kDoubleTol, prtlight::test::bounds::kDoubleRounding);
  }
}

TEST(ShRotation, QuaternionAndZRotationAgreeWithMatrix) {
  constexpr int order = 7, n = order * order;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> c(n), a(n), b(n);
  for (auto& v : c) v = u(rng);
  const glm::dquat q = glm::angleAxis(0.8, glm::normalize(glm::dvec3(1, 2, -1)));
  ShRotation::fromQuaternion(order, q * 3.0).apply(c.data(), a.data()); // not normalised on purpose
  ShRotation::fromMatrix(order, glm::mat3_cast(q)).apply(c.data(), b.data());
  for (int i = 0; i < n; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(a[i], b[i], kDoubleTol, prtlight::test::bounds::kDoubleRounding);
  std::vector<double> z = c;
  rotateZ(order, 0.7, z.data());
  ShRotation::fromMatrix(order, glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::dvec3(0, 0, 1))))
      .apply(c.data(), b.data());
  for (int i = 0; i < n; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(z[i], b[i], kDoubleTol, prtlight::test::bounds::kDoubleRounding);
}

TEST(ShRotation, RejectsBadMatrices) {
  EXPECT_THROW(ShRotation::fromMatrix(3, glm::dmat3(2.0)), Error);  // scaled
  EXPECT_THROW(ShRotation::fromMatrix(3, glm::dmat3(-1.0)), Error); // reflection
  glm::dmat3 nanM(1.0);
  nanM[1][1] = NAN;
  EXPECT_THROW(ShRotation::fromMatrix(3, nanM), Error);
  EXPECT_THROW(ShRotation::fromMatrix(0, glm::dmat3(1.0)), Error);
  EXPECT_THROW(ShRotation::fromQuaternion(3, glm::dquat(0, 0, 0, 0)), Error);
  EXPECT_THROW(rotate(ShRgb(3), glm::dmat3(0.0)), Error);
}

// mirrorX against the basis itself: the mirrored set evaluated at d equals the original at
// (-x, y, z), in both sign conventions, through order 8; and mirroring twice is the identity.
TEST(ShRotation, MirrorXIsTheReflectionOfTheFunction) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (ShConvention conv : {ShConvention::CondonShortley, ShConvention::NoCondonShortley}) {
    ShRgb c(8, conv);
    for (auto& v : c.coeffs) v = glm::dvec3(n(rng), n(rng), n(rng));
    const ShRgb m = mirrorX(c);
    for (int i = 0; i < 200; ++i) {
      const glm::dvec3 d = test::randomUnit(rng);
      const glm::dvec3 want = evalSh(c, glm::dvec3(-d.x, d.y, d.z)), got = evalSh(m, d);
      for (int ch = 0; ch < 3; ++ch)
        PRTLIGHT_EXPECT_NEAR_BOUND(got[ch], want[ch], kDoubleTol,
                                   prtlight::test::bounds::kDoubleRounding);
    }
    const ShRgb twice = mirrorX(m);
    for (std::size_t k = 0; k < c.coeffs.size(); ++k) EXPECT_EQ(twice.coeffs[k], c.coeffs[k]);
  }
}

// The reference shares nothing with the rotation code: a delta at w has coefficients y(w), so
// rotating them must give y(R w), evaluated by the basis recurrence. Covers the compile-time
// unrolled orders, the AVX-512 kernel (2-8, when the CPU has it; 2e-5 is just above its switch to
// the near-singular branch, where inv^7 reaches 1e35), the general path (9-12), the
// fused RGB entry point and rotations near the zyz singularity (beta near 0 and pi). The portable
// float paths are called directly too, so that an AVX-512 machine checks them as well.
TEST(ShRotation, EveryFastPathMovesTheBasisWithTheDirection) {
  std::mt19937_64 rng(11);
  std::vector<glm::dmat3> rotations;
  for (int k = 0; k < 12; ++k) rotations.push_back(randomRotation(rng));
  for (double angle : {1e-3, 1e-4, 2e-5, 3e-6, 1e-8, std::numbers::pi - 1e-4, std::numbers::pi})
    rotations.push_back(glm::dmat3(glm::rotate(glm::dmat4(1.0), angle, glm::dvec3(0.6, 0.8, 0))));
  for (const glm::dmat3& R : rotations)
    for (int order = 1; order <= 12; ++order) {
      const int n = coeffCount(order);
      std::vector<double> in(n), want(n), got(n);
      std::vector<float> inF(n), gotF(n), gotPortable(n);
      std::vector<glm::vec3> inRgb(n), gotRgb(n), gotRgbPortable(n);
      std::vector<std::vector<double>> wantRgb(3, std::vector<double>(n));
      for (int ch = 0; ch < 3; ++ch) {
        const glm::dvec3 w = test::randomUnit(rng);
        evalBasis(order, w, in.data());
        evalBasis(order, R * w, wantRgb[ch].data());
        for (int i = 0; i < n; ++i) inRgb[i][ch] = float(in[i]);
      }
      const glm::dvec3 w = test::randomUnit(rng);
      evalBasis(order, w, in.data());
      evalBasis(order, R * w, want.data());
      for (int i = 0; i < n; ++i) inF[i] = float(in[i]);
      rotateCoeffs(order, R, in.data(), got.data());
      rotateCoeffs(order, glm::mat3(R), inF.data(), gotF.data());
      rotateCoeffs(order, glm::mat3(R), inRgb.data(), gotRgb.data());
      detail::rotateCoeffsPortable(order, glm::mat3(R), inF.data(), gotPortable.data());
      detail::rotateCoeffsPortableRgb(order, glm::mat3(R), inRgb.data(), gotRgbPortable.data());
      ShRgb shIn(order), shInNoCs(order, ShConvention::NoCondonShortley);
      for (int i = 0; i < n; ++i) shIn.coeffs[i] = glm::dvec3(inRgb[i]);
      shInNoCs = toConvention(shIn, ShConvention::NoCondonShortley);
      const ShRgb shOut = rotate(shIn, R);
      const ShRgb shOutNoCs = toConvention(rotate(shInNoCs, R), ShConvention::CondonShortley);
      ASSERT_EQ(rotate(shInNoCs, R).convention, ShConvention::NoCondonShortley);
      // float input rounding (6e-8 relative) is carried through the rotation of the RGB sets
      const double floatTol = kFloatTol * (order <= 8 ? 1.0 : 4.0);
      for (int i = 0; i < n; ++i) {
        PRTLIGHT_ASSERT_NEAR_BOUND(got[i], want[i], kDoubleTol * 10,
                                   prtlight::test::bounds::kDoubleRounding)
            << "order " << order << " i " << i;
        PRTLIGHT_ASSERT_NEAR_BOUND(gotF[i], want[i], floatTol,
                                   prtlight::test::bounds::kFloatRounding)
            << "order " << order << " i " << i;
        PRTLIGHT_ASSERT_NEAR_BOUND(gotPortable[i], want[i], floatTol,
                                   prtlight::test::bounds::kFloatRounding)
            << "order " << order << " i " << i;
        for (int ch = 0; ch < 3; ++ch) {
          PRTLIGHT_ASSERT_NEAR_BOUND(gotRgb[i][ch], wantRgb[ch][i], floatTol,
                                     prtlight::test::bounds::kFloatRounding)
              << "order " << order << " i " << i;
          PRTLIGHT_ASSERT_NEAR_BOUND(gotRgbPortable[i][ch], wantRgb[ch][i], floatTol,
                                     prtlight::test::bounds::kFloatRounding)
              << "order " << order;
          PRTLIGHT_ASSERT_NEAR_BOUND(shOut.coeffs[i][ch], wantRgb[ch][i], 1e-6,
                                     prtlight::test::bounds::kFloatRounding)
              << "order " << order;
          PRTLIGHT_ASSERT_NEAR_BOUND(shOutNoCs.coeffs[i][ch], wantRgb[ch][i], 1e-6,
                                     prtlight::test::bounds::kFloatRounding)
              << "order " << order;
        }
      }
    }
}
