#include <prtlight/gl/renderer.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/gl/program.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glad/gl.h>

#include "gl/internal/gl_check.hpp"
#include <glm/gtc/type_ptr.hpp>

namespace prtlight::gl {

namespace {

using detail::check;

// Frees GL objects of one frame on every path out.
struct FrameObjects {
  std::vector<GLuint> buffers, vaos;
  GLuint fbo = 0, color = 0, depth = 0;
  ~FrameObjects() {
    if (!buffers.empty()) glDeleteBuffers(GLsizei(buffers.size()), buffers.data());
    if (!vaos.empty()) glDeleteVertexArrays(GLsizei(vaos.size()), vaos.data());
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (color) glDeleteTextures(1, &color);
    if (depth) glDeleteRenderbuffers(1, &depth);
  }
};

void makeTarget(FrameObjects& f, int width, int height, GLenum colorFormat = GL_RGBA32F) {
  glCreateTextures(GL_TEXTURE_2D, 1, &f.color);
  glTextureStorage2D(f.color, 1, colorFormat, width, height);
  glCreateRenderbuffers(1, &f.depth);
  glNamedRenderbufferStorage(f.depth, GL_DEPTH_COMPONENT24, width, height);
  glCreateFramebuffers(1, &f.fbo);
  glNamedFramebufferTexture(f.fbo, GL_COLOR_ATTACHMENT0, f.color, 0);
  glNamedFramebufferRenderbuffer(f.fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, f.depth);
  if (glCheckNamedFramebufferStatus(f.fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("GL: the offscreen framebuffer is incomplete");
  check("creating the framebuffer");
}

} // namespace

Renderer::Renderer(Context& context)
    : context_(context), lighting_(std::make_unique<Lighting>(context)) {}

Renderer::~Renderer() {
  try {
    context_.makeCurrent();
  } catch (const Error&) {
    return; // the host destroyed its context first, and every GL object with it
  }
  releaseMeshes();
  lighting_.reset();
  for (auto& [order, p] : programs_) glDeleteProgram(p);
}

unsigned Renderer::program(int shOrder, bool gbuffer, bool volume, bool probeSamples) {
  const int key = shOrder * 8 + (gbuffer ? 1 : 0) + (volume ? 2 : 0) + (probeSamples ? 4 : 0);
  if (auto it = programs_.find(key); it != programs_.end()) return it->second;
  Defines defines = {{"PRT_SH_ORDER", std::to_string(shOrder)}};
  if (volume) defines.push_back({"PRT_VOLUME", "1"});
  if (probeSamples) defines.push_back({"PRT_PROBE_SAMPLES", "1"});
  const unsigned p = gbuffer ? buildProgram("gbuffer_vert.glsl", "gbuffer_frag.glsl", defines)
                             : buildProgram("mesh_vert.glsl", "mesh_frag.glsl", defines);
  programs_[key] = p;
  return p;
}

unsigned Renderer::gpuTexture(const std::shared_ptr<const Texture>& texture) {
  if (const auto it = textures_.find(texture.get()); it != textures_.end())
    return it->second.second;
  const std::vector<float> texels = texture->finestLevel();
  int levels = 1;
  while ((std::max(texture->width, texture->height) >> levels) > 0) ++levels;
  GLuint t = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &t);
  glTextureStorage2D(t, levels, GL_RGBA16F, texture->width, texture->height);
  glTextureSubImage2D(t, 0, 0, 0, texture->width, texture->height, GL_RGBA, GL_FLOAT,
                      texels.data());
  glGenerateTextureMipmap(t);
  auto wrap = [](TextureWrap w) {
    return w == TextureWrap::ClampToEdge      ? GL_CLAMP_TO_EDGE
           : w == TextureWrap::MirroredRepeat ? GL_MIRRORED_REPEAT
                                              : GL_REPEAT;
  };
  glTextureParameteri(t, GL_TEXTURE_WRAP_S, wrap(texture->wrapU));
  glTextureParameteri(t, GL_TEXTURE_WRAP_T, wrap(texture->wrapV));
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER,
                      texture->nearestMagnification ? GL_NEAREST : GL_LINEAR);
  check("uploading a texture");
  textures_[texture.get()] = {texture, t};
  return t;
}

void Renderer::drawMeshes(unsigned prog) {
  const GLint albedoLoc = glGetUniformLocation(prog, "uAlbedo");
  const GLint emissionLoc = glGetUniformLocation(prog, "uEmission");
  const GLint texturedLoc = glGetUniformLocation(prog, "uAlbedoTextured");
  const GLint maskLoc = glGetUniformLocation(prog, "uAlphaMask"),
              alphaLoc = glGetUniformLocation(prog, "uAlpha"),
              cutoffLoc = glGetUniformLocation(prog, "uAlphaCutoff"),
              doubleSidedLoc = glGetUniformLocation(prog, "uDoubleSided"),
              perAlbedoLoc = glGetUniformLocation(prog, "uRadiancePerAlbedo");
  const bool culling = glIsEnabled(GL_CULL_FACE);
  glUniform1i(glGetUniformLocation(prog, "uAlbedoTexture"), kAlbedoTextureUnit);
  glUniform1i(glGetUniformLocation(prog, "uEmissionTexture"), kEmissionTextureUnit);
  const GLint emissionTexturedLoc = glGetUniformLocation(prog, "uEmissionTextured");
  for (const GpuMesh& m : meshes_) {
    const Material& material = scene_.materials[m.material];
    glUniform3f(albedoLoc, material.albedo.x, material.albedo.y, material.albedo.z);
    const bool textured = material.albedoTexture != nullptr;
    glUniform1i(texturedLoc, textured ? 1 : 0);
    glUniform1i(maskLoc, material.alphaMask ? 1 : 0);
    glUniform1f(alphaLoc, material.alpha);
    glUniform1f(cutoffLoc, material.alphaCutoff);
    glUniform1i(doubleSidedLoc, material.doubleSided ? 1 : 0);
    glUniform1i(perAlbedoLoc, m.radiancePerAlbedo ? 1 : 0);
    if (culling) {
      if (material.doubleSided)
        glDisable(GL_CULL_FACE);
      else
        glEnable(GL_CULL_FACE);
    }
    if (textured) glBindTextureUnit(kAlbedoTextureUnit, gpuTexture(material.albedoTexture));
    glUniform1i(emissionTexturedLoc, material.emissionTexture ? 1 : 0);
    if (material.emissionTexture)
      glBindTextureUnit(kEmissionTextureUnit, gpuTexture(material.emissionTexture));
    glUniform3f(emissionLoc, material.emission.x, material.emission.y, material.emission.z);
    glBindVertexArray(m.vao);
    if (!m.hasRadiance) glVertexAttrib3f(2, 0.0f, 0.0f, 0.0f); // the disabled array reads this
    glDrawElements(GL_TRIANGLES, m.indexCount, GL_UNSIGNED_INT, nullptr);
  }
  if (culling) glEnable(GL_CULL_FACE);
}

void Renderer::bindVolume(unsigned prog) {
  lighting_->bind(prog);
}

void Renderer::setOutputTransform(unsigned prog, float srgbScale) {
  glUniform1f(glGetUniformLocation(prog, "uOutputScale"), srgbScale > 0 ? srgbScale : 1.0f);
  glUniform1i(glGetUniformLocation(prog, "uOutputSrgb"), srgbScale > 0 ? 1 : 0);
}

unsigned Renderer::skyProgram(int order) {
  if (auto it = programs_.find(-order); it != programs_.end()) return it->second;
  const unsigned p = buildProgram("gbuffer_vert.glsl", "capture_sky_frag.glsl",
                                  {{"PRT_SH_ORDER", std::to_string(order)}});
  programs_[-order] = p;
  return p;
}

CubeMap Renderer::captureCube(const glm::vec3& p, int faceSize) {
  CubeMap cube;
  cube.size = faceSize;
  renderCaptureFaces(p, faceSize, [&](int face, unsigned) {
    cube.faces[face] = readBack(kBoundFramebuffer, faceSize, faceSize);
  });
  return cube;
}

ShRgb Renderer::captureProjected(const glm::vec3& p, int faceSize, int order) {
  if (order < 1 || order > 5) throw Error("GPU capture projection supports orders 1..5");
  // The faces go into the layers of one array texture, then one compute dispatch projects them.
  GLuint faces = 0, partials = 0;
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &faces);
  glTextureStorage3D(faces, 1, GL_RGBA32F, faceSize, faceSize, 6);
  struct Release {
    GLuint& t;
    GLuint& b;
    ~Release() {
      glDeleteTextures(1, &t);
      if (b) glDeleteBuffers(1, &b);
    }
  } release{faces, partials};
  renderCaptureFaces(p, faceSize, [&](int face, unsigned color) {
    glCopyImageSubData(color, GL_TEXTURE_2D, 0, 0, 0, 0, faces, GL_TEXTURE_2D_ARRAY, 0, 0, 0, face,
                       faceSize, faceSize, 1);
  });
  const int groups = (faceSize + 7) / 8, values = 3 * order * order;
  glCreateBuffers(1, &partials);
  glNamedBufferData(partials, GLsizeiptr(std::size_t(groups) * groups * 6 * values * sizeof(float)),
                    nullptr, GL_DYNAMIC_READ);
  const GLuint prog = projectProgram(order);
  glUseProgram(prog);
  glm::mat3 maps[6];
  for (int face = 0; face < 6; ++face) {
    const glm::dvec3 d00 = cubeFaceDirection(face, 0, 0);
    maps[face] = glm::mat3(glm::vec3(cubeFaceDirection(face, 1, 0) - d00),
                           glm::vec3(cubeFaceDirection(face, 0, 1) - d00), glm::vec3(d00));
  }
  glUniformMatrix3fv(glGetUniformLocation(prog, "uFaceMaps"), 6, GL_FALSE, glm::value_ptr(maps[0]));
  glUniform1i(glGetUniformLocation(prog, "uFaceSize"), faceSize);
  glBindTextureUnit(0, faces);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, partials);
  glDispatchCompute(GLuint(groups), GLuint(groups), 6);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> data(std::size_t(groups) * groups * 6 * values);
  glGetNamedBufferSubData(partials, 0, GLsizeiptr(data.size() * sizeof(float)), data.data());
  check("projecting the capture");
  ShRgb out(order);
  for (std::size_t g = 0; g < data.size() / values; ++g) // fixed order: deterministic
    for (int k = 0; k < order * order; ++k)
      out.coeffs[k] += glm::dvec3(data[g * values + 3 * k], data[g * values + 3 * k + 1],
                                  data[g * values + 3 * k + 2]);
  return out;
}

