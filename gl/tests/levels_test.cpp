// Three levels of image tests (docs/gl.md, "What each comparison proves"):
//  (a) OSMesa against cpu_ref, the twin check: same blocks, same formulas; it proves the GLSL, the
//      std140 layout and the rasteriser, and cannot see a lighting bug.
//  (b) cpu_ref and OSMesa against the reference renderer in its unshadowed mode with the light
//      weighed by the order-N kernel: the SH renderers compute that integral exactly, so the two
//      differ by the reference's noise alone. It proves the block building (conventions, A_l,
//      truncation, light radius and radiance, map projection).
//  (c) The same against the reference in full mode with the real lights, on scenes where the SH
//      model is complete (one convex object: no cast shadows, no interreflection): within the
//      a-priori SH truncation bound derived per scene below.
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/context.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/testing/image_diff.hpp>
#include <prtlight/testing/tolerance.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
const fs::path kSceneDir = PRTLIGHT_TEST_SCENES;

// (a): measured max 1/255 on silhouettes only and a mean of 0.0002-0.0009/255; the gate keeps
// headroom: off silhouettes no channel may differ by more than 1/255, and the mean over the
// image stays under 0.01/255.
constexpr int kTwinMaxOffSilhouette = 1;
constexpr double kTwinMaxMean = 0.01;
// (b): the SH renderer minus the reference, in units of the reference's standard error per pixel
// and channel (plus float rounding, for the deterministic parts such as a directional light).
// Noise alone gives mean z^2 = 1. The summed difference over the image, divided by its summed
// standard error, is a unit Gaussian; a systematic error of 0.1 % of the radiance moves it by
// tens of units on these images.
constexpr double kMaxMeanSquaredZ = 1.25;
constexpr double kMaxTotalZ = 5.0;
// cpu_ref and llvmpipe shade in float: measured 3e-5 of the mean radiance for llvmpipe on the
// directional scene (the one without noise), 3e-6 for cpu_ref.
constexpr double kFloatRelative = 1e-4;
constexpr int kReferenceSize = 64;
constexpr int kReferenceSpp = 256;

gl::Context& osmesa() {
  static std::unique_ptr<gl::Context> ctx = gl::createContext(gl::Backend::OSMesa);
  return *ctx;
}

std::vector<bool> silhouette(const cpu_ref::GBuffer& g) {
  return silhouettePixels(g.material, g.width, g.height);
}

NoiseComparison compare(const Image& sh, const reference::Result& ref,
                        const std::vector<bool>& skip) {
  return compareWithinNoise(sh, ref.image, ref.standardError, skip,
                            kFloatRelative * ref.meanRadiance);
}

class GlReferenceScenes : public ::testing::TestWithParam<const char*> {};

} // namespace

TEST(GlTwin, OSMesaMatchesCpuRefOffSilhouettes) {
  for (const char* file :
       {"sphere_spherical.json", "sphere_directional.json", "sphere_disc.json",
        "sphere_hemisphere.json", "sphere_envmap.json", "probe.json", "bunny.json"}) {
    Scene scene = io::loadScene((kSceneDir / file).string());
    // A second probe sample, so that the blend weights 1/(d^2 + epsilon) matter (with one sample
    // they normalise to 1 whatever they are).
    if (!scene.probeSamples.empty())
      scene.probeSamples.push_back(probeSampleFromLights(scene, glm::vec3(0.6f, 0.3f, 0.2f)));
    const int size = 256;
    gl::Renderer renderer(osmesa());
    const Image gpu = renderer.render(scene, size, size);
    const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, size, size);
    const Image cpu = cpu_ref::render(scene, size, size);
    const std::vector<bool> edge = silhouette(g);
    int worst = 0;
    double sum = 0;
    for (std::size_t i = 0; i < edge.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const int d = std::abs(toDisplay8(gpu.rgb[3 * i + c]) - toDisplay8(cpu.rgb[3 * i + c]));
        sum += d;
        if (!edge[i]) worst = std::max(worst, d);
      }
    const double mean = sum / double(3 * edge.size());
    RecordProperty(std::string(file) + "_max_off_silhouette", std::to_string(worst));
    RecordProperty(std::string(file) + "_mean", std::to_string(mean));
    PRTLIGHT_EXPECT_LE(worst, kTwinMaxOffSilhouette) << file;
    PRTLIGHT_EXPECT_LE_BOUND(mean, kTwinMaxMean,
                             "the gate issue 12 sets for level (a): mean <= 0.01/255")
        << file;
  }
}

