#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/volume/transfer_volume.hpp>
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

namespace {

// Two rooms sharing a wall 0.05 thick, a light in room A (x < 0), and the probe grid over both.
Scene twoRooms(bake::BakeSettings& settings) {
  Scene s;
  s.meshes.push_back(box({-1, 0, 0}, {0, 1, 1}, true));    // room A, lit
  s.meshes.push_back(box({0.05f, 0, 0}, {1, 1, 1}, true)); // room B, dark
  s.sphericalLights.push_back({glm::vec3(-0.3f, 0.7f, 0.6f), 0.08f, glm::vec3(30.0f)});
  settings.grid.boundsMin = {-0.875, 0.125, 0.125};
  settings.grid.boundsMax = {0.875, 0.875, 0.875};
  settings.grid.dims = {8, 4, 4};
  settings.bounces = 1;
  settings.faceSize = 16;
  return s;
}

} // namespace

TEST(VolumeGroundTruth, GradientVersusTrilinearNearASphericalLight) {
  // No geometry: the bake is the analytic cap SH; the truth at q is a stratified Monte Carlo
  // projection of the ray-sphere visibility, a different method.
  Scene s;
  const glm::dvec3 c(0.0, 1.2, 0.0);
  const double r = 0.3;
  s.sphericalLights.push_back({glm::vec3(c), float(r), glm::vec3(10.0f)});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<glm::dvec3> points;
  for (int k = 0; k < 12; ++k)
    points.push_back(glm::dvec3(-0.5 + u(rng), -0.5 + 0.9 * u(rng), -0.5 + u(rng)));
  std::vector<ShRgb> truth;
  for (const auto& q : points)
    truth.push_back(sphereLightMonteCarlo(c, r, 10.0, q, 3, 1'000'000, 7));
  // Relative RMS errors measured (trilinear; gradient-aware from neighbours, captures, analytic):
  // 0.128; 0.095, 0.0165, 0.0165 at 3^3; 0.0156; 0.0107, 0.0025, 0.0025 at 5^3; 0.0059; 0.0032,
  // 0.00066, 0.00066 at 9^3. The blend with half the gradient (kGradientBlendWeight) is what wins
  // 6-9x with exact gradients: with the full first-order step it measured 0.131, 0.018, 0.0056
  // (no better than trilinear). Each bound is within 3x of its measurement, the gradient lookups
  // must beat trilinear by 3x (exact gradients) and 1.2x (neighbours), and the sweep must
  // converge: the 9^3 error under a tenth of the 3^3 error.
  struct Step {
    int dims;
    double bound, gradientBound;
  };
  const Step steps[] = {{3, 0.2, 0.05}, {5, 0.05, 0.007}, {9, 0.018, 0.002}};
  double first[2] = {0, 0}, last[2] = {0, 0};
  for (const Step& step : steps) {
    const int dims = step.dims;
    bake::BakeSettings settings;
    settings.grid.boundsMin = {-0.5, -0.5, -0.5};
    settings.grid.boundsMax = {0.5, 0.4, 0.5};
    settings.grid.dims = {dims, dims, dims};
    settings.faceSize = 4; // nothing to hit: the texels only see the (absent) sky
    RadianceVolume neighbours = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    gradientsFromNeighbours(neighbours);
    settings.gradientsFromCaptures = true;
    const RadianceVolume captures = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    settings.gradientsFromCaptures = false;
    settings.analyticGradients = true;
    const RadianceVolume analytic = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    double tri = 0, gradN = 0, gradC = 0, gradA = 0, norm = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const ShRgb a = lookup(neighbours, points[k], LookupMode::Trilinear);
      const ShRgb b = lookup(neighbours, points[k], LookupMode::Gradient);
      const ShRgb c2 = lookup(captures, points[k], LookupMode::Gradient);
      const ShRgb an = lookup(analytic, points[k], LookupMode::Gradient);
      for (int i = 0; i < 9; ++i) {
        gradA += std::pow(an.coeffs[i].x - truth[k].coeffs[i].x, 2);
        tri += std::pow(a.coeffs[i].x - truth[k].coeffs[i].x, 2);
        gradN += std::pow(b.coeffs[i].x - truth[k].coeffs[i].x, 2);
        gradC += std::pow(c2.coeffs[i].x - truth[k].coeffs[i].x, 2);
        norm += std::pow(truth[k].coeffs[i].x, 2);
      }
    }
    const std::string tag = "dims" + std::to_string(dims);
    RecordProperty(tag + "_trilinear_rel_rms", std::to_string(std::sqrt(tri / norm)));
    RecordProperty(tag + "_gradient_neighbours_rel_rms", std::to_string(std::sqrt(gradN / norm)));
    RecordProperty(tag + "_gradient_captures_rel_rms", std::to_string(std::sqrt(gradC / norm)));
    RecordProperty(tag + "_gradient_analytic_rel_rms", std::to_string(std::sqrt(gradA / norm)));
    PRTLIGHT_EXPECT_LT(std::sqrt(gradA / norm), step.gradientBound) << dims;
    PRTLIGHT_EXPECT_LT(std::sqrt(gradC / norm), step.gradientBound) << dims;
    PRTLIGHT_EXPECT_LT(3.0 * std::sqrt(gradA / norm), std::sqrt(tri / norm)) << dims;
    PRTLIGHT_EXPECT_LT(1.2 * std::sqrt(gradN / norm), std::sqrt(tri / norm)) << dims;
    // Both converge as the spacing shrinks.
    PRTLIGHT_EXPECT_LT(std::sqrt(tri / norm), step.bound) << dims;
    if (dims == steps[0].dims) first[0] = std::sqrt(tri / norm), first[1] = std::sqrt(gradC / norm);
    last[0] = std::sqrt(tri / norm), last[1] = std::sqrt(gradC / norm);
  }
  PRTLIGHT_EXPECT_LT(last[0], 0.1 * first[0]) << "trilinear lookups do not converge";
  PRTLIGHT_EXPECT_LT(last[1], 0.1 * first[1]) << "gradient lookups do not converge";
}

