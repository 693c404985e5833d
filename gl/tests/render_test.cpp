// The GL runtime against the CPU reference: image diffs (OSMesa vs cpu_ref, both vs committed
// goldens), shading of one G-buffer through both paths, std140 layout, EGL vs OSMesa.
#include "gl/internal/renderer_internals.hpp"
#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/context.hpp>
#include <prtlight/gl/program.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/gpu/blocks.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/image_diff.hpp>
#include <prtlight/testing/tolerance.hpp>
#include <prtlight/volume/volume.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <tuple>

#include <GL/osmesa.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {

// Image thresholds in 1/255 of display (sRGB 8-bit) values, from the issue: at most 0.1% of the
// pixels may differ by more than 2/255 (silhouette pixels where llvmpipe's and our coverage of
// an exactly-on-centre edge can differ), and the mean difference stays under 0.25/255.
constexpr double kPixelThreshold = 2.0;
constexpr double kMaxFractionOver = 1e-3;
constexpr double kMaxMean = 0.25;
// Shading one G-buffer: same inputs, float math on both sides; llvmpipe may contract into FMA and
// reorder, so allow a few float ulps of relative error.
constexpr float kShadingRelTol = 2e-5f;

// The reference goldens: as levels_test's level (b), mean z^2 and the total z, with llvmpipe's
// float rounding (3e-5 of the mean radiance measured) in quadrature.
constexpr double kGoldenMaxMeanSquaredZ = 1.25;
constexpr double kGoldenMaxTotalZ = 5.0;
constexpr double kGoldenFloatRelative = 1e-4;
// With 1024 spp the goldens resolve what noise hid at 256: sphere_envmap's total z is -4.2, a
// mean bias of -0.08 % of the radiance (both SH renderers alike). The SH projection's midpoint
// rule per texel against the reference's exact integral of the piecewise-constant map is the
// suspect, but its estimate, O((l h)^2) = 1.5e-4 for l <= 2 and h = pi / 512, is five times
// smaller, so the cause is not settled. A systematic difference passes when under this share of
// the radiance: 2.5x the measured bias, and 5x below the 1 % mutations of mutation-test.sh.
constexpr double kGoldenMaxRelativeBias = 2e-3;

const fs::path kSceneDir = PRTLIGHT_TEST_SCENES;
const fs::path kGoldenDir = PRTLIGHT_TEST_GOLDENS;
const fs::path kOutputDir = PRTLIGHT_TEST_OUTPUT;

// The context the render tests draw with: OSMesa, unless PRTLIGHT_TEST_GL names another backend
// (scripts/gpu-check.sh sets egl-gpu to run them on a GPU).
gl::Context& osmesa() {
  static std::unique_ptr<gl::Context> ctx = [] {
    const char* name = std::getenv("PRTLIGHT_TEST_GL");
    return gl::createContext(name && *name ? gl::parseBackend(name) : gl::Backend::OSMesa);
  }();
  return *ctx;
}

// The gate on hardware rasterisers (scripts/gpu-check.sh): GL lets them place edge samples and
// round transcendental functions (sqrt, inversesqrt, exp) differently from llvmpipe and cpu_ref,
// which follow the same rules as each other. Twice the software gate on both the share of pixels
// over the threshold and the mean, a first allowance to be replaced by the figures of the first
// GPU run (docs/benchmarks.md records them).
constexpr double kHardwareGateFactor = 2.0;
double gateFactor() {
  return osmesa().isHardware() ? kHardwareGateFactor : 1.0;
}

void writeFailureImages(const std::string& name, const Image& actual, const Image& expected) {
  fs::create_directories(kOutputDir);
  io::saveImage((kOutputDir / (name + "_actual.png")).string(), actual);
  io::saveImage((kOutputDir / (name + "_expected.png")).string(), expected);
  io::saveImage((kOutputDir / (name + "_diff.png")).string(), diffImage(actual, expected, 32.0f));
}