// (b) Every scene without probe samples (they are not light: the reference has nothing to
// compare them with).
TEST_P(GlReferenceScenes, ShRenderersEqualTheBandLimitedReferenceWithinNoise) {
  const Scene scene = io::loadScene((kSceneDir / GetParam()).string());
  reference::Settings settings;
  settings.mode = reference::Mode::Unshadowed;
  settings.bandLimit = scene.shOrder;
  settings.samplesPerPixel = kReferenceSpp;
  const reference::Result ref = reference::render(scene, kReferenceSize, kReferenceSize, settings);
  const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, kReferenceSize, kReferenceSize);
  std::vector<bool> background(g.material.size());
  for (std::size_t i = 0; i < background.size(); ++i) background[i] = g.material[i] < 0;
  gl::Renderer renderer(osmesa());
  const Image gpu = renderer.render(scene, kReferenceSize, kReferenceSize);
  std::vector<bool> edge = silhouette(g);
  for (std::size_t i = 0; i < edge.size(); ++i) edge[i] = edge[i] || background[i];
  for (const auto& [name, image, skip] :
       {std::tuple{"cpu_ref", cpu_ref::render(scene, kReferenceSize, kReferenceSize), background},
        std::tuple{"osmesa", gpu, edge}}) {
    const NoiseComparison s = compare(image, ref, skip);
    RecordProperty(std::string(name) + "_mean_squared_z", std::to_string(s.meanSquaredZ));
    RecordProperty(std::string(name) + "_total_z", std::to_string(s.totalZ));
    RecordProperty(std::string(name) + "_count", std::to_string(s.count));
    ASSERT_GT(s.count, 1000u) << name;
    PRTLIGHT_EXPECT_LT(s.meanSquaredZ, kMaxMeanSquaredZ) << name << " total z " << s.totalZ;
    PRTLIGHT_EXPECT_LT(std::abs(s.totalZ), kMaxTotalZ)
        << name << ": a systematic difference (mean z^2 " << s.meanSquaredZ << ")";
  }
  RecordProperty("reference_relative_noise",
                 std::to_string(ref.meanStandardError / ref.meanRadiance));
}

INSTANTIATE_TEST_SUITE_P(Scenes, GlReferenceScenes,
                         ::testing::Values("sphere_spherical.json", "sphere_directional.json",
                                           "sphere_disc.json", "sphere_hemisphere.json",
                                           "sphere_envmap.json", "sphere_envmap_rotated.json",
                                           "bunny.json"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

namespace {

// sup, L1 and L2 norms over the sphere of C - K_N, C(x) = max(0, x) the clamped cosine and K_N
// its truncation to bands l < N, as functions of x = n.w (dw = 2 pi dx).
struct KernelError {
  double sup = 0, l1 = 0, l2 = 0;
};
KernelError kernelError(int order) {
  KernelError e;
  const int steps = 200000;
  double l2 = 0;
  for (int k = 0; k < steps; ++k) {
    const double x = -1.0 + 2.0 * (k + 0.5) / steps;
    const double d = std::abs(std::max(0.0, x) - reference::bandLimitedCosine(order, x));
    e.sup = std::max(e.sup, d);
    e.l1 += 2 * kPi * d * 2.0 / steps;
    l2 += 2 * kPi * d * d * 2.0 / steps;
  }
  e.l2 = std::sqrt(l2);
  return e;
}

// The largest angle between a vertex normal and its triangle's plane normal: a polyhedral sphere
// shades with normals that see a little past the facets, where the reference's shadow rays hit
// the neighbouring facets. sin of it bounds the cosine of light lost that way.
double facetSine(const Scene& scene) {
  double worst = 0;
  for (const Mesh& m : scene.meshes)
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]),
          c(m.positions[m.indices[t + 2]]);
      const glm::dvec3 face = glm::normalize(glm::cross(b - a, c - a));
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 n = glm::normalize(glm::dvec3(m.normals[m.indices[t + k]]));
        worst = std::max(worst, glm::length(glm::cross(face, n)));
      }
    }
  return worst;
}

