// The host path: Renderer::draw into a framebuffer the test owns (as a host application's window
// or FBO), gl::Lighting's uploads of only what changed, and its binding points in a program.
// GL calls here go through glad, as the library's do.
#include <prtlight/core/error.hpp>
#include <prtlight/gl/context.hpp>
#include <prtlight/gl/lighting.hpp>
#include <prtlight/gl/program.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/gpu/volume_texture.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glad/gl.h>
#include <gtest/gtest.h>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {

const fs::path kSceneDir = PRTLIGHT_TEST_SCENES;

gl::Context& context() {
  static std::unique_ptr<gl::Context> ctx = gl::createContext(gl::Backend::OSMesa);
  return *ctx;
}

// A host's own framebuffer: RGBA32F colour and 24-bit depth.
struct HostFramebuffer {
  GLuint fbo = 0, color = 0, depth = 0;
  HostFramebuffer(int w, int h) {
    glCreateTextures(GL_TEXTURE_2D, 1, &color);
    glTextureStorage2D(color, 1, GL_RGBA32F, w, h);
    glCreateRenderbuffers(1, &depth);
    glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT24, w, h);
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, color, 0);
    glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  }
  ~HostFramebuffer() {
    glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(1, &color);
    glDeleteRenderbuffers(1, &depth);
  }
};

// The bytes the buffer bound at a uniform binding point holds.
template <class Block> Block boundBlock(unsigned point) {
  GLint buffer = 0;
  glGetIntegeri_v(GL_UNIFORM_BUFFER_BINDING, point, &buffer);
  Block b{};
  if (buffer) glGetNamedBufferSubData(GLuint(buffer), 0, sizeof(Block), &b);
  return b;
}

template <class Block> bool sameBytes(const Block& a, const Block& b) {
  return std::memcmp(&a, &b, sizeof(Block)) == 0;
}

} // namespace

TEST(GlHostPath, DrawIntoTheHostsFramebufferIsWhatRenderFrameReadsBack) {
  const Scene scene = io::loadScene((kSceneDir / "probe.json").string());
  gl::Renderer renderer(context());
  renderer.setScene(scene);
  const int w = 96, h = 72;
  const Image offscreen = renderer.renderFrame(w, h);
  const std::vector<std::uint8_t> offscreenCoverage = renderer.coverage();
  context().makeCurrent();
  HostFramebuffer host(w, h);
  ASSERT_EQ(glCheckNamedFramebufferStatus(host.fbo, GL_FRAMEBUFFER),
            GLenum(GL_FRAMEBUFFER_COMPLETE));
  renderer.draw({host.fbo, w, h});
  const Image drawn = renderer.readPixels(host.fbo, w, h);
  EXPECT_EQ(drawn.rgb, offscreen.rgb);
  EXPECT_EQ(renderer.coverage(), offscreenCoverage);
  std::size_t covered = 0;
  for (auto c : offscreenCoverage) covered += c;
  EXPECT_GT(covered, std::size_t(w * h / 20)) << "the scene should cover part of the frame";
  EXPECT_LT(covered, std::size_t(w * h)) << "and leave background";
  // The frame after: nothing changed, so the lighting sends nothing.
  const gl::Lighting::Upload again = renderer.lighting().update(scene);
  EXPECT_EQ(again.bytes, 0u);
  EXPECT_FALSE(again.sphericalLights || again.environment || again.probeSamples || again.volume);
  EXPECT_THROW(renderer.draw({host.fbo, 0, h}), Error);
}