unsigned Renderer::projectProgram(int order) {
  const int key = -100 - order;
  if (auto it = programs_.find(key); it != programs_.end()) return it->second;
  const unsigned p =
      buildComputeProgram("capture_project_comp.glsl", {{"PRT_SH_ORDER", std::to_string(order)}});
  programs_[key] = p;
  return p;
}

void Renderer::renderCaptureFaces(const glm::vec3& p, int faceSize,
                                  const std::function<void(int, unsigned)>& perFace) {
  if (!hasScene_) throw Error("Renderer::captureCube needs setScene first");
  if (faceSize < 1 || faceSize > 4096) throw Error("capture face size must be within 1..4096");
  context_.makeCurrent();
  const GLuint prog = program(scene_.shOrder, false, lighting_->hasVolume());
  const int skyOrder = std::clamp(scene_.environment.order, 1, 5);
  const GLuint sky = skyProgram(skyOrder);
  const ShRgb skySh =
      scene_.environment.order > 0
          ? withOrder(toConvention(scene_.environment, ShConvention::CondonShortley), skyOrder)
          : ShRgb(skyOrder);
  std::vector<float> skyData(4 * skySh.coeffs.size(), 0.0f);
  for (std::size_t i = 0; i < skySh.coeffs.size(); ++i)
    for (int c = 0; c < 3; ++c) skyData[4 * i + c] = float(skySh.coeffs[i][c]);
  FrameObjects f;
  makeTarget(f, faceSize, faceSize);
  uploadBlocks(blocks_);
  GLuint emptyVao = 0;
  glCreateVertexArrays(1, &emptyVao);
  f.vaos.push_back(emptyVao);
  constexpr float kNear = 1e-3f, kFar = 1e4f;
  for (int face = 0; face < 6; ++face) {
    // Face basis from the CPU's texel directions: d = M (sc, tc, 1), M orthonormal.
    const glm::dvec3 d00 = cubeFaceDirection(face, 0, 0);
    const glm::mat3 M(glm::vec3(cubeFaceDirection(face, 1, 0) - d00),
                      glm::vec3(cubeFaceDirection(face, 0, 1) - d00), glm::vec3(d00));
    // u = M^T (x - p); clip = (u.x, -u.y, A u.z + B, u.z): NDC (sc, -tc), rows from the top.
    const glm::mat3 Mt = glm::transpose(M);
    glm::mat4 view(1.0f);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) view[c][r] = Mt[c][r];
    view[3] = glm::vec4(-(Mt * p), 1.0f);
    glm::mat4 proj(0.0f);
    proj[0][0] = 1.0f;
    proj[1][1] = -1.0f;
    proj[2][2] = (kFar + kNear) / (kFar - kNear);
    proj[2][3] = 1.0f;
    proj[3][2] = -2.0f * kFar * kNear / (kFar - kNear);
    const glm::mat4 clipFromWorld = proj * view;

    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    glViewport(0, 0, faceSize, faceSize);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE); // the face maps mirror some faces: winding is not meaningful here
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    // The sky first, without depth.
    glDisable(GL_DEPTH_TEST);
    glUseProgram(sky);
    glUniformMatrix3fv(glGetUniformLocation(sky, "uFaceMap"), 1, GL_FALSE, glm::value_ptr(M));
    glUniform1f(glGetUniformLocation(sky, "uFaceSize"), float(faceSize));
    glUniform4fv(glGetUniformLocation(sky, "uSkyRadiance"), GLsizei(skySh.coeffs.size()),
                 skyData.data());
    glBindVertexArray(emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    // Then the surfaces.
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "uClipFromWorld"), 1, GL_FALSE,
                       glm::value_ptr(clipFromWorld));
    setOutputTransform(prog, 0.0f); // captures are radiance, whatever a window frame set
    glUniform3fv(glGetUniformLocation(prog, "uEyePosition"), 1, glm::value_ptr(p));
    bindVolume(prog);
    drawMeshes(prog);
    check("capturing a cube face");
    perFace(face, f.color);
  }
  glBindVertexArray(0);
  glEnable(GL_CULL_FACE);
}

