// Environment: the turned SH on both paths against the projection of a map built already turned
// (an analytic field sampled at R^T d, independent of the rotation code), its caching, and its
// refusals.
#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/scene/environment.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <memory>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {

// A smooth field (bands 0..2 only, so order-3 SH hold it): RGB differ so that channels cannot mix.
glm::dvec3 field(const glm::dvec3& d) {
  return glm::dvec3(1.0 + 0.5 * d.x, 0.8 + 0.3 * d.y * d.z, 0.6 + 0.4 * d.z + 0.2 * d.x * d.x);
}

// A lat-long map of f(M d) at its texel centres, in the library's lat-long convention.
std::shared_ptr<const Image> map(int w, const glm::dmat3& M) {
  auto img = std::make_shared<Image>(w, w / 2);
  for (int y = 0; y < w / 2; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 d = glm::normalize(latLongDirection((x + 0.5) / w, (y + 0.5) / (w / 2)));
      const glm::dvec3 v = field(M * d);
      for (int c = 0; c < 3; ++c) img->pixel(x, y)[c] = float(v[c]);
    }
  return img;
}

double relativeDifference(const ShRgb& a, const ShRgb& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < b.coeffs.size(); ++i) {
    const glm::dvec3 d = a.coeffs[i] - b.coeffs[i];
    num += glm::dot(d, d);
    den += glm::dot(b.coeffs[i], b.coeffs[i]);
  }
  return std::sqrt(num / den);
}

const glm::dmat3 kTurn =
    glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(0.3, 1.0, -0.4))));

} // namespace

TEST(Environment, BothPathsTurnTheMapAsAMapBuiltTurned) {
  Environment env = Environment::fromMap(map(256, glm::dmat3(1.0)), 3, 32);
  env.setRotation(kTurn);
  // Light from d arrives from R d: the turned map at d shows the original at R^T d.
  const ShRgb expected = projectLatLong(*map(256, glm::transpose(kTurn)), 3);
  const double sh = relativeDifference(env.radianceSh(), expected);
  RecordProperty("sh_rotation_relative_l2", std::to_string(sh));
  // Both sides are quadratures of the same band-limited field on 256 x 128 texels (measured
  // 2.8e-5).
  PRTLIGHT_EXPECT_LT(sh, 8e-5);
  // Every Haar term kept and no blur: only the cube resampling and its projection differ.
  env.setHaar(Environment::Haar{6 * 32 * 32, 0.0});
  const double haar = relativeDifference(env.radianceSh(), expected);
  RecordProperty("haar_relative_l2", std::to_string(haar));
  PRTLIGHT_EXPECT_LT(haar, 6.5e-4); // measured 2.3e-4
  // Few terms: an approximation, still close for this smooth field, and not the same SH.
  env.setHaar(Environment::Haar{40, 0.0});
  EXPECT_GT(relativeDifference(env.radianceSh(), expected), haar);
}

TEST(Environment, RecomputesOnlyWhatChanged) {
  Environment env = Environment::fromMap(map(64, glm::dmat3(1.0)), 3, 16);
  const std::uint64_t first = env.revision();
  EXPECT_EQ(env.revision(), first);
  env.setRotation(glm::dmat3(1.0)); // the same: nothing to do
  EXPECT_EQ(env.revision(), first);
  env.setRotation(kTurn);
  EXPECT_EQ(env.revision(), first + 1);
  env.setHaar(Environment::Haar{100, 0.0});
  env.setHaar(Environment::Haar{100, 0.0});
  EXPECT_EQ(env.revision(), first + 2);
  env.setWindow(WindowKind::Hanning, 4.0); // applied by the renderers, not to the SH
  EXPECT_EQ(env.revision(), first + 2);

  Scene scene;
  env.applyTo(scene);
  EXPECT_EQ(scene.environment.coeffs, env.radianceSh().coeffs);
  EXPECT_EQ(scene.environmentWindow, WindowKind::Hanning);
  ASSERT_EQ(scene.environmentSources.size(), 1u);
  // The reference's source is the full map, turned: radiance from R d is the map's at d.
  const glm::dvec3 d = glm::normalize(glm::dvec3(0.2, 0.5, -0.8));
  const glm::dvec3 seen = environmentRadiance(scene, kTurn * d), own = field(d);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(seen[c], own[c], 0.02);
}

TEST(Environment, AScenesOwnEnvironmentTurnsWithItsSources) {
  Scene base;
  base.environment = projectLatLong(*map(64, glm::dmat3(1.0)), 3);
  EnvironmentSource coefficients;
  coefficients.kind = EnvironmentSource::Kind::Coefficients;
  coefficients.coefficients = base.environment;
  base.environmentSources = {coefficients};
  Environment env = Environment::fromScene(base);
  env.setRotation(kTurn);
  Scene scene;
  env.applyTo(scene);
  const glm::dvec3 d = glm::normalize(glm::dvec3(-0.6, 0.1, 0.4));
  const glm::dvec3 bySh = evalSh(scene.environment, kTurn * d),
                   bySource = environmentRadiance(scene, kTurn * d),
                   own = evalSh(base.environment, d);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(bySh[c], own[c], 1e-9);
    EXPECT_NEAR(bySource[c], own[c], 1e-9);
  }
  EXPECT_THROW(env.setHaar(Environment::Haar{}), Error); // no map to re-project
}

TEST(Environment, BadSettingsAreRefused) {
  EXPECT_THROW(Environment::fromMap(nullptr), Error);
  EXPECT_THROW(Environment::fromMap(map(64, glm::dmat3(1.0)), 3, 24), Error);
  EXPECT_THROW(Environment::fromMap(map(64, glm::dmat3(1.0)), 99), Error);
  auto nan = std::make_shared<Image>(*map(64, glm::dmat3(1.0)));
  nan->rgb[5] = std::nanf("");
  EXPECT_THROW(Environment::fromMap(nan), Error);
  Environment env = Environment::fromMap(map(64, glm::dmat3(1.0)), 3, 16);
  EXPECT_THROW(env.setRotation(glm::dmat3(2.0)), Error);
  EXPECT_THROW(env.setRotation(glm::dmat3(-1.0)), Error); // a reflection
  EXPECT_THROW(env.setHaar(Environment::Haar{0, 0.0}), Error);
  EXPECT_THROW(env.setHaar(Environment::Haar{10, std::nan("")}), Error);
  EXPECT_THROW(env.setWindow(WindowKind::Lanczos, -1.0), Error);
  // Refusals leave the environment as it was.
  EXPECT_EQ(env.rotation(), glm::dmat3(1.0));
  EXPECT_FALSE(env.haar().has_value());
}