// A frame loop whose geometry stays: setLighting moves the lights, turns the camera and changes
// materials without re-uploading meshes, and the frame is the one a fresh setScene draws.
TEST(GlHostPath, SetLightingKeepsTheMeshesAndDrawsWhatSetSceneDraws) {
  const Scene scene = io::loadScene((kSceneDir / "probe.json").string());
  ASSERT_FALSE(scene.sphericalLights.empty());
  gl::Renderer renderer(context());
  EXPECT_THROW(renderer.setLighting(scene), Error); // before setScene
  renderer.setScene(scene);
  Scene moved = scene;
  moved.sphericalLights[0].position += glm::vec3(0.3f, -0.2f, 0.1f);
  moved.sphericalLights[0].radiance *= 2.0f;
  moved.camera.position += glm::vec3(0.2f, 0.0f, 0.0f);
  moved.materials[0].albedo *= 0.5f;
  renderer.setLighting(moved);
  const Image kept = renderer.renderFrame(64, 48);
  gl::Renderer fresh(context());
  const Image reference = fresh.render(moved, 64, 48);
  EXPECT_EQ(kept.rgb, reference.rgb);
  EXPECT_NE(kept.rgb, renderer.render(scene, 64, 48).rgb); // the change is visible
  Scene other = scene;
  other.meshes.push_back(makeSphere({0, 0, 0}, 0.1f, 8));
  EXPECT_THROW(renderer.setLighting(other), Error);
  other = scene;
  other.shOrder = 9;
  EXPECT_THROW(renderer.setLighting(other), Error);
}

// Relit per-vertex transfer, frame by frame: setVertexRadiance replaces one mesh's exit radiance
// with one buffer write, and the frame is the one a fresh setScene of that radiance draws; empty
// takes it away again. Bad calls throw and leave the renderer drawing what it drew.
TEST(GlHostPath, SetVertexRadianceDrawsWhatSetSceneDrawsWithThatRadiance) {
  const Scene scene = io::loadScene((kSceneDir / "probe.json").string());
  ASSERT_FALSE(scene.meshes.empty());
  const std::size_t n = scene.meshes[0].positions.size();
  std::vector<glm::vec3> radiance(n);
  for (std::size_t v = 0; v < n; ++v) // varies over the mesh, so a shifted or dropped value shows
    radiance[v] = glm::vec3(0.2f + 0.6f * float(v % 7) / 6.0f, 0.1f * float(v % 3), 0.5f);
  Scene lit = scene;
  lit.meshes[0].vertexRadiance = radiance;
  gl::Renderer fresh(context());
  const Image withRadiance = fresh.render(lit, 64, 48);
  const Image plain = fresh.render(scene, 64, 48);
  ASSERT_NE(withRadiance.rgb, plain.rgb);

  gl::Renderer renderer(context());
  EXPECT_THROW(renderer.setVertexRadiance(0, radiance), Error); // before setScene
  renderer.setScene(scene);
  renderer.setVertexRadiance(0, radiance);
  EXPECT_EQ(renderer.renderFrame(64, 48).rgb, withRadiance.rgb);
  // A second write of other values replaces the first.
  std::vector<glm::vec3> doubled = radiance;
  for (auto& c : doubled) c *= 2.0f;
  renderer.setVertexRadiance(0, doubled);
  lit.meshes[0].vertexRadiance = doubled;
  EXPECT_EQ(renderer.renderFrame(64, 48).rgb, fresh.render(lit, 64, 48).rgb);
  renderer.setVertexRadiance(0, {});
  EXPECT_EQ(renderer.renderFrame(64, 48).rgb, plain.rgb);
  // From a mesh uploaded with radiance, back to none.
  renderer.setScene(lit);
  renderer.setVertexRadiance(0, {});
  EXPECT_EQ(renderer.renderFrame(64, 48).rgb, plain.rgb);

  renderer.setVertexRadiance(0, radiance);
  EXPECT_THROW(renderer.setVertexRadiance(scene.meshes.size(), radiance), Error);
  EXPECT_THROW(renderer.setVertexRadiance(0, std::vector<glm::vec3>(n - 1)), Error);
  std::vector<glm::vec3> bad = radiance;
  bad[n / 2].y = std::nanf("");
  EXPECT_THROW(renderer.setVertexRadiance(0, bad), Error);
  EXPECT_EQ(renderer.renderFrame(64, 48).rgb, withRadiance.rgb); // the failed calls changed nothing
}