std::vector<int> Renderer::uniformOffsets(int shOrder, const std::vector<std::string>& names) {
  context_.makeCurrent();
  const GLuint p = program(shOrder);
  std::vector<const char*> cnames;
  for (const auto& n : names) cnames.push_back(n.c_str());
  std::vector<GLuint> indices(names.size());
  glGetUniformIndices(p, GLsizei(names.size()), cnames.data(), indices.data());
  std::vector<int> offsets(names.size(), -1);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (indices[i] == GL_INVALID_INDEX) continue;
    GLint off = -1;
    glGetActiveUniformsiv(p, 1, &indices[i], GL_UNIFORM_OFFSET, &off);
    offsets[i] = off;
  }
  check("querying uniform offsets");
  return offsets;
}

void Renderer::releaseMeshes() {
  for (GpuMesh& m : meshes_) {
    glDeleteBuffers(5, m.buffers);
    glDeleteVertexArrays(1, &m.vao);
  }
  meshes_.clear();
  for (auto& [key, texture] : textures_) glDeleteTextures(1, &texture.second);
  textures_.clear();
}

void Renderer::setScene(const Scene& scene) {
  validateScene(scene);
  ShadingBlocks blocks = makeShadingBlocks(scene); // fail now, not at the first frame
  context_.makeCurrent();
  releaseMeshes();
  for (const Mesh& m : scene.meshes) {
    GpuMesh g;
    glCreateVertexArrays(1, &g.vao);
    glCreateBuffers(5, g.buffers);
    glNamedBufferData(g.buffers[0], GLsizeiptr(m.positions.size() * sizeof(glm::vec3)),
                      m.positions.data(), GL_STATIC_DRAW);
    glNamedBufferData(g.buffers[1], GLsizeiptr(m.normals.size() * sizeof(glm::vec3)),
                      m.normals.data(), GL_STATIC_DRAW);
    glNamedBufferData(g.buffers[2], GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)),
                      m.indices.data(), GL_STATIC_DRAW);
    for (GLuint a = 0; a < 2; ++a) {
      glVertexArrayVertexBuffer(g.vao, a, g.buffers[a], 0, sizeof(glm::vec3));
      glVertexArrayAttribFormat(g.vao, a, 3, GL_FLOAT, GL_FALSE, 0);
      glVertexArrayAttribBinding(g.vao, a, a);
      glEnableVertexArrayAttrib(g.vao, a);
    }
    glVertexArrayElementBuffer(g.vao, g.buffers[2]);
    glVertexArrayAttribFormat(g.vao, 2, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(g.vao, 2, 2);
    uploadVertexRadiance(g, m.vertexRadiance);
    // Attribute 3: texture coordinates, or the constant (0, 0) where the mesh has none.
    if (!m.texcoords.empty()) {
      glNamedBufferData(g.buffers[4], GLsizeiptr(m.texcoords.size() * sizeof(glm::vec2)),
                        m.texcoords.data(), GL_STATIC_DRAW);
      glVertexArrayVertexBuffer(g.vao, 3, g.buffers[4], 0, sizeof(glm::vec2));
      glVertexArrayAttribFormat(g.vao, 3, 2, GL_FLOAT, GL_FALSE, 0);
      glVertexArrayAttribBinding(g.vao, 3, 3);
      glEnableVertexArrayAttrib(g.vao, 3);
    }
    g.vertexCount = m.positions.size();
    g.indexCount = int(m.indices.size());
    g.material = m.material;
    g.radiancePerAlbedo = m.vertexRadiancePerAlbedo;
    meshes_.push_back(g);
  }
  check("uploading meshes");
  lighting_->updateVolume(scene.lightingVolume, scene.shOrder);
  scene_ = scene;
  scene_.meshes.clear(); // on the GPU now; lights, camera and materials stay
  blocks_ = std::move(blocks);
  hasScene_ = true;
}