// An a-priori bound on |E - E_N| for every normal, from the scene's light (per channel): for a
// light L, |int L (C - K_N)| <= min(sup|L| ||C - K_N||_1, ||L||_2 ||C - K_N||_2), and for a cap or
// a directional light of total power P (radiance x solid angle, or E_perp), P sup|C - K_N|. Plus
// the facets' term, light lost within the band 0 < n.w < s (s = facetSine): P s for a cap or a
// directional light, and min(pi sup|L| s^2, ||L||_2 sqrt(2 pi s^3 / 3)) for the rest.
glm::dvec3 truncationBound(const Scene& scene) {
  const KernelError k = kernelError(scene.shOrder);
  const double s = facetSine(scene);
  glm::dvec3 bound(0.0);
  for (const auto& l : scene.sphericalLights) {
    const double d =
        glm::length(l.position - scene.camera.target) - 1.0; // nearest: the unit sphere
    const double sinTau = std::min(1.0, double(l.radius) / d);
    const double omega = 2 * kPi * (1 - std::sqrt(1 - sinTau * sinTau));
    bound += glm::dvec3(l.radiance) * omega * (k.sup + s);
  }
  using Kind = EnvironmentSource::Kind;
  for (const EnvironmentSource& src : scene.environmentSources) {
    if (src.kind == Kind::Directional) bound += src.intensity * src.color * (k.sup + s);
    if (src.kind == Kind::Disc)
      bound += src.intensity * src.color * (2 * kPi * (1 - std::cos(src.halfAngle))) * (k.sup + s);
    if (src.kind == Kind::Hemisphere)
      bound += src.intensity * glm::max(src.sky, src.ground) * (k.l1 + kPi * s * s);
    if (src.kind == Kind::LatLongMap) {
      const Image& m = *src.latLong;
      glm::dvec3 maxL(0.0), sumL2(0.0);
      for (int j = 0; j < m.height; ++j) {
        const double omega =
            2 * kPi / m.width * (std::cos(kPi * j / m.height) - std::cos(kPi * (j + 1) / m.height));
        for (int i = 0; i < m.width; ++i) {
          const glm::dvec3 v =
              src.intensity *
              glm::abs(glm::dvec3(m.pixel(i, j)[0], m.pixel(i, j)[1], m.pixel(i, j)[2]));
          maxL = glm::max(maxL, v);
          sumL2 += v * v * omega;
        }
      }
      bound += glm::min(maxL * k.l1, glm::sqrt(sumL2) * k.l2) +
               glm::min(kPi * maxL * s * s, glm::sqrt(sumL2) * std::sqrt(2 * kPi * s * s * s / 3));
    }
  }
  return bound;
}

class TruncationScenes : public ::testing::TestWithParam<const char*> {};

} // namespace

// (c) One convex sphere: in full mode the reference sees exactly what an exact irradiance would
// (no cast shadows, nothing to bounce off), so the SH renderer's error is its truncation alone,
// and must stay within the bound of truncationBound (plus the reference's noise).
TEST_P(TruncationScenes, ShRenderersStayWithinTheTruncationBoundOfTheFullReference) {
  const Scene scene = io::loadScene((kSceneDir / GetParam()).string());
  reference::Settings settings;
  settings.samplesPerPixel = kReferenceSpp;
  const reference::Result ref = reference::render(scene, kReferenceSize, kReferenceSize, settings);
  const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, kReferenceSize, kReferenceSize);
  const Image cpu = cpu_ref::render(scene, kReferenceSize, kReferenceSize);
  const glm::dvec3 bound = truncationBound(scene);
  double worstRatio = 0, worstError = 0;
  for (std::size_t i = 0; i < g.material.size(); ++i) {
    if (g.material[i] < 0) continue;
    const glm::dvec3 albedo(scene.materials[g.material[i]].albedo);
    for (int c = 0; c < 3; ++c) {
      const double allowed = albedo[c] / kPi * bound[c] + 4.0 * ref.standardError.rgb[3 * i + c];
      const double error = std::abs(cpu.rgb[3 * i + c] - ref.image.rgb[3 * i + c]);
      worstRatio = std::max(worstRatio, error / allowed);
      worstError = std::max(worstError, error);
      PRTLIGHT_EXPECT_LE(error, allowed)
          << "pixel " << i << " channel " << c << ": sh " << cpu.rgb[3 * i + c] << ", reference "
          << ref.image.rgb[3 * i + c];
      if (error > allowed) return;
    }
  }
  RecordProperty("worst_error_over_bound", std::to_string(worstRatio));
  RecordProperty("worst_error", std::to_string(worstError));
  RecordProperty("bound_red", std::to_string(bound.x));
  RecordProperty("facet_sine", std::to_string(facetSine(scene)));
}

INSTANTIATE_TEST_SUITE_P(Scenes, TruncationScenes,
                         ::testing::Values("sphere_spherical.json", "sphere_directional.json",
                                           "sphere_disc.json", "sphere_hemisphere.json",
                                           "sphere_envmap.json"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });
