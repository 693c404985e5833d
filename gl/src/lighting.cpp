#include <prtlight/gl/lighting.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/gl/program.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <glad/gl.h>

#include "gl/internal/gl_check.hpp"

namespace prtlight::gl {

namespace {

using detail::check;

// Storage buffers a relight may spread its columns over (GL guarantees 8 per compute shader).
constexpr std::size_t kMaxTransferParts = 8;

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
  if (!transferBuffers_.empty())
    glDeleteBuffers(GLsizei(transferBuffers_.size()), transferBuffers_.data());
  if (relightProgram_) glDeleteProgram(relightProgram_);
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

void Lighting::replaceVolumeTexture(const VolumeTexture* packed) {
  context_.makeCurrent();
  if (volumeTexture_) glDeleteTextures(1, &volumeTexture_);
  volumeTexture_ = 0;
  if (!packed) return;
  glCreateTextures(GL_TEXTURE_3D, 1, &volumeTexture_);
  const int depth = packed->dims.z * packed->slabs;
  glTextureStorage3D(volumeTexture_, 1, GL_RGBA32F, packed->dims.x, packed->dims.y, depth);
  glTextureSubImage3D(volumeTexture_, 0, 0, 0, 0, packed->dims.x, packed->dims.y, depth, GL_RGBA,
                      GL_FLOAT, packed->texels.data());
  glTextureParameteri(volumeTexture_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(volumeTexture_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTextureParameteri(volumeTexture_, wrap, GL_CLAMP_TO_EDGE);
  check("uploading the lighting volume");
}

void Lighting::dropTransfer() {
  context_.makeCurrent();
  if (!transferBuffers_.empty())
    glDeleteBuffers(GLsizei(transferBuffers_.size()), transferBuffers_.data());
  transferBuffers_.clear();
  transferSource_.reset();
  transferSkyOrder_ = 0;
}

Lighting::Upload Lighting::updateVolume(std::shared_ptr<const RadianceVolume> volume, int shOrder) {
  Upload u;
  if (volume == volumeSource_ && (!volume || shOrder == volumeOrder_)) return u;
  VolumeTexture packed;
  if (volume) packed = packVolumeTexture(*volume, shOrder); // throws before anything changes
  if (volume) dropTransfer(); // a baked volume takes the texture over from a transfer
  replaceVolumeTexture(volume ? &packed : nullptr);
  if (volume) u.volume = true, u.bytes = packed.texels.size() * sizeof(float);
  packed.texels.clear(); // on the GPU now; the bounds stay for bind()
  volume_ = std::move(packed);
  volumeSource_ = std::move(volume);
  volumeOrder_ = shOrder;
  return u;
}

Lighting::Upload Lighting::updateTransfer(std::shared_ptr<const TransferVolume> transfer,
                                          int shOrder) {
  Upload u;
  if (transfer == transferSource_ && (!transfer || shOrder == volumeOrder_)) return u;
  if (!transfer) {
    dropTransfer();
    replaceVolumeTexture(nullptr);
    volume_ = {};
    volumeSource_.reset();
    return u;
  }
  // Pack every column first: anything that throws leaves the GPU as it was.
  const std::size_t columns = transfer->skyCoeffs() + 1;
  std::vector<float> packedColumns;
  VolumeTexture layout;
  for (std::size_t c = 0; c < columns; ++c) {
    RadianceVolume column = transferColumn(*transfer, c);
    if (!transfer->hasGradients) {
      column.gradients.assign(column.coeffs.size() * 3, 0.0f);
      gradientsFromNeighbours(column);
    }
    VolumeTexture packed = packVolumeTexture(column, shOrder);
    if (c == 0) packedColumns.reserve(packed.texels.size() * columns);
    packedColumns.insert(packedColumns.end(), packed.texels.begin(), packed.texels.end());
    if (c == 0) layout = std::move(packed);
  }
  context_.makeCurrent();
  GLint64 maxBlock = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
  // Fault injection for the tests: a smaller block limit, so that small volumes take several parts.
  if (const char* cap = std::getenv("PRTLIGHT_FAULT_STORAGE_BLOCK_BYTES"))
    maxBlock = std::min<GLint64>(maxBlock, std::atoll(cap));
  const std::size_t columnFloats = layout.texels.size(), columnBytes = columnFloats * sizeof(float);
  const std::size_t perPart =
      std::min<std::size_t>(columns, std::size_t(std::max<GLint64>(0, maxBlock)) / columnBytes);
  const std::size_t parts = perPart > 0 ? (columns + perPart - 1) / perPart : 0;
  if (parts == 0 || parts > kMaxTransferParts)
    throw Error("GPU relight: the transfer volume's " + std::to_string(columns) +
                " packed columns of " + std::to_string(columnBytes >> 20) +
                " MiB each do not fit in " + std::to_string(kMaxTransferParts) +
                " of this GL's storage blocks (" + std::to_string(maxBlock >> 20) +
                " MiB each): fewer probes, a lower sky or shading order, or relight on the CPU");
  if (!relightProgram_ ||
      relightProgramKey_ != std::pair<int, int>{transfer->skyOrder, int(parts)}) {
    if (relightProgram_) glDeleteProgram(relightProgram_);
    relightProgram_ = buildComputeProgram(
        "volume_relight_comp.glsl", {{"PRT_SKY_COEFFS", std::to_string(transfer->skyCoeffs())},
                                     {"PRT_PARTS", std::to_string(parts)},
                                     {"PRT_COLUMNS_PER_PART", std::to_string(perPart)}});
    relightProgramKey_ = {transfer->skyOrder, int(parts)};
  }
  dropTransfer();
  transferBuffers_.resize(parts);
  glCreateBuffers(GLsizei(parts), transferBuffers_.data());
  for (std::size_t k = 0; k < parts; ++k) {
    const std::size_t first = k * perPart, count = std::min(perPart, columns - first);
    glNamedBufferStorage(transferBuffers_[k], GLsizeiptr(count * columnBytes),
                         packedColumns.data() + first * columnFloats, 0);
  }
  const std::size_t bytes = columns * columnBytes;
  check("uploading the transfer volume");
  replaceVolumeTexture(&layout); // column 0 until the first relight
  u.volume = true, u.bytes = bytes;
  layout.texels.clear();
  volume_ = std::move(layout);
  volumeSource_.reset();
  volumeOrder_ = shOrder;
  transferSource_ = std::move(transfer);
  transferSkyOrder_ = transferSource_->skyOrder;
  return u;
}

void Lighting::relight(const ShRgb& skyIn) {
  if (transferBuffers_.empty())
    throw Error("Lighting::relight needs a transfer volume (updateTransfer)");
  if (skyIn.order < 0 || skyIn.coeffs.size() != std::size_t(skyIn.order) * skyIn.order)
    throw Error("relight: malformed sky SH");
  const ShRgb sky = withOrder(toConvention(skyIn, ShConvention::CondonShortley), transferSkyOrder_);
  std::vector<float> values(3 * sky.coeffs.size());
  for (std::size_t j = 0; j < sky.coeffs.size(); ++j)
    for (int c = 0; c < 3; ++c) {
      values[3 * j + std::size_t(c)] = float(sky.coeffs[j][c]);
      if (!std::isfinite(values[3 * j + std::size_t(c)]))
        throw Error("relight: the sky SH holds a non-finite value");
    }
  context_.makeCurrent();
  glUseProgram(relightProgram_);
  const glm::ivec3 size(volume_.dims.x, volume_.dims.y, volume_.dims.z * volume_.slabs);
  glUniform3i(glGetUniformLocation(relightProgram_, "uTextureSize"), size.x, size.y, size.z);
  glUniform1i(glGetUniformLocation(relightProgram_, "uProbesZ"), volume_.dims.z);
  glUniform3fv(glGetUniformLocation(relightProgram_, "uSky"), GLsizei(sky.coeffs.size()),
               values.data());
  for (std::size_t k = 0; k < transferBuffers_.size(); ++k)
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GLuint(k), transferBuffers_[k]);
  glBindImageTexture(0, volumeTexture_, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  const GLuint texels = GLuint(size.x) * GLuint(size.y) * GLuint(size.z);
  glDispatchCompute((texels + 63) / 64, 1, 1);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  glUseProgram(0);
  check("relighting the volume");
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
