#include <prtlight/gl/lighting.hpp>

#include <prtlight/core/error.hpp>

#include <cstring>
#include <string>

#include <glad/gl.h>

#include "gl/internal/gl_check.hpp"

namespace prtlight::gl {

namespace {

using detail::check;

// Blocks are plain std140 images (value-initialised, padding included), so bytes compare.
template <class Block> bool sameBytes(const Block& a, const Block& b) {
  return std::memcmp(&a, &b, sizeof(Block)) == 0;
}

} // namespace

Lighting::Lighting(Context& context) : Lighting(context, Bindings{}) {}

Lighting::Lighting(Context& context, Bindings bindings) : context_(context), bindings_(bindings) {
  context_.makeCurrent();
  glCreateBuffers(3, buffers_);
  glNamedBufferData(buffers_[0], sizeof(SphericalLightsBlock), nullptr, GL_DYNAMIC_DRAW);
  glNamedBufferData(buffers_[1], sizeof(EnvironmentShBlock), nullptr, GL_DYNAMIC_DRAW);
  glNamedBufferData(buffers_[2], sizeof(ProbeSamplesBlock), nullptr, GL_DYNAMIC_DRAW);
  check("creating uniform buffers");
}

Lighting::~Lighting() {
  try {
    context_.makeCurrent();
  } catch (const Error&) {
    return; // the host destroyed its context first, and the buffers with it
  }
  glDeleteBuffers(3, buffers_);
  if (volumeTexture_) glDeleteTextures(1, &volumeTexture_);
}

Lighting::Upload Lighting::update(const Scene& scene) {
  const ShadingBlocks blocks = makeShadingBlocks(scene); // throws before anything is sent
  Upload u = updateVolume(scene.lightingVolume, scene.shOrder);
  const Upload b = update(blocks);
  u.sphericalLights = b.sphericalLights, u.environment = b.environment;
  u.probeSamples = b.probeSamples, u.bytes += b.bytes;
  return u;
}

Lighting::Upload Lighting::update(const ShadingBlocks& blocks, bool force) {
  context_.makeCurrent();
  Upload u;
  const bool all = force || !anyUploaded_;
  if (all || !sameBytes(blocks.lights, uploaded_.lights)) {
    glNamedBufferSubData(buffers_[0], 0, sizeof blocks.lights, &blocks.lights);
    u.sphericalLights = true, u.bytes += sizeof blocks.lights;
  }
  if (all || !sameBytes(blocks.environment, uploaded_.environment)) {
    glNamedBufferSubData(buffers_[1], 0, sizeof blocks.environment, &blocks.environment);
    u.environment = true, u.bytes += sizeof blocks.environment;
  }
  if (all || !sameBytes(blocks.probes, uploaded_.probes)) {
    glNamedBufferSubData(buffers_[2], 0, sizeof blocks.probes, &blocks.probes);
    u.probeSamples = true, u.bytes += sizeof blocks.probes;
  }
  check("uploading uniform blocks");
  uploaded_ = blocks;
  anyUploaded_ = true;
  return u;
}

Lighting::Upload Lighting::updateVolume(std::shared_ptr<const RadianceVolume> volume, int shOrder) {
  Upload u;
  if (volume == volumeSource_ && (!volume || shOrder == volumeOrder_)) return u;
  VolumeTexture packed;
  if (volume) packed = packVolumeTexture(*volume, shOrder); // throws before anything changes
  context_.makeCurrent();
  if (volumeTexture_) glDeleteTextures(1, &volumeTexture_);
  volumeTexture_ = 0;
  if (volume) {
    glCreateTextures(GL_TEXTURE_3D, 1, &volumeTexture_);
    const int depth = packed.dims.z * packed.slabs;
    glTextureStorage3D(volumeTexture_, 1, GL_RGBA32F, packed.dims.x, packed.dims.y, depth);
    glTextureSubImage3D(volumeTexture_, 0, 0, 0, 0, packed.dims.x, packed.dims.y, depth, GL_RGBA,
                        GL_FLOAT, packed.texels.data());
    glTextureParameteri(volumeTexture_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(volumeTexture_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      glTextureParameteri(volumeTexture_, wrap, GL_CLAMP_TO_EDGE);
    check("uploading the lighting volume");
    u.volume = true, u.bytes = packed.texels.size() * sizeof(float);
  }
  packed.texels.clear(); // on the GPU now; the bounds stay for bind()
  volume_ = std::move(packed);
  volumeSource_ = std::move(volume);
  volumeOrder_ = shOrder;
  return u;
}

void Lighting::bindBuffers() const {
  context_.makeCurrent();
  glBindBufferBase(GL_UNIFORM_BUFFER, bindings_.sphericalLights, buffers_[0]);
  glBindBufferBase(GL_UNIFORM_BUFFER, bindings_.environment, buffers_[1]);
  glBindBufferBase(GL_UNIFORM_BUFFER, bindings_.probeSamples, buffers_[2]);
}

void Lighting::bind(unsigned program) const {
  bindBuffers();
  const char* names[3] = {"SphericalLights", "EnvironmentSh", "ProbeSamples"};
  const unsigned points[3] = {bindings_.sphericalLights, bindings_.environment,
                              bindings_.probeSamples};
  for (int k = 0; k < 3; ++k) {
    const GLuint index = glGetUniformBlockIndex(program, names[k]);
    if (index != GL_INVALID_INDEX) glUniformBlockBinding(program, index, points[k]);
  }
  if (volumeTexture_) {
    glBindTextureUnit(bindings_.volumeUnit, volumeTexture_);
    if (const GLint s = glGetUniformLocation(program, "uVolume"); s >= 0)
      glProgramUniform1i(program, s, GLint(bindings_.volumeUnit));
    const glm::vec3 dims(volume_.dims);
    const std::pair<const char*, const float*> uniforms[] = {
        {"uVolumeMin", &volume_.boundsMin.x},
        {"uVolumeMax", &volume_.boundsMax.x},
        {"uVolumeInvSpacing", &volume_.invSpacing.x},
        {"uVolumeDims", &dims.x}};
    for (const auto& [name, value] : uniforms)
      if (const GLint loc = glGetUniformLocation(program, name); loc >= 0)
        glProgramUniform3fv(program, loc, 1, value);
  }
  check("binding the lighting");
}

} // namespace prtlight::gl