void expectImagesMatch(const std::string& name, const Image& actual, const Image& expected) {
  const ImageDiff d = diffImages(actual, expected, kPixelThreshold);
  ::testing::Test::RecordProperty(name + "_max", std::to_string(d.maxAbs));
  ::testing::Test::RecordProperty(name + "_mean", std::to_string(d.mean));
  ::testing::Test::RecordProperty(name + "_over", std::to_string(d.fractionOver));
  const double factor = gateFactor();
  const bool ok = d.fractionOver <= kMaxFractionOver * factor && d.mean <= kMaxMean * factor;
  if (!ok) writeFailureImages(name, actual, expected);
  PRTLIGHT_EXPECT_LE_BOUND(d.fractionOver, kMaxFractionOver * factor,
                           "silhouette pixels, where rasterisers may differ: at most 0.1 %")
      << name << ": max " << d.maxAbs << "/255, images in " << kOutputDir;
  PRTLIGHT_EXPECT_LE_BOUND(d.mean, kMaxMean * factor, prtlight::test::bounds::kFloatRounding)
      << name << ": images in " << kOutputDir;
}

struct SceneCase {
  const char* file;
  int size;
};

class RenderScenes : public ::testing::TestWithParam<SceneCase> {};

} // namespace

// The goldens come from the reference renderer (scripts/approve-goldens.sh: unshadowed, the light
// weighed by the scene's SH order, 1024 spp, float EXR with per-pixel standard errors), never from
// the code under test; both SH renderers must agree with them within that noise. probe.json has
// no golden (probe samples are not light): it gets the twin check only.
TEST_P(RenderScenes, OSMesaMatchesCpuRefAndBothMatchTheReferenceGolden) {
  const SceneCase c = GetParam();
  const Scene scene = io::loadScene((kSceneDir / c.file).string());
  gl::Renderer renderer(osmesa());
  const Image gpu = renderer.render(scene, c.size, c.size);
  const Image cpu = cpu_ref::render(scene, c.size, c.size);
  const std::string name = fs::path(c.file).stem().string();
  expectImagesMatch(name + "_osmesa_vs_cpu_ref", gpu, cpu);
  if (name == "probe") return;
  const fs::path golden = kGoldenDir / (name + ".exr"), error = kGoldenDir / (name + "_error.exr");
  ASSERT_TRUE(fs::exists(golden) && fs::exists(error))
      << golden << " is missing: run scripts/approve-goldens.sh";
  const Image reference = io::loadImage(golden.string()),
              standardError = io::loadImage(error.string());
  const int size = reference.width;
  const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, size, size);
  std::vector<bool> background(g.material.size()), edge = silhouettePixels(g.material, size, size);
  double mean = 0;
  std::size_t covered = 0;
  for (std::size_t i = 0; i < background.size(); ++i) {
    background[i] = g.material[i] < 0;
    edge[i] = edge[i] || background[i];
    if (!background[i])
      mean += reference.rgb[3 * i] + reference.rgb[3 * i + 1] + reference.rgb[3 * i + 2], ++covered;
  }
  mean /= double(3 * std::max<std::size_t>(covered, 1));
  const Image cpuSmall = cpu_ref::render(scene, size, size),
              gpuSmall = renderer.render(scene, size, size);
  for (const auto& [who, image, skip] :
       {std::tuple{"cpu_ref", cpuSmall, background}, std::tuple{"osmesa", gpuSmall, edge}}) {
    const NoiseComparison n =
        compareWithinNoise(image, reference, standardError, skip, kGoldenFloatRelative * mean);
    RecordProperty(name + "_" + who + "_mean_squared_z", std::to_string(n.meanSquaredZ));
    RecordProperty(name + "_" + who + "_total_z", std::to_string(n.totalZ));
    EXPECT_GT(n.count, 1000u) << who;
    PRTLIGHT_EXPECT_LT(n.meanSquaredZ, kGoldenMaxMeanSquaredZ)
        << name << " " << who << " total z " << n.totalZ;
    RecordProperty(name + "_" + who + "_relative_bias", std::to_string(n.relativeBias));
    EXPECT_TRUE(std::abs(n.totalZ) < kGoldenMaxTotalZ ||
                std::abs(n.relativeBias) < kGoldenMaxRelativeBias)
        << name << " " << who << ": total z " << n.totalZ << ", relative bias " << n.relativeBias;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, RenderScenes,
    ::testing::Values(SceneCase{"sphere_spherical.json", 256},
                      SceneCase{"sphere_directional.json", 256}, SceneCase{"sphere_disc.json", 256},
                      SceneCase{"sphere_hemisphere.json", 256},
                      SceneCase{"sphere_envmap.json", 256}, SceneCase{"probe.json", 256},
                      SceneCase{"bunny.json", 512}),
    [](const auto& info) { return fs::path(info.param.file).stem().string(); });