TEST(GlHostPath, LightingUploadsOnlyWhatChanged) {
  Scene scene = io::loadScene((kSceneDir / "probe.json").string());
  ASSERT_FALSE(scene.sphericalLights.empty());
  scene.sphericalLights[0].shadeDirect = true; // in the lights block, not only in the probes
  gl::Lighting lighting(context());
  const gl::Lighting::Upload first = lighting.update(scene);
  EXPECT_TRUE(first.sphericalLights && first.environment && first.probeSamples);
  EXPECT_EQ(first.bytes,
            sizeof(SphericalLightsBlock) + sizeof(EnvironmentShBlock) + sizeof(ProbeSamplesBlock));
  EXPECT_EQ(lighting.update(scene).bytes, 0u);

  scene.sphericalLights[0].radiance *= 2.0f; // a light changes colour: its block alone is sent
  const gl::Lighting::Upload lights = lighting.update(scene);
  EXPECT_TRUE(lights.sphericalLights);
  EXPECT_FALSE(lights.environment || lights.probeSamples || lights.volume);
  EXPECT_EQ(lights.bytes, sizeof(SphericalLightsBlock));
  lighting.bindBuffers();
  const ShadingBlocks expected = makeShadingBlocks(scene);
  EXPECT_TRUE(sameBytes(boundBlock<SphericalLightsBlock>(0), expected.lights));
  EXPECT_TRUE(sameBytes(boundBlock<EnvironmentShBlock>(1), expected.environment));
  EXPECT_TRUE(sameBytes(boundBlock<ProbeSamplesBlock>(2), expected.probes));

  // A bad scene throws and sends nothing: the GPU keeps the last good blocks.
  Scene bad = scene;
  bad.probeSamples.resize(kMaxProbeSamples + 1, scene.probeSamples.front());
  EXPECT_THROW(lighting.update(bad), Error);
  EXPECT_EQ(lighting.update(scene).bytes, 0u);
}

TEST(GlHostPath, BindPointsTheProgramsBlocksAtTheChosenBindings) {
  gl::Lighting::Bindings bindings;
  bindings.sphericalLights = 5, bindings.environment = 6, bindings.probeSamples = 7;
  bindings.volumeUnit = 3;
  gl::Lighting lighting(context(), bindings);
  const Scene scene = io::loadScene((kSceneDir / "probe.json").string());
  lighting.update(scene);
  context().makeCurrent();
  const GLuint program =
      gl::buildProgram("mesh_vert.glsl", "mesh_frag.glsl", {{"PRT_SH_ORDER", "3"}});
  lighting.bind(program);
  const std::pair<const char*, unsigned> blocks[] = {
      {"SphericalLights", 5}, {"EnvironmentSh", 6}, {"ProbeSamples", 7}};
  for (const auto& [name, point] : blocks) {
    const GLuint index = glGetUniformBlockIndex(program, name);
    ASSERT_NE(index, GL_INVALID_INDEX) << name;
    GLint binding = -1;
    glGetActiveUniformBlockiv(program, index, GL_UNIFORM_BLOCK_BINDING, &binding);
    EXPECT_EQ(binding, GLint(point)) << name;
    GLint buffer = 0;
    glGetIntegeri_v(GL_UNIFORM_BUFFER_BINDING, point, &buffer);
    EXPECT_NE(buffer, 0) << name;
  }
  EXPECT_TRUE(sameBytes(boundBlock<SphericalLightsBlock>(5), makeShadingBlocks(scene).lights));
  glDeleteProgram(program);
}