void Renderer::setLighting(const Scene& scene) {
  Scene lighting = scene; // the meshes too: their count and materials are checked
  setLighting(std::move(lighting));
}

void Renderer::setLighting(Scene&& scene) {
  if (!hasScene_) throw Error("Renderer::setLighting needs setScene first");
  if (scene.meshes.size() != meshes_.size())
    throw Error("Renderer::setLighting keeps the meshes of setScene: " +
                std::to_string(meshes_.size()) + " uploaded, the scene has " +
                std::to_string(scene.meshes.size()) + " (call setScene when geometry changes)");
  for (std::size_t i = 0; i < meshes_.size(); ++i)
    if (scene.meshes[i].material != meshes_[i].material ||
        int(scene.meshes[i].indices.size()) != meshes_[i].indexCount)
      throw Error("Renderer::setLighting: mesh " + std::to_string(i) +
                  " is not the one setScene uploaded (call setScene when geometry changes)");
  validateLighting(scene);
  ShadingBlocks blocks = makeShadingBlocks(scene);
  context_.makeCurrent();
  lighting_->updateVolume(scene.lightingVolume, scene.shOrder);
  scene_ = std::move(scene);
  scene_.meshes.clear();
  blocks_ = std::move(blocks);
}

void Renderer::uploadVertexRadiance(GpuMesh& g, const std::vector<glm::vec3>& radiance) {
  if (radiance.empty()) {
    glDisableVertexArrayAttrib(g.vao, 2); // the shader reads the constant drawMeshes sets
  } else {
    glNamedBufferData(g.buffers[3], GLsizeiptr(radiance.size() * sizeof(glm::vec3)),
                      radiance.data(), GL_DYNAMIC_DRAW);
    glVertexArrayVertexBuffer(g.vao, 2, g.buffers[3], 0, sizeof(glm::vec3));
    glEnableVertexArrayAttrib(g.vao, 2);
  }
  g.hasRadiance = !radiance.empty();
}