namespace {
// One 128x128 G-buffer of `scene` (cpu_ref's rasterizer) shaded by the GLSL under OSMesa and by
// cpu_ref: the worst relative difference (floor 1e-3) and cpu_ref's brightest value.
struct BothWays {
  float worst = 0.0f, brightest = 0.0f;
};
BothWays shadeOneGBufferBothWays(const Scene& scene) {
  const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, 128, 128);
  std::vector<glm::vec3> albedo(g.material.size());
  for (std::size_t i = 0; i < albedo.size(); ++i)
    albedo[i] = g.material[i] < 0 ? glm::vec3(-1.0f) : scene.materials[g.material[i]].albedo;
  gl::Renderer renderer(osmesa());
  const Image gpu = renderer.shadeGBuffer(scene, 128, 128, g.position, g.normal, albedo);
  const Image cpu = cpu_ref::shade(scene, makeShadingBlocks(scene), g);
  BothWays both;
  for (std::size_t i = 0; i < cpu.rgb.size(); ++i) {
    const float ref = cpu.rgb[i];
    both.worst = std::max(both.worst, std::abs(gpu.rgb[i] - ref) / std::max(std::abs(ref), 1e-3f));
    both.brightest = std::max(both.brightest, ref);
  }
  return both;
}
} // namespace

TEST(GlShading, OneGBufferThroughBothPaths) {
  Scene scene = io::loadScene((kSceneDir / "bunny.json").string());
  scene.probeSamples.push_back(probeSampleFromLights(scene, glm::vec3(0.2f, 0.1f, 0.3f)));
  for (int order = 2; order <= 5; ++order) {
    scene.shOrder = order;
    scene.environment = withOrder(scene.environment, order);
    scene.probeSamples = {probeSampleFromLights(scene, glm::vec3(0.2f, 0.1f, 0.3f))};
    PRTLIGHT_EXPECT_LT(shadeOneGBufferBothWays(scene).worst, kShadingRelTol) << "order " << order;
  }
}

// The sun per pixel: a spherical light 4.65 mrad across (1 - cos tau = 1.1e-5, which cos tau in
// float carries to 0.5 % only), alone, through the GLSL and the C++ twin. The twin is held to the
// double SH by ShadingGroundTruth.SmallSphericalLightsKeepTheirRelativePrecision.
TEST(GlShading, SmallSphericalLightThroughBothPaths) {
  Scene scene = io::loadScene((kSceneDir / "bunny.json").string());
  scene.environment = ShRgb{};
  scene.probeSamples.clear();
  const float tau = 4.65e-3f, distance = 50.0f;
  const float sinSq = std::sin(tau) * std::sin(tau);
  scene.sphericalLights = {{glm::vec3(distance * glm::normalize(glm::vec3(0.3f, 0.8f, 0.5f))),
                            distance * std::sin(tau),
                            glm::vec3(1.0f / (std::numbers::pi_v<float> * sinSq))}}; // E ~ n.d
  for (int order = 2; order <= 5; ++order) {
    scene.shOrder = order;
    const BothWays both = shadeOneGBufferBothWays(scene);
    EXPECT_GT(both.brightest, 0.1f) << "order " << order; // the sun does light the bunny
    // 1e-4, not kShadingRelTol: with no environment, pixels near the terminator sum bands of the
    // brightest pixel's size to about the 1e-3 floor (2.05e-5 measured at orders 3 and 4; the
    // P_{l-1} - P_{l+1} form in the GLSL gave 0.23-0.27).
    PRTLIGHT_EXPECT_LT(both.worst, 1e-4f) << "order " << order;
  }
}