TEST(VolumeBake, TwoRoomsDoNotLeakAndSolidsMarkProbesInvalid) {
  bake::BakeSettings settings;
  Scene s = twoRooms(settings);
  s.meshes.push_back(
      box({-0.7f, 0.05f, 0.05f}, {-0.5f, 0.45f, 0.45f}, false)); // a solid block in A
  const RadianceVolume v = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  double litA = 0, darkB = 0;
  int invalid = 0;
  for (std::size_t p = 0; p < settings.grid.probeCount(); ++p) {
    const glm::dvec3 pos = settings.grid.probePosition(p);
    const double e = energy(v.probe(p));
    if (!v.valid[p]) {
      ++invalid;
      EXPECT_TRUE(pos.x > -0.7 && pos.x < -0.5 && pos.y < 0.45 && pos.z < 0.45)
          << "invalid probe outside the solid";
      continue;
    }
    if (pos.x < 0)
      litA = std::max(litA, e);
    else
      darkB = std::max(darkB, e);
  }
  EXPECT_GT(invalid, 0);
  EXPECT_GT(litA, 0.1);
  PRTLIGHT_EXPECT_LT_BOUND(darkB, 1e-6 * litA,
                           "a wall blocks every ray: exactly 0 unless light leaks")
      << "light leaked through the shared wall";
}