void Renderer::setVertexRadiance(std::size_t mesh, const std::vector<glm::vec3>& radiance,
                                 bool perAlbedo) {
  if (!hasScene_) throw Error("Renderer::setVertexRadiance needs setScene first");
  if (mesh >= meshes_.size())
    throw Error("Renderer::setVertexRadiance: mesh " + std::to_string(mesh) + " of " +
                std::to_string(meshes_.size()));
  GpuMesh& g = meshes_[mesh];
  if (!radiance.empty() && radiance.size() != g.vertexCount)
    throw Error("Renderer::setVertexRadiance: mesh " + std::to_string(mesh) + " has " +
                std::to_string(g.vertexCount) + " vertices, got " +
                std::to_string(radiance.size()) + " radiance values");
  for (const glm::vec3& c : radiance)
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
      throw Error("Renderer::setVertexRadiance: mesh " + std::to_string(mesh) +
                  " has a non-finite vertex radiance");
  context_.makeCurrent();
  uploadVertexRadiance(g, radiance);
  g.radiancePerAlbedo = perAlbedo;
  check("uploading vertex radiance");
}

Image Renderer::render(const Scene& scene, int width, int height) {
  setScene(scene);
  return renderFrame(width, height);
}

Image Renderer::renderFrame(int width, int height) {
  if (!hasScene_) throw Error("Renderer::renderFrame needs setScene first");
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("render size must be within 1..16384 per side");
  context_.makeCurrent();
  FrameObjects f;
  makeTarget(f, width, height, format_ == TargetFormat::Rgba8 ? GL_RGBA8 : GL_RGBA32F);
  draw({f.fbo, width, height});
  Image out = readBack(f.fbo, width, height);
  return out;
}