TEST(GlLayout, Std140OffsetsMatchTheLinkedProgram) {
  gl::Renderer renderer(osmesa());
  struct Member {
    const char* name;
    std::size_t offset;
  };
  const std::size_t sample = sizeof(Std140ProbeSample), light = sizeof(Std140SphericalLight);
  const Member members[] = {
      {"SphericalLights.count", offsetof(SphericalLightsBlock, count)},
      {"SphericalLights.lights[0].positionRadius", offsetof(SphericalLightsBlock, lights)},
      {"SphericalLights.lights[0].radiance",
       offsetof(SphericalLightsBlock, lights) + offsetof(Std140SphericalLight, radiance)},
      {"SphericalLights.lights[15].radiance", offsetof(SphericalLightsBlock, lights) + 15 * light +
                                                  offsetof(Std140SphericalLight, radiance)},
      {"EnvironmentSh.irradiance[0]", offsetof(EnvironmentShBlock, irradiance)},
      {"ProbeSamples.count", offsetof(ProbeSamplesBlock, count)},
      {"ProbeSamples.samples[0].position", offsetof(ProbeSamplesBlock, samples)},
      {"ProbeSamples.samples[0].coeffs[0]",
       offsetof(ProbeSamplesBlock, samples) + offsetof(Std140ProbeSample, coeffs)},
      {"ProbeSamples.samples[0].gradX[0]",
       offsetof(ProbeSamplesBlock, samples) + offsetof(Std140ProbeSample, gradX)},
      {"ProbeSamples.samples[0].gradY[0]",
       offsetof(ProbeSamplesBlock, samples) + offsetof(Std140ProbeSample, gradY)},
      {"ProbeSamples.samples[7].gradZ[0]",
       offsetof(ProbeSamplesBlock, samples) + 7 * sample + offsetof(Std140ProbeSample, gradZ)},
  };
  std::vector<std::string> names;
  for (const Member& m : members) names.push_back(m.name);
  for (int order = 2; order <= 5; ++order) {
    const std::vector<int> offsets = gl::RendererInternals::uniformOffsets(renderer, order, names);
    for (std::size_t i = 0; i < names.size(); ++i)
      EXPECT_EQ(offsets[i], int(members[i].offset)) << names[i] << " at order " << order;
  }
}

// The render tests' context (OSMesa, or what PRTLIGHT_TEST_GL names): created, and named in the
// output, which scripts/gpu-check.sh reads to tell which device ran the tests.
TEST(GlContexts, TestContextDescribesItself) {
  const gl::Context& c = osmesa();
  std::printf("test context: %s (%s)\n", c.description().c_str(),
              c.isHardware() ? "hardware" : "software");
  EXPECT_FALSE(c.description().empty());
}

TEST(GlContexts, EglMatchesOSMesaBitForBit) {
  std::unique_ptr<gl::Context> egl;
  try {
    egl = gl::createContext(gl::Backend::Egl);
  } catch (const Error& e) {
    GTEST_SKIP() << "no EGL context here: " << e.what();
  }
  if (egl->isHardware())
    GTEST_SKIP() << "EGL runs on a GPU (" << egl->description() << "): not bit-comparable";
  const Scene scene = io::loadScene((kSceneDir / "sphere_envmap.json").string());
  Image a, b;
  {
    gl::Renderer r(*egl);
    a = r.render(scene, 128, 128);
  }
  {
    gl::Renderer r(osmesa());
    b = r.render(scene, 128, 128);
  }
  EXPECT_EQ(a.rgb, b.rgb) << egl->description() << " vs " << osmesa().description();
}

TEST(GlContexts, GpuBackendSkipsWithoutGpu) {
  std::unique_ptr<gl::Context> gpu;
  try {
    gpu = gl::createContext(gl::Backend::EglGpu);
  } catch (const Error& e) {
    GTEST_SKIP() << "no GPU: " << e.what();
  }
  const Scene scene = io::loadScene((kSceneDir / "sphere_envmap.json").string());
  gl::Renderer r(*gpu);
  expectImagesMatch("sphere_envmap_gpu_vs_cpu_ref", r.render(scene, 256, 256),
                    cpu_ref::render(scene, 256, 256));
}