TEST(VolumeFile, RoundTripShardsAndCorruption) {
  Scene s;
  s.sphericalLights.push_back({glm::vec3(0.0f, 2.0f, 0.0f), 0.3f, glm::vec3(5.0f)});
  bake::BakeSettings settings;
  settings.grid.dims = {4, 3, 5};
  settings.faceSize = 4;
  const std::size_t total = settings.grid.probeCount();
  RadianceVolume full = bake::bakeVolume(s, settings, 0, total);
  gradientsFromNeighbours(full);
  const std::string fullPath = scratch("full.vol").string();
  io::writeVolume(fullPath, full);
  io::VolumeFileInfo info;
  const RadianceVolume back = io::readVolume(fullPath, &info);
  EXPECT_EQ(back.coeffs, full.coeffs);
  EXPECT_EQ(back.gradients, full.gradients);
  EXPECT_TRUE(info.hasGradients);
  // Three shards merge to the same bytes.
  std::vector<std::string> shards;
  for (std::uint32_t k = 0; k < 3; ++k) {
    const std::size_t b = total * k / 3, e = total * (k + 1) / 3;
    RadianceVolume part = bake::bakeVolume(s, settings, b, e);
    part.gradients.clear();
    shards.push_back(scratch("shard" + std::to_string(k) + ".vol").string());
    io::writeVolume(shards.back(), part, b, e, k, 3);
  }
  const std::string mergedPath = scratch("merged.vol").string();
  io::writeVolume(mergedPath, io::mergeShards({shards[2], shards[0], shards[1]}));
  std::ifstream a(fullPath, std::ios::binary), b(mergedPath, std::ios::binary);
  const std::string bytesA((std::istreambuf_iterator<char>(a)), {}),
      bytesB((std::istreambuf_iterator<char>(b)), {});
  EXPECT_TRUE(bytesA == bytesB) << "merged shards differ from the one-piece bake";
  EXPECT_THROW(io::mergeShards({shards[0], shards[2]}), Error);                       // a gap
  EXPECT_THROW(io::mergeShards({shards[0], shards[0], shards[1], shards[2]}), Error); // overlap
  // Truncation and a flipped byte are caught.
  const std::string cut = scratch("cut.vol").string(), flipped = scratch("flipped.vol").string();
  std::ofstream(cut, std::ios::binary) << bytesA.substr(0, bytesA.size() - 10);
  std::string f = bytesA;
  f[200] ^= 0x10;
  std::ofstream(flipped, std::ios::binary) << f;
  EXPECT_THROW(io::readVolume(cut), Error);
  try {
    io::readVolume(flipped);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  std::ofstream(scratch("junk.vol"), std::ios::binary) << std::string(300, 'x');
  EXPECT_THROW(io::readVolume(scratch("junk.vol").string()), Error);
  EXPECT_THROW(io::readVolume("/nonexistent.vol"), Error);
}

// Annen04's analytic gradient (texel distance + normal, closed form for spherical lights)
// against central differences of the bake on a scene without occlusion boundaries, where the
// analytic form is exact: a 2x2 panel above the probe lit by a spherical light the probe also
// sees, on a black background (a lit sky behind the panel would be an occlusion boundary).
TEST(VolumeGradients, AnalyticMatchesCentralDifferencesWithoutOcclusionBoundaries) {
  Scene s;
  s.shOrder = 3;
  Mesh panel;
  panel.positions = {{-1, 1.2f, -1}, {1, 1.2f, -1}, {1, 1.2f, 1}, {-1, 1.2f, 1}};
  panel.normals.assign(4, glm::vec3(0, -1, 0));
  panel.indices = {0, 1, 2, 0, 2, 3}; // faces down, towards the probe
  s.meshes = {panel};
  s.sphericalLights = {{glm::vec3(0.5f, 0.95f, 0.2f), 0.05f, glm::vec3(200.0f), true}};
  const bake::RayScene rays(s);
  bake::BakeSettings settings;
  settings.faceSize = 128;
  settings.bounces = 1;
  settings.analyticGradients = true;
  const glm::dvec3 p(0.1, 0.2, -0.15);
  const bake::ProbeResult r = bake::incidentRadiance(rays, s, p, 3, settings);
  bake::BakeSettings plain = settings;
  plain.analyticGradients = false;
  constexpr double h = 0.02;
  double num = 0, den = 0;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 e(0.0);
    e[a] = h;
    const ShRgb hi = bake::incidentRadiance(rays, s, p + e, 3, plain).radiance;
    const ShRgb lo = bake::incidentRadiance(rays, s, p - e, 3, plain).radiance;
    for (int i = 0; i < 9; ++i) {
      const glm::dvec3 fd = (hi.coeffs[i] - lo.coeffs[i]) / (2 * h);
      const glm::dvec3 d = r.gradient[a].coeffs[i] - fd;
      num += glm::dot(d, d);
      den += glm::dot(fd, fd);
    }
  }
  const double rel = std::sqrt(num / den);
  RecordProperty("analytic_vs_central_rel_rms", std::to_string(rel));
  PRTLIGHT_EXPECT_LT(rel, 0.02); // measured 0.3-0.7 % at faces 128-256
  // Without the panel's term (the light only) the gradient would be far off: the test sees it.
  Scene lightOnly = s;
  lightOnly.meshes.clear();
  const bake::RayScene none(lightOnly);
  const bake::ProbeResult l = bake::incidentRadiance(none, lightOnly, p, 3, settings);
  double diff = 0;
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 9; ++i) {
      const glm::dvec3 d = r.gradient[a].coeffs[i] - l.gradient[a].coeffs[i];
      diff += glm::dot(d, d);
    }
  EXPECT_GT(std::sqrt(diff / den), 0.1);
  bake::BakeSettings high = settings;
  EXPECT_THROW(bake::incidentRadiance(rays, s, p, 6, high), Error);
}