void Renderer::draw(const DrawTarget& target) {
  if (!hasScene_) throw Error("Renderer::draw needs setScene first");
  if (target.width <= 0 || target.height <= 0)
    throw Error("Renderer::draw needs the target's width and height");
  lighting_->update(blocks_); // unchanged blocks are not sent again
  context_.makeCurrent();
  // Without probe samples the shader leaves their loop out: llvmpipe runs a branch's code with
  // all lanes masked off, so an empty loop still cost 14 of the viewer's 39 ms a frame.
  const GLuint prog =
      program(scene_.shOrder, false, lighting_->hasVolume(), !scene_.probeSamples.empty());
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  glViewport(0, 0, target.width, target.height);
  glDisable(GL_BLEND);
  glDisable(GL_MULTISAMPLE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  if (target.clear) {
    const float clear[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, clear);
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
  }
  glUseProgram(prog);
  const glm::mat4 clipFromWorld =
      scene_.camera.clipFromWorld(float(target.width) / float(target.height));
  glUniformMatrix4fv(glGetUniformLocation(prog, "uClipFromWorld"), 1, GL_FALSE,
                     glm::value_ptr(clipFromWorld));
  glUniform3fv(glGetUniformLocation(prog, "uEyePosition"), 1,
               glm::value_ptr(scene_.camera.position));
  setOutputTransform(prog, target.srgbScale);
  lighting_->bind(prog);
  drawMeshes(prog);
  glBindVertexArray(0);
  check("drawing");
}

Image Renderer::readPixels(unsigned framebuffer, int width, int height) {
  context_.makeCurrent();
  return readBack(framebuffer, width, height);
}

void Renderer::uploadBlocks(const ShadingBlocks& blocks, bool force) {
  lighting_->update(blocks, force);
  lighting_->bindBuffers();
}

Image Renderer::readBack(unsigned framebuffer, int width, int height) {
  std::vector<float> rgba(std::size_t(width) * height * 4);
  if (framebuffer != kBoundFramebuffer) glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rgba.data());
  check("reading back");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  Image out(width, height);
  coverage_.assign(std::size_t(width) * height, 0);
  for (int y = 0; y < height; ++y) // GL rows start at the bottom
    for (int x = 0; x < width; ++x) {
      const float* src = rgba.data() + (std::size_t(height - 1 - y) * width + x) * 4;
      std::memcpy(out.pixel(x, y), src, 3 * sizeof(float));
      coverage_[std::size_t(y) * width + x] = src[3] > 0.0f; // meshes write alpha 1, the clear 0
    }
  return out;
}