TEST(GlContexts, BadBackendNamesAndShaderNames) {
  EXPECT_THROW(gl::parseBackend("vulkan"), Error);
  EXPECT_THROW(gl::shaderSource("missing.glsl", {}), Error);
  const std::string src = gl::shaderSource("spherical_light.glsl", {{"PRT_SH_ORDER", "4"}});
  EXPECT_NE(src.find("#define PRT_SH_ORDER 4"), std::string::npos);
  EXPECT_EQ(src.find("#include"), std::string::npos);
}

TEST(GlContexts, EnvironmentVariableChoosesTheBackend) {
  ::setenv("PRTLIGHT_GL", "osmesa", 1);
  const auto ctx = gl::createContext(gl::Backend::Auto);
  ::unsetenv("PRTLIGHT_GL");
  EXPECT_EQ(ctx->description().rfind("osmesa", 0), 0u) << ctx->description();
}

TEST(GlContexts, HostContextRendersLikeOurOwn) {
  // The plugin case: the "host" made an OSMesa context current; prtlight only loads entry points.
  const Scene scene = io::loadScene((kSceneDir / "sphere_disc.json").string());
  osmesa().makeCurrent();
  const auto host = gl::useHostContext(reinterpret_cast<gl::ProcAddressFn>(OSMesaGetProcAddress));
  gl::Renderer viaHost(*host);
  const Image a = viaHost.render(scene, 64, 64);
  gl::Renderer own(osmesa());
  EXPECT_EQ(a.rgb, own.render(scene, 64, 64).rgb);
}

TEST(GlRenderer, Rgba8TargetQuantisesTheFloatImage) {
  const Scene scene = io::loadScene((kSceneDir / "sphere_hemisphere.json").string());
  gl::Renderer r(osmesa());
  const Image f = r.render(scene, 64, 64);
  r.setTargetFormat(gl::TargetFormat::Rgba8);
  const Image b = r.renderFrame(64, 64);
  for (std::size_t i = 0; i < f.rgb.size(); ++i) {
    const float expected = std::round(std::clamp(f.rgb[i], 0.0f, 1.0f) * 255.0f) / 255.0f;
    PRTLIGHT_ASSERT_NEAR_BOUND(b.rgb[i], expected, 1.0f / 255.0f + 1e-6f,
                               "RGBA8 quantisation: one step of 1/255")
        << i; // GL may round either way at .5
  }
}

// cpu_ref's tiles run in parallel (oneTBB); a frame must not depend on how they were scheduled.
// Also the cpu_ref case of the ThreadSanitizer pass (scripts/test-tsan.sh).
TEST(CpuRef, FrameIsIndependentOfTheThreadCount) {
  const Scene scene = io::loadScene((kSceneDir / "bunny.json").string());
  const Image parallel = cpu_ref::render(scene, 160, 120);
  Image serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = cpu_ref::render(scene, 160, 120);
  }
  ASSERT_EQ(parallel.rgb.size(), serial.rgb.size());
  EXPECT_EQ(std::memcmp(parallel.rgb.data(), serial.rgb.data(), serial.rgb.size() * 4), 0);
  double sum = 0;
  for (float v : parallel.rgb) sum += v;
  EXPECT_GT(sum, 0.0); // not a blank frame
}

// Precomputed per-vertex exit radiance (relit colours from transfer vectors) goes through both
// paths the same way, on top of the per-pixel lighting; a mesh without it gets none.
TEST(GlRenderer, VertexRadianceMatchesCpuRef) {
  Scene scene = io::loadScene((kSceneDir / "bunny.json").string());
  Mesh& m = scene.meshes[0];
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    m.vertexRadiance.push_back(0.25f * (glm::normalize(m.normals[v]) + 1.0f));
  scene.materials[m.material].emission = glm::vec3(0.05f, 0.02f, 0.0f); // and an emissive material
  gl::Renderer renderer(osmesa());
  const Image gpu = renderer.render(scene, 256, 256);
  const Image cpu = cpu_ref::render(scene, 256, 256);
  expectImagesMatch("vertex_radiance_osmesa_vs_cpu_ref", gpu, cpu);
  Scene plain = io::loadScene((kSceneDir / "bunny.json").string());
  const Image without = cpu_ref::render(plain, 256, 256);
  const ImageDiff d = diffImages(cpu, without, 2.0);
  EXPECT_GT(d.mean, 5.0) << "the vertex radiance did not show";
  m.vertexRadiance.pop_back();
  EXPECT_THROW(renderer.setScene(scene), Error);
}