// Multi-bounce bakes against the integrating sphere: inside a closed sphere of albedo rho lit by a
// small spherical light at its centre, every wall point receives E_dir = pi L (r/R)^2 directly and
// the walls' radiance after N bounces is rho/pi E_dir (1 + rho + ... + rho^(N-1)), seen uniformly
// from any probe inside, except through the light itself, which hides the wall behind it. The
// bake lights surfaces by cap rays to the light (exact in the limit, not an SH of the light).
TEST(VolumeBake, BouncesConvergeLikeAnIntegratingSphere) {
  Scene s;
  s.shOrder = 3;
  const float R = 2.0f, r = 0.1f, L = 50.0f, rho = 0.5f;
  s.materials = {Material{"wall", glm::vec3(rho)}};
  Mesh room = makeSphere(glm::vec3(0.0f), R, 96);
  for (auto& n : room.normals) n = -n;
  for (std::size_t i = 0; i < room.indices.size(); i += 3)
    std::swap(room.indices[i + 1], room.indices[i + 2]);
  s.meshes = {room};
  s.sphericalLights = {{glm::vec3(0.0f), r, glm::vec3(L), true}};
  bake::BakeSettings settings;
  settings.grid.boundsMin = glm::dvec3(-1.0);
  settings.grid.boundsMax = glm::dvec3(1.0);
  settings.grid.dims = {3, 3, 3};
  settings.grid.order = 3;
  settings.faceSize = 16;
  const double eDir = std::numbers::pi * L * (r / R) * (r / R);
  // The probe at (1, 0, 0), a unit from the light: the light's own DC there (analytic) is
  // subtracted, and it hides the fraction (1 - cos tau)/2 of the walls, sin tau = r.
  const std::size_t probe = settings.grid.index(2, 1, 1);
  const glm::dvec3 p = settings.grid.probePosition(probe);
  const double lightDc = sphereLight(3, glm::dvec3(0.0), r, p, glm::dvec3(L)).coeffs[0].x;
  const double unhidden = 1.0 - (1.0 - std::sqrt(1.0 - double(r) * r / glm::dot(p, p))) / 2.0;
  double previous = 0.0;
  for (int bounces : {1, 2, 3}) {
    settings.bounces = bounces;
    const RadianceVolume v = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    double sum = 0.0;
    for (int k = 0; k < bounces; ++k) sum += std::pow(rho, k);
    const double expect =
        2.0 * std::sqrt(std::numbers::pi) * rho / std::numbers::pi * eDir * sum * unhidden;
    const double walls = v.probe(probe).coeffs[0].x - lightDc;
    PRTLIGHT_EXPECT_NEAR(walls, expect, 0.008 * expect) << bounces << " bounces";
    EXPECT_GT(walls, previous);
    previous = walls;
  }
  settings.bounces = 17;
  EXPECT_THROW(bake::bakeVolume(s, settings, 0, 1), Error);
}

