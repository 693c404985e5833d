// Shadowed relighting (issue 5): transfer vectors in SH and Haar against closed forms and an
// independent finer quadrature.
#include <prtlight/bake/transfer.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;

namespace {

// A horizontal quad at height h over x in [x0, x1], z in [-w, w], facing down (towards y < h).
Mesh ceiling(float h, float x0, float x1, float w) {
  Mesh m;
  m.positions = {{x0, h, -w}, {x1, h, -w}, {x1, h, w}, {x0, h, w}};
  m.normals.assign(4, glm::vec3(0, -1, 0));
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

ShRgb constantLight(double value) {
  ShRgb c(1);
  c.coeffs[0] = glm::dvec3(value * 2.0 * std::sqrt(std::numbers::pi));
  return c;
}

} // namespace

// Under a constant sky, an open vertex receives pi; at the edge of a plane over the x > 0 half
// (100 units wide, 1 above), pi/2 up to the sliver near the horizon (atan(1/100): under 0.03 %).
TEST(Transfer, OpenAndHalfCoveredVerticesUnderAConstantSky) {
  Scene scene;
  scene.meshes = {ceiling(1.0f, 0.0f, 100.0f, 100.0f)};
  const bake::RayScene rays(scene);
  const std::vector<glm::vec3> pos = {{-200, 0, 0}, {0, 0, 0}}, nrm = {{0, 1, 0}, {0, 1, 0}};
  bake::TransferSettings s;
  s.shOrder = 6;
  s.faceSize = 32;
  const bake::VertexTransfer t = bake::computeTransfer(rays, pos, nrm, s);
  const auto sh = bake::relightSh(t, constantLight(1.0));
  CubeMap sky = cubeMapFromFunction(32, [](const glm::dvec3&) { return glm::dvec3(1.0); });
  const auto haar = bake::relightHaar(t, bake::sparseHaarLight(sky, 6 * 32 * 32));
  const double pi = std::numbers::pi;
  PRTLIGHT_EXPECT_NEAR(sh[0].x, pi, 8e-4 * pi);
  PRTLIGHT_EXPECT_NEAR(haar[0].x, pi, 8e-4 * pi);
  // The vertex at x = 0 sees the open half (and the covered half's horizon sliver).
  PRTLIGHT_EXPECT_NEAR(haar[1].x, pi / 2, 4e-4 * pi);
  PRTLIGHT_EXPECT_NEAR(sh[1].x, pi / 2, 4e-4 * pi);
  // The same quadrature as the reference at face 32 (Parseval through the Haar transform).
  Image flat(64, 32);
  std::fill(flat.rgb.begin(), flat.rgb.end(), 1.0f);
  const bake::ShadowedReference ref32(rays, pos, nrm, 32), ref128(rays, pos, nrm, 128);
  const auto r32 = ref32.irradiance(flat, glm::dmat3(1.0));
  const auto r128 = ref128.irradiance(flat, glm::dmat3(1.0));
  for (int v = 0; v < 2; ++v) {
    PRTLIGHT_EXPECT_NEAR_BOUND(haar[v].x, r32[v].x, 1e-6 * pi,
                               prtlight::test::bounds::kFloatRounding);
    PRTLIGHT_EXPECT_NEAR(r128[v].x, v == 0 ? pi : pi / 2, 2.5e-4 * pi);
  }
}

// On a real map and a shadowed vertex set, relit errors against the finer reference fall as K
// and the SH order grow, and Haar with every term equals the face-32 reference integral.
TEST(Transfer, RelightingErrorFallsWithTermsOnARealMap) {
  Scene scene;
  scene.meshes = {ceiling(1.0f, 0.0f, 3.0f, 3.0f), ceiling(0.5f, -2.0f, -0.5f, 0.5f)};
  const bake::RayScene rays(scene);
  std::vector<glm::vec3> pos, nrm;
  for (int i = 0; i < 40; ++i) {
    pos.push_back({-3.0f + 0.15f * i, 0.0f, 0.1f * (i % 7) - 0.3f});
    nrm.push_back(glm::normalize(glm::vec3(0.2f * std::sin(float(i)), 1.0f, 0.1f)));
  }
  const Image map = io::loadImage("/usr/share/blender/datafiles/studiolights/world/sunrise.exr");
  bake::TransferSettings s;
  s.shOrder = 10;
  s.faceSize = 32;
  const bake::VertexTransfer t = bake::computeTransfer(rays, pos, nrm, s);
  const bake::ShadowedReference ref(rays, pos, nrm, 128);
  const auto truth = ref.irradiance(map, glm::dmat3(1.0));
  auto error = [&](const std::vector<glm::vec3>& got) {
    return prtlight::testing::relativeRms(got, truth);
  };
  const CubeMap cube = resampleToCube(map, 32);
  const double h10 = error(bake::relightHaar(t, bake::sparseHaarLight(cube, 10)));
  const double h100 = error(bake::relightHaar(t, bake::sparseHaarLight(cube, 100)));
  const double hall = error(bake::relightHaar(t, bake::sparseHaarLight(cube, 6 * 32 * 32)));
  const ShRgb light = projectLatLong(map, 10);
  const double sh3 = error(bake::relightSh(t, withOrder(light, 3)));
  const double sh10 = error(bake::relightSh(t, light));
  EXPECT_LT(h100, h10);
  PRTLIGHT_EXPECT_LT(hall, h100);
  // Every term: what is left is the face-32 quadrature itself against face 128 (visibility
  // steps of 2.8 degrees at the shadow edges this sun crosses): measured 3.9 %.
  PRTLIGHT_EXPECT_LT(hall, 0.08) << "face-32 quadrature vs the face-128 reference";
  PRTLIGHT_EXPECT_LT(sh10, sh3);
  RecordProperty("haar_10_100_all",
                 std::to_string(h10) + " " + std::to_string(h100) + " " + std::to_string(hall));
  RecordProperty("sh_3_10", std::to_string(sh3) + " " + std::to_string(sh10));
  std::printf("relit error: Haar K=10 %.4f, 100 %.4f, all %.4f; SH order 3 %.4f, 10 %.4f\n", h10,
              h100, hall, sh3, sh10);
  EXPECT_THROW(bake::computeTransfer(rays, pos, {}, s), Error);
  bake::TransferSettings bad = s;
  bad.faceSize = 24;
  EXPECT_THROW(bake::computeTransfer(rays, pos, nrm, bad), Error);
}

namespace {

// A grid of n x n quads from `origin` along eu and ev, facing cross(eu, ev), into m.
void addGrid(Mesh& m, const glm::vec3& origin, const glm::vec3& eu, const glm::vec3& ev, int n) {
  const glm::vec3 normal = glm::normalize(glm::cross(eu, ev));
  const auto base = std::uint32_t(m.positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.positions.push_back(origin + (float(i) / n) * eu + (float(j) / n) * ev);
      m.normals.push_back(normal);
    }
  auto at = [&](int i, int j) { return base + std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j),
                                         at(i + 1, j + 1), at(i, j + 1)});
}

} // namespace