// GPU relighting: the compute shader's texture is what the CPU relight, packed, gives; with baked
// gradients and with neighbour ones, under two skies in a row.
TEST(GlHostPath, TransferRelightOnTheGpuIsTheCpuRelightPacked) {
  for (bool gradients : {true, false}) {
    auto t = std::make_shared<TransferVolume>();
    t->grid.dims = {5, 4, 3};
    t->grid.order = 3;
    t->grid.boundsMin = {-1, 0, 2};
    t->grid.boundsMax = {1, 1.5, 3};
    t->skyOrder = 3;
    t->hasGradients = gradients;
    std::uint32_t state = 7;
    auto next = [&] {
      return float((state = state * 1664525u + 1013904223u) >> 8) * 0x1.0p-24f - 0.5f;
    };
    t->constant.resize(t->grid.probeCount() * t->rowsPerProbe());
    for (float& f : t->constant) f = next();
    t->transfer.resize(t->constant.size() * t->skyCoeffs());
    for (float& f : t->transfer) f = next();
    t->valid.assign(t->grid.probeCount(), 1);
    t->valid[7] = t->valid[30] = 0; // filled from neighbours, as packVolumeTexture does
    gl::Lighting lighting(context());
    // With baked gradients, the columns spread over 4 storage buffers of 3 columns (3 parts'
    // bytes) and one of 1, as a large volume's would under the GL's block limit.
    const std::size_t columnBytes = t->grid.probeCount() * 27 * 4 * sizeof(float);
    if (gradients)
      setenv("PRTLIGHT_FAULT_STORAGE_BLOCK_BYTES", std::to_string(3 * columnBytes).c_str(), 1);
    const gl::Lighting::Upload up = lighting.updateTransfer(t, 3);
    unsetenv("PRTLIGHT_FAULT_STORAGE_BLOCK_BYTES");
    EXPECT_TRUE(up.volume);
    EXPECT_EQ(up.bytes, 10 * columnBytes);
    EXPECT_EQ(lighting.updateTransfer(t, 3).bytes, 0u);
    for (int k = 0; k < 2; ++k) {
      ShRgb sky(3);
      for (std::size_t i = 0; i < sky.coeffs.size(); ++i)
        sky.coeffs[i] = glm::dvec3(1.0 + k, 0.5, -0.25 * k) / double(i + 1);
      lighting.relight(sky);
      RadianceVolume relit = relight(*t, sky);
      if (!gradients) {
        relit.gradients.assign(relit.coeffs.size() * 3, 0.0f);
        gradientsFromNeighbours(relit);
      }
      const VolumeTexture expected = packVolumeTexture(relit, 3);
      std::vector<float> got(expected.texels.size());
      glGetTextureImage(lighting.volumeTextureId(), 0, GL_RGBA, GL_FLOAT,
                        GLsizei(got.size() * sizeof(float)), got.data());
      double diff = 0.0, scale = 0.0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        diff = std::max(diff, std::abs(double(got[i]) - expected.texels[i]));
        scale = std::max(scale, std::abs(double(expected.texels[i])));
      }
      EXPECT_LE(diff, 1e-5 * scale) << "gradients " << gradients << ", sky " << k;
      EXPECT_GT(scale, 0.1);
    }
    // A scene without a volume of its own leaves the relit texture alone.
    Scene plain = io::loadScene((kSceneDir / "probe.json").string());
    plain.lightingVolume.reset();
    EXPECT_FALSE(lighting.update(plain).volume);
    EXPECT_TRUE(lighting.hasVolume() && lighting.hasTransfer());
    ShRgb bad(3);
    bad.coeffs[2].x = std::nan("");
    EXPECT_THROW(lighting.relight(bad), Error);
  }
  gl::Lighting none(context());
  EXPECT_THROW(none.relight(ShRgb(3)), Error);
  // Columns that do not fit in 8 blocks are refused, and nothing is uploaded.
  auto big = std::make_shared<TransferVolume>();
  big->grid.dims = {2, 2, 2};
  big->skyOrder = 3;
  big->constant.assign(8 * big->rowsPerProbe(), 0.0f);
  big->transfer.assign(big->constant.size() * 9, 0.0f);
  big->valid.assign(8, 1);
  setenv("PRTLIGHT_FAULT_STORAGE_BLOCK_BYTES", "1024", 1);
  EXPECT_THROW(none.updateTransfer(big, 3), Error);
  unsetenv("PRTLIGHT_FAULT_STORAGE_BLOCK_BYTES");
  EXPECT_FALSE(none.hasVolume() || none.hasTransfer());
}