// Leaks at lookup time: queries in the dark room next to the shared wall blend probes of the lit
// room (their 8 neighbours straddle the wall). DDGI-style depth moments cut those probes out;
// back-face weighting with the wall's normal helps too. Depth survives the volume file.
TEST(VolumeBake, DepthMomentsStopLeaksThroughAWallAtLookup) {
  bake::BakeSettings settings;
  Scene s = twoRooms(settings);
  const RadianceVolume v = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
  ASSERT_EQ(v.depth.size(), settings.grid.probeCount() * 12);
  double plain = 0, withDepth = 0, withNormal = 0, lit = 0;
  const glm::dvec3 wallNormal(1, 0, 0); // room B's side of the wall faces +x
  for (double y : {0.3, 0.5, 0.7})
    for (double z : {0.3, 0.6}) {
      const glm::dvec3 q(0.07, y, z); // in room B, just behind the wall (the cell spans it)
      LookupOptions none;
      none.useDepth = false;
      plain = std::max(plain, energy(lookup(v, q, none)));
      withDepth = std::max(withDepth, energy(lookup(v, q, LookupOptions{})));
      LookupOptions normalOnly = none;
      normalOnly.normal = &wallNormal;
      withNormal = std::max(withNormal, energy(lookup(v, q, normalOnly)));
      lit = std::max(lit, energy(lookup(v, glm::dvec3(-0.3, y, z), LookupOptions{})));
    }
  RecordProperty("leak_plain_depth_normal", std::to_string(plain / lit) + " " +
                                                std::to_string(withDepth / lit) + " " +
                                                std::to_string(withNormal / lit));
  EXPECT_GT(plain, 0.05 * lit) << "the test needs a leak to stop";
  PRTLIGHT_EXPECT_LT(withDepth, 0.1 * plain); // measured: 12.2 % of the lit room's energy -> 0.9 %

  EXPECT_LT(withNormal, plain);
  // Round trip through a file keeps the moments (and the leak-free lookups).
  const std::string path = scratch("depth.vol").string();
  io::writeVolume(path, v);
  const io::MappedVolume mapped(path);
  ASSERT_NE(mapped.view().depth, nullptr);
  std::vector<float> a(27), b(27);
  lookup(v.view(), glm::dvec3(0.07, 0.5, 0.3), LookupOptions{}, a.data());
  lookup(mapped.view(), glm::dvec3(0.07, 0.5, 0.3), LookupOptions{}, b.data());
  EXPECT_EQ(a, b);
  fs::remove(path);
}

// Emissive surfaces: inside a closed sphere whose walls emit E and reflect rho, the centre probe
// sees uniform radiance E at 0 and 1 bounces (emitted light reaches other surfaces through the
// volume, from 2 bounces on) and E (1 + rho + ... + rho^(N-1)) at N >= 2 bounces.
TEST(VolumeBake, EmissiveWallsAndTheirBounces) {
  Scene s;
  s.shOrder = 3;
  const float E = 2.0f, rho = 0.5f;
  Material glow{"glow", glm::vec3(rho)};
  glow.emission = glm::vec3(E);
  s.materials = {glow};
  Mesh room = makeSphere(glm::vec3(0.0f), 2.0f, 96);
  for (auto& n : room.normals) n = -n;
  for (std::size_t i = 0; i < room.indices.size(); i += 3)
    std::swap(room.indices[i + 1], room.indices[i + 2]);
  s.meshes = {room};
  bake::BakeSettings settings;
  settings.grid.boundsMin = glm::dvec3(-1.0);
  settings.grid.boundsMax = glm::dvec3(1.0);
  settings.grid.dims = {3, 3, 3};
  settings.faceSize = 16;
  const std::size_t centre = settings.grid.index(1, 1, 1);
  const double y0 = 2.0 * std::sqrt(std::numbers::pi); // DC of unit radiance
  for (int bounces : {0, 1, 2, 3}) {
    settings.bounces = bounces;
    const RadianceVolume v = bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
    double sum = 1.0;
    for (int k = 1; k < bounces; ++k) sum += std::pow(rho, k);
    const double expect = E * sum * y0;
    PRTLIGHT_EXPECT_NEAR(v.probe(centre).coeffs[0].x, expect, 3e-4 * expect)
        << bounces << " bounces";
    PRTLIGHT_EXPECT_NEAR(v.probe(centre).coeffs[4].x, 0.0, 0.003 * expect); // uniform: no band 2
  }
}