// Interreflected transfer against the reference renderer: the inside corner of a box (a floor and
// two walls of albedo 0.8) under a constant sky. The reference's irradiance at a floor point,
// with the light arriving after up to 2 reflections (Monte Carlo of the light itself, its own ray
// casting), against 2 interreflection passes, at points 1/12, 1/6 and 1/2 from the walls and out
// in the open. The bounce's gain (with minus without) converges to the reference's at first
// order in the mesh spacing: the transfer is interpolated linearly over each triangle, and light
// near a corner is not linear. So the gain is checked at two meshes, 12 and 24 quads a side.
TEST(Transfer, InterreflectionsMatchTheReferenceInACorner) {
  const float rho = 0.8f;
  const double L = 1.0;
  ShRgb sky(1);
  sky.coeffs[0] = glm::dvec3(L * std::sqrt(4.0 * std::numbers::pi));
  const glm::dvec3 points[] = {{1.0 / 12, 0, 1.0 / 12},
                               {1.0 / 6, 0, 1.0 / 6},
                               {1.0 / 2, 0, 1.0 / 12},
                               {10.0 / 12, 0, 11.0 / 12}};
  std::vector<double> worstGainError;
  for (int grid : {12, 24}) {
    Scene scene;
    scene.materials = {Material{"corner", glm::vec3(rho)}};
    Mesh corner;
    addGrid(corner, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, grid); // floor, facing +y
    addGrid(corner, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, grid); // wall x = 0, facing +x
    addGrid(corner, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, grid); // wall z = 0, facing +z
    scene.meshes.push_back(corner);
    scene.environment = sky;
    const bake::RayScene rays(scene);
    bake::TransferSettings ts;
    ts.shOrder = 3;
    ts.faceSize = 32;
    ts.haar = false;
    ts.albedo = rho;
    ts.triangles = &scene.meshes[0].indices;
    std::vector<glm::vec3> e[2];
    for (int b : {0, 1}) {
      ts.bounces = 2 * b;
      e[b] = bake::relightSh(
          bake::computeTransfer(rays, scene.meshes[0].positions, scene.meshes[0].normals, ts), sky);
    }
    reference::Settings rs;
    rs.mode = reference::Mode::Full;
    double worst = 0.0;
    for (const glm::dvec3& q : points) {
      // The floor's vertex at q: its first grid^2 + ... vertices, row z, column x.
      const std::size_t v = std::size_t(std::lround(q.x * grid)) * std::size_t(grid + 1) +
                            std::size_t(std::lround(q.z * grid));
      ASSERT_LT(glm::length(glm::dvec3(scene.meshes[0].positions[v]) - q), 1e-6);
      double ref[2];
      for (int b : {0, 1}) {
        rs.bounces = 2 * b + 1;
        ref[b] = reference::Renderer(scene, rs)
                     .irradiance(q, glm::dvec3(0, 1, 0), 40000, std::uint64_t(v + 1))
                     .value.x;
      }
      const double gain = e[1][v].x - e[0][v].x, refGain = ref[1] - ref[0];
      EXPECT_GT(refGain, 0.1 * ref[0]) << "the bounce matters here";
      worst = std::max(worst, std::abs(gain - refGain) / refGain);
      std::printf("grid %d at (%.3f, %.3f): E %.4f (reference %.4f), gain %.4f (%.4f)\n", grid, q.x,
                  q.z, e[1][v].x, ref[1], gain, refGain);
    }
    worstGainError.push_back(worst);
  }
  std::printf("worst bounce-gain error: %.3g at 12 quads a side, %.3g at 24\n", worstGainError[0],
              worstGainError[1]);
  PRTLIGHT_EXPECT_LT(worstGainError[1], 0.6 * worstGainError[0]); // first order: about 0.5
  PRTLIGHT_EXPECT_LT(worstGainError[1], 0.2);
}