Image Renderer::shadeGBuffer(const Scene& scene, int width, int height,
                             const std::vector<glm::vec3>& positions,
                             const std::vector<glm::vec3>& normals,
                             const std::vector<glm::vec3>& albedo) {
  const std::size_t n = std::size_t(width) * height;
  if (width <= 0 || height <= 0 || positions.size() != n || normals.size() != n ||
      albedo.size() != n)
    throw Error("G-buffer arrays must hold width*height entries");
  const ShadingBlocks blocks = makeShadingBlocks(scene);
  context_.makeCurrent();
  const GLuint prog = program(scene.shOrder, true);
  FrameObjects f;
  makeTarget(f, width, height);
  // Textures in GL row order (bottom first), RGBA32F so values pass through exactly.
  std::vector<float> texels[3];
  for (auto& t : texels) t.resize(n * 4);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t src = std::size_t(height - 1 - y) * width + x,
                        dst = (std::size_t(y) * width + x) * 4;
      const glm::vec3 v[3] = {positions[src], normals[src], albedo[src]};
      for (int k = 0; k < 3; ++k) {
        texels[k][dst] = v[k].x, texels[k][dst + 1] = v[k].y, texels[k][dst + 2] = v[k].z;
        texels[k][dst + 3] = (k == 2 && albedo[src].x < 0.0f) ? 0.0f : 1.0f;
      }
    }
  GLuint tex[3];
  glCreateTextures(GL_TEXTURE_2D, 3, tex);
  for (int k = 0; k < 3; ++k) {
    glTextureStorage2D(tex[k], 1, GL_RGBA32F, width, height);
    glTextureSubImage2D(tex[k], 0, 0, 0, width, height, GL_RGBA, GL_FLOAT, texels[k].data());
    glBindTextureUnit(GLuint(k), tex[k]);
  }
  uploadBlocks(blocks);
  glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
  glViewport(0, 0, width, height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(prog);
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  f.vaos.push_back(vao);
  glBindVertexArray(vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  check("shading the G-buffer");
  Image out = readBack(f.fbo, width, height);
  glBindVertexArray(0);
  glDeleteTextures(3, tex);
  return out;
}

// Spherical lights are drawn into the faces as emissive spheres (black albedo), so they hide the
// sky and surfaces behind them. Tessellation 64: the polygon's solid angle is within 0.1 % of the
// sphere's.
constexpr int kLightSphereSegments = 64;

Scene captureScene(const Scene& scene) {
  Scene lit = scene;
  lit.probeSamples.clear();
  lit.lightingVolume.reset();
  for (auto& l : lit.sphericalLights) {
    l.shadeDirect = true;
    Material emitter{"spherical light", glm::vec3(0.0f), l.radiance};
    lit.materials.push_back(emitter);
    lit.meshes.push_back(
        makeSphere(l.position, l.radius, kLightSphereSegments, int(lit.materials.size()) - 1));
  }
  return lit;
}

namespace {

// What the faces' texel centres make of light l alone: sum over the texels whose centre ray
// meets its sphere of y(w) Omega L. The exact cap minus this is the rasterisation's quadrature
// error for that light, added back so that a fully visible light is exact at any face size.
ShRgb lightTexelQuadrature(const SphericalLightSource& l, const glm::dvec3& p, int order,
                           int faceSize) {
  ShRgb sum(order);
  std::vector<double> y(coeffCount(order));
  const glm::dvec3 c(l.position);
  const double r2 = double(l.radius) * l.radius;
  const bool inside = glm::dot(c - p, c - p) <= r2;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < faceSize; ++j)
      for (int i = 0; i < faceSize; ++i) {
        const glm::dvec3 d = glm::normalize(cubeTexelDirection(f, faceSize, i, j));
        const double b = glm::dot(c - p, d);
        if (!inside && (b <= 0 || b * b - glm::dot(c - p, c - p) + r2 < 0)) continue;
        evalBasis(order, d, y.data());
        const double w = cubeTexelSolidAngle(faceSize, i, j);
        for (int k = 0; k < coeffCount(order); ++k)
          sum.coeffs[k] += y[k] * w * glm::dvec3(l.radiance);
      }
  return sum;
}

} // namespace

ShRgb captureRadianceAt(Renderer& renderer, const glm::vec3& p, int order, int faceSize) {
  checkOrder(order);
  ShRgb out = order <= 5 ? renderer.captureProjected(p, faceSize, order)
                         : projectCubeMap(renderer.captureCube(p, faceSize), order);
  for (const auto& l : renderer.currentScene().sphericalLights) {
    out +=
        sphereLight(order, glm::dvec3(l.position), l.radius, glm::dvec3(p), glm::dvec3(l.radiance));
    ShRgb quadrature = lightTexelQuadrature(l, glm::dvec3(p), order, faceSize);
    quadrature *= -1.0;
    out += quadrature;
  }
  return out;
}

ShRgb captureRadiance(Renderer& renderer, const Scene& scene, const glm::vec3& p, int order,
                      int faceSize) {
  renderer.setScene(captureScene(scene));
  return captureRadianceAt(renderer, p, order, faceSize);
}

} // namespace prtlight::gl