namespace {

// The room with a skylight, its sky a hemisphere plus a sun disc (both listed as sources, as a
// scene file gives them), at texel centres so that every bake below casts the same primary rays.
Scene roomWithSkyAndSun(bake::BakeSettings& settings) {
  Scene s = roomWithSkylight(0.4f);
  s.environmentSources.clear();
  EnvironmentSource hemi;
  hemi.kind = EnvironmentSource::Kind::Hemisphere;
  hemi.sky = glm::dvec3(1.0, 1.2, 1.5);
  hemi.ground = glm::dvec3(0.2);
  EnvironmentSource sun;
  sun.kind = EnvironmentSource::Kind::Disc;
  sun.direction = glm::normalize(glm::dvec3(0.2, 1.0, 0.1));
  sun.halfAngle = 0.1;
  sun.color = glm::dvec3(200.0, 180.0, 150.0);
  s.environmentSources = {hemi, sun};
  ShRgb sky = hemisphereLight(8, hemi.direction, hemi.sky, hemi.ground);
  sky += discLight(8, sun.direction, sun.halfAngle, sun.color);
  s.environment = withOrder(sky, s.shOrder);
  settings.grid.boundsMin = {-0.7, 0.3, -0.7};
  settings.grid.boundsMax = {0.7, 1.7, 0.7};
  settings.grid.dims = {3, 3, 3};
  settings.grid.order = 3;
  settings.faceSize = 12;
  settings.raysPerTexel = 0;
  settings.bounces = 1;
  return s;
}

RadianceVolume bakeWith(const Scene& s, bake::BakeSettings settings, VolumeContent content,
                        int bounces) {
  settings.content = content;
  settings.bounces = bounces;
  return bake::bakeVolume(s, settings, 0, settings.grid.probeCount());
}

// sum_k a_k v_k coefficient by coefficient, against `whole`, relative to whole's largest.
void expectSum(const RadianceVolume& whole,
               const std::vector<std::pair<double, const RadianceVolume*>>& parts,
               const char* what) {
  double largest = 0.0;
  for (float c : whole.coeffs) largest = std::max(largest, double(std::abs(c)));
  double worst = 0.0;
  for (std::size_t i = 0; i < whole.coeffs.size(); ++i) {
    double sum = 0.0;
    for (const auto& [a, v] : parts) sum += a * v->coeffs[i];
    worst = std::max(worst, std::abs(sum - whole.coeffs[i]));
  }
  // Float storage of each volume and the order of the sums: a few float steps of the largest.
  EXPECT_LT(worst, 1e-5 * largest) << what << ": off by " << worst << " of " << largest;
}

} // namespace

// issue 32: everything = sky + indirect + the lights' and the sun's direct light; sky + indirect
// = indirect + the rest of the sky's direct light. The parts come from bakes that see only that
// light directly (no bounce), so the sums hold to float rounding, and any light counted twice or
// lost fails them.
TEST(VolumeContents, TheThreeContentsAddUpToEverything) {
  bake::BakeSettings settings;
  const Scene s = roomWithSkyAndSun(settings);
  ASSERT_FALSE(s.sphericalLights.empty());
  const RadianceVolume all = bakeWith(s, settings, VolumeContent::Everything, 1);
  const RadianceVolume skyIndirect = bakeWith(s, settings, VolumeContent::SkyAndIndirect, 1);
  const RadianceVolume indirect = bakeWith(s, settings, VolumeContent::IndirectOnly, 1);
  // The direct parts: each light alone, no bounce. Lights of zero radiance still hide the sky
  // behind them, as in the full bake.
  Scene lightsOnly = s, sunOnly = s, restOfSky = s;
  lightsOnly.environment = ShRgb();
  lightsOnly.environmentSources.clear();
  for (Scene* t : {&sunOnly, &restOfSky})
    for (auto& l : t->sphericalLights) l.radiance = glm::vec3(0.0f);
  sunOnly.environment = environmentDirectTerms(s, s.shOrder);
  restOfSky.environment = s.environment;
  ShRgb minusSun = environmentDirectTerms(s, s.shOrder);
  minusSun *= -1.0;
  restOfSky.environment += minusSun;
  const RadianceVolume lights = bakeWith(lightsOnly, settings, VolumeContent::Everything, 0);
  const RadianceVolume sun = bakeWith(sunOnly, settings, VolumeContent::Everything, 0);
  const RadianceVolume rest = bakeWith(restOfSky, settings, VolumeContent::Everything, 0);
  expectSum(all, {{1.0, &skyIndirect}, {1.0, &lights}, {1.0, &sun}}, "everything");
  expectSum(skyIndirect, {{1.0, &indirect}, {1.0, &rest}}, "sky + indirect");
  // Not vacuous: each part carries light, and the indirect part is not zero.
  for (const RadianceVolume* v : {&lights, &sun, &rest, &indirect})
    EXPECT_GT(v->probe(13).coeffs[0].x, 1e-3 * all.probe(13).coeffs[0].x);
  // The records say what is missing: every light, for both partial contents.
  EXPECT_EQ(all.bake.content, VolumeContent::Everything);
  EXPECT_EQ(all.bake.perPixelLights, 0u);
  EXPECT_EQ(skyIndirect.bake.content, VolumeContent::SkyAndIndirect);
  EXPECT_EQ(indirect.bake.perPixelLights, (1u << s.sphericalLights.size()) - 1);
}