// Vertex radiance per unit albedo (Mesh::vertexRadiancePerAlbedo) is multiplied by the albedo
// where it is shaded, texels included: a constant c at every vertex draws what a uniform sky of
// radiance c draws (E = pi c, so albedo / pi E = albedo c), on the Blender-made textured room, in
// cpu_ref and GL alike.
TEST(GlRenderer, VertexRadiancePerAlbedoKeepsTheTexture) {
  Scene scene = io::loadScene((kSceneDir / "textured_room.json").string());
  scene.sphericalLights.clear();
  scene.environmentSources.clear();
  scene.environmentDetail = ShRgb();
  for (Material& m : scene.materials) {
    m.emission = glm::vec3(0.0f);
    m.emissionTexture = nullptr;
  }
  const glm::dvec3 c(0.3, 0.2, 0.1);
  Scene sky = scene;
  sky.environment = ShRgb(scene.shOrder);
  sky.environment.coeffs[0] = c * std::sqrt(4.0 * std::numbers::pi); // y_00 = 1 / sqrt(4 pi)
  Scene relit = scene;
  relit.environment = ShRgb(scene.shOrder);
  for (Mesh& m : relit.meshes) {
    m.vertexRadiance.assign(m.positions.size(), glm::vec3(c));
    m.vertexRadiancePerAlbedo = true;
  }
  const Image bySky = cpu_ref::render(sky, 160, 120), cpu = cpu_ref::render(relit, 160, 120);
  expectImagesMatch("vertex_radiance_per_albedo_vs_uniform_sky", cpu, bySky);
  gl::Renderer renderer(osmesa());
  expectImagesMatch("vertex_radiance_per_albedo_osmesa_vs_cpu_ref",
                    renderer.render(relit, 160, 120), cpu);
  // setVertexRadiance takes the flag too: off, the radiance is drawn as it is (no texels).
  renderer.setScene(relit);
  for (std::size_t i = 0; i < relit.meshes.size(); ++i)
    renderer.setVertexRadiance(i, relit.meshes[i].vertexRadiance, false);
  const ImageDiff d = diffImages(renderer.renderFrame(160, 120), cpu, 2.0);
  EXPECT_GT(d.fractionOver, 0.5) << "the flag did not change the picture";
}

// The per-pixel volume lookup: OSMesa samples the packed 3D texture with hardware trilinear
// filtering, cpu_ref runs the mirror (volume_texture.hpp); one probe is invalid (filled).
TEST(GlRenderer, VolumeLookupThroughA3DTextureMatchesCpuRef) {
  Scene scene;
  scene.shOrder = 3;
  scene.meshes = {makeSphere(glm::vec3(0.0f), 1.0f, 64)};
  scene.camera.position = {0.5f, 0.8f, 3.5f};
  VolumeGrid g;
  g.boundsMin = glm::dvec3(-1.5);
  g.boundsMax = glm::dvec3(1.5);
  g.dims = {5, 4, 6};
  g.order = 3;
  auto volume = std::make_shared<RadianceVolume>(g, true);
  const glm::dvec3 light(1.6, 1.3, 1.1);
  for (std::size_t p = 0; p < g.probeCount(); ++p) {
    ShRgb l = sphereLight(3, light, 0.3, g.probePosition(p), glm::dvec3(20.0, 12.0, 6.0));
    l += hemisphereLight(3, {0, 1, 0}, {0.2, 0.3, 0.5}, {0.1, 0.05, 0.0});
    volume->setProbe(p, l);
  }
  gradientsFromNeighbours(*volume);
  volume->valid[g.index(2, 2, 3)] = 0;
  scene.lightingVolume = volume;
  gl::Renderer renderer(osmesa());
  const Image gpu = renderer.render(scene, 256, 256);
  const Image cpu = cpu_ref::render(scene, 256, 256);
  expectImagesMatch("volume_lookup_osmesa_vs_cpu_ref", gpu, cpu);
  double sum = 0;
  for (float v : cpu.rgb) sum += v;
  EXPECT_GT(sum / double(cpu.rgb.size()), 0.02) << "the volume did not light the sphere";
  scene.lightingVolume = std::make_shared<RadianceVolume>(g, false);
  EXPECT_THROW(renderer.setScene(scene), Error);
}