// The same split for transfer volumes, relit: everything = sky + indirect + the lights' direct
// light, sky + indirect = indirect + the relit sky's direct light; the relit records say so.
TEST(VolumeContents, TransferVolumesSplitTheSameWayWhenRelit) {
  bake::BakeSettings settings;
  const Scene s = roomWithSkyAndSun(settings);
  const ShRgb sky = withOrder(s.environment, 3);
  auto relit = [&](VolumeContent content) {
    bake::BakeSettings t = settings;
    t.content = content;
    return relight(bake::bakeTransferVolume(s, t, 3), sky);
  };
  const RadianceVolume all = relit(VolumeContent::Everything);
  const RadianceVolume skyIndirect = relit(VolumeContent::SkyAndIndirect);
  const RadianceVolume indirect = relit(VolumeContent::IndirectOnly);
  Scene lightsOnly = s, skyOnly = s;
  lightsOnly.environment = ShRgb();
  lightsOnly.environmentSources.clear();
  for (auto& l : skyOnly.sphericalLights) l.radiance = glm::vec3(0.0f);
  skyOnly.environment = sky;
  skyOnly.environmentSources.clear(); // the relit sky is SH alone: no disc terms of its own
  const RadianceVolume lights = bakeWith(lightsOnly, settings, VolumeContent::Everything, 0);
  const RadianceVolume skyDirect = bakeWith(skyOnly, settings, VolumeContent::Everything, 0);
  expectSum(all, {{1.0, &skyIndirect}, {1.0, &lights}}, "relit everything");
  expectSum(skyIndirect, {{1.0, &indirect}, {1.0, &skyDirect}}, "relit sky + indirect");
  for (const RadianceVolume* v : {&lights, &skyDirect, &indirect})
    EXPECT_GT(v->probe(13).coeffs[0].x, 1e-3 * all.probe(13).coeffs[0].x);
  EXPECT_EQ(skyIndirect.bake.content, VolumeContent::SkyAndIndirect);
  EXPECT_EQ(indirect.bake.content, VolumeContent::IndirectOnly);
  EXPECT_EQ(skyIndirect.bake.perPixelLights, (1u << s.sphericalLights.size()) - 1);
}

// A light marked "drawn": "per-pixel" leaves only its direct light out, whatever the content.
TEST(VolumeContents, ALightDrawnPerPixelLeavesOnlyItsDirectLightOut) {
  bake::BakeSettings settings;
  const Scene s = roomWithSkyAndSun(settings);
  Scene marked = s, lightsOnly = s;
  marked.sphericalLights[0].inProbes = false;
  lightsOnly.environment = ShRgb();
  lightsOnly.environmentSources.clear();
  const RadianceVolume all = bakeWith(s, settings, VolumeContent::Everything, 1);
  const RadianceVolume withoutIt = bakeWith(marked, settings, VolumeContent::Everything, 1);
  const RadianceVolume itsDirect = bakeWith(lightsOnly, settings, VolumeContent::Everything, 0);
  expectSum(all, {{1.0, &withoutIt}, {1.0, &itsDirect}}, "per-pixel light");
  EXPECT_EQ(withoutIt.bake.perPixelLights, 1u);
  // Its bounces stay: the marked bake is brighter than the same scene without the light at all.
  Scene dark = s;
  dark.sphericalLights[0].radiance = glm::vec3(0.0f);
  const RadianceVolume none = bakeWith(dark, settings, VolumeContent::Everything, 1);
  EXPECT_GT(withoutIt.probe(13).coeffs[0].x, 1.01 * none.probe(13).coeffs[0].x);
}