// A black sphere hides part of a spherical light from p: the GL capture's emissive light sphere
// is partly covered in the faces, the bake subtracts its blocked cap directions. The light's
// contribution must follow the occlusion in both (and not the unoccluded closed form). The GL
// capture resolves the occlusion to its texels: the light covers about 4 x 4 texels at face 32
// (measured 95 % off in DC), 64 x 64 at face 128 (measured 2.0 %, asserted within 3x).
TEST(GlCapture, PartlyHiddenLightFollowsTheOcclusion) {
  Scene scene;
  scene.shOrder = 3;
  scene.materials = {Material{"black", glm::vec3(0.0f)}};
  const glm::vec3 p(0.0f), light(0.0f, 2.0f, 0.0f);
  scene.meshes = {makeSphere({0.06f, 1.0f, 0.0f}, 0.1f, 96, 0)};
  scene.sphericalLights = {{light, 0.2f, glm::vec3(50.0f), true}};
  gl::Renderer renderer(osmesa());
  const bake::RayScene rays(scene);
  bake::BakeSettings settings;
  settings.raysPerTexel = 0;
  settings.lightSamples = 4096;
  const ShRgb cpu = bake::incidentRadiance(rays, scene, glm::dvec3(p), 3, settings).radiance;
  const ShRgb open = sphereLight(3, glm::dvec3(light), 0.2, glm::dvec3(p), glm::dvec3(50.0));
  double rel = 0;
  for (int faceSize : {32, 128}) {
    const ShRgb gpu = gl::captureRadiance(renderer, scene, p, 3, faceSize);
    rel = std::abs(gpu.coeffs[0].x - cpu.coeffs[0].x) / cpu.coeffs[0].x;
    RecordProperty("face" + std::to_string(faceSize) + "_dc_rel", std::to_string(rel));
  }
  PRTLIGHT_EXPECT_LT(rel, 0.06);
  PRTLIGHT_EXPECT_LT(cpu.coeffs[0].x,
                     0.5 * open.coeffs[0].x); // the occluder hides most of the light
}

// The two capture paths of the bake: GL (six faces rendered at p, projected with the texel solid
// angles, lights drawn as emissive spheres) against Embree ray casting through the same texel
// centres, at 0 bounces (surfaces black or emissive: GL lights surfaces unshadowed, the bake with
// visibility). The light hides the sky behind it in both. Tolerance: 0.1 % relative L2 over the
// coefficients (measured 0.0005 %: the same texel centres, float shading on both sides).
TEST(GlCapture, AgreesWithTheEmbreeBake) {
  Scene scene;
  scene.shOrder = 3;
  scene.materials = {Material{"a", glm::vec3(0.0f), glm::vec3(0.8f, 0.6f, 0.4f)},
                     Material{"b", glm::vec3(0.0f)}};
  scene.meshes = {makeSphere({0.0f, 0.0f, 1.5f}, 0.6f, 96, 0),
                  makeSphere({-1.2f, 0.4f, -0.6f}, 0.4f, 96, 1)};
  scene.environment = hemisphereLight(3, {0, 1, 0}, {0.3, 0.4, 0.6}, {0.2, 0.15, 0.1});
  scene.sphericalLights = {
      {glm::vec3(1.5f, 1.2f, 0.2f), 0.15f, glm::vec3(20.0f, 18.0f, 14.0f), true}};
  const glm::vec3 p(0.1f, -0.1f, 0.0f);
  gl::Renderer renderer(osmesa());
  const ShRgb gpu = gl::captureRadiance(renderer, scene, p, 3, 32);
  const bake::RayScene rays(scene);
  bake::BakeSettings settings;
  settings.faceSize = 32;
  settings.raysPerTexel = 0; // texel centres, as rasterised
  const ShRgb cpu = bake::incidentRadiance(rays, scene, glm::dvec3(p), 3, settings).radiance;
  double num = 0, den = 0;
  for (int i = 0; i < 9; ++i) {
    const glm::dvec3 d = gpu.coeffs[i] - cpu.coeffs[i];
    num += glm::dot(d, d);
    den += glm::dot(cpu.coeffs[i], cpu.coeffs[i]);
  }
  const double rel = std::sqrt(num / den);
  RecordProperty("gl_vs_embree_rel_l2", std::to_string(rel));
  PRTLIGHT_EXPECT_LT(rel, 1.5e-5);
  // The compute-shader projection against the CPU projection of the same six faces.
  renderer.setScene(gl::captureScene(scene));
  const ShRgb onGpu = renderer.captureProjected(p, 32, 3);
  const ShRgb onCpu = projectCubeMap(renderer.captureCube(p, 32), 3);
  double pn = 0, pd = 0;
  for (int i = 0; i < 9; ++i) {
    pn += glm::dot(onGpu.coeffs[i] - onCpu.coeffs[i], onGpu.coeffs[i] - onCpu.coeffs[i]);
    pd += glm::dot(onCpu.coeffs[i], onCpu.coeffs[i]);
  }
  RecordProperty("gpu_vs_cpu_projection_rel_l2", std::to_string(std::sqrt(pn / pd)));
  PRTLIGHT_EXPECT_LT(std::sqrt(pn / pd), 1e-5);
  EXPECT_THROW(renderer.captureProjected(p, 32, 6), Error);
  // The surfaces matter: without them the two differ by much more than the tolerance.
  Scene empty = scene;
  empty.meshes.clear();
  const ShRgb sky = gl::captureRadiance(renderer, empty, p, 3, 32);
  double off = 0;
  for (int i = 0; i < 9; ++i)
    off += glm::dot(sky.coeffs[i] - cpu.coeffs[i], sky.coeffs[i] - cpu.coeffs[i]);
  EXPECT_GT(std::sqrt(off / den), 0.05);
}

// What the GL capture's unshadowed surfaces cost (GL has no shadow rays; bounce light with
// visibility is the Embree bake's): the scene of BakeTransport.ShadowedBounceUnderARoof, a probe
// under a black roof over a floor that runs out from under it, a constant sky. Under the roof the
// floor sees little sky, but the capture lights it with all of it. Measured: the probe's downward
// irradiance 5.8x the shadowed bake's (which is within 0.81 % of the reference); its upward one
// 0.76x (the roof is black, so the difference is the order-3 truncation: a floor that is bright
// below the probe rather than towards the horizon pulls the upward value down). docs/volume.md.
TEST(GlCapture, SurfacesAreLitUnshadowed) {
  Scene scene;
  scene.shOrder = 3;
  ShRgb sky(1);
  sky.coeffs[0] = glm::dvec3(2.0 * std::sqrt(std::numbers::pi)); // radiance 1
  scene.environment = sky;
  scene.materials = {Material{"floor", glm::vec3(0.8f)}, Material{"black", glm::vec3(0.0f)}};
  scene.meshes = {prtlight::testing::box({-6.0f, -0.05f, -6.0f}, {6.0f, 0.0f, 6.0f}, false),
                  prtlight::testing::box({-6.0f, 1.0f, -6.0f}, {0.0f, 1.05f, 6.0f}, false)};
  scene.meshes[1].material = 1;
  const glm::dvec3 p(-1.5, 0.5, 0.0);
  gl::Renderer renderer(osmesa());
  const ShRgb gpu = gl::captureRadiance(renderer, scene, glm::vec3(p), 3, 32);
  const bake::RayScene rays(scene);
  bake::BakeSettings settings;
  settings.bounces = 1;
  const ShRgb shadowed = bake::incidentRadiance(rays, scene, p, 3, settings).radiance;
  const double down = evalIrradiance(gpu, {0, -1, 0}).x / evalIrradiance(shadowed, {0, -1, 0}).x;
  const double up = evalIrradiance(gpu, {0, 1, 0}).x / evalIrradiance(shadowed, {0, 1, 0}).x;
  RecordProperty("downward_ratio_to_shadowed", std::to_string(down));
  RecordProperty("upward_ratio_to_shadowed", std::to_string(up));
  EXPECT_GT(down, 2.0);
}
