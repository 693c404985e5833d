#pragma once
// The lighting a fixed scene's shaders read, on the GPU: the three std140 uniform buffers of
// gpu/blocks.hpp (spherical lights, environment irradiance SH, probe samples) and the lighting
// volume's 3D texture (gpu/volume_texture.hpp). A host application keeps one per scene and calls
// update() every frame; only what differs from what the GPU already holds is uploaded (each block
// is compared with the last upload, the volume by identity and SH order), so a frame in which
// nothing changed uploads nothing. bind() attaches everything to the host's own program (built
// from gl::expandShader's GLSL) at this object's binding points. No framebuffer, no readback.
//
//   gl::Lighting lighting(*context);           // context: the host's (gl::useHostContext)
//   lighting.update(scene);                    // per frame
//   lighting.bind(hostProgram);                // before the host's draw calls
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include <prtlight/gl/context.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/gpu/volume_texture.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/volume/transfer_volume.hpp>

namespace prtlight::gl {

class Lighting {
public:
  // Where bind() puts things. The GLSL's own layout bindings are 0, 1, 2 and texture unit 0;
  // bind() points the program's blocks and sampler here, so a host that uses those points for
  // its own data can move prtlight's.
  struct Bindings {
    unsigned sphericalLights = 0, environment = 1, probeSamples = 2; // uniform-buffer points
    unsigned volumeUnit = 0;                                         // texture unit of uVolume
  };
  // What one update() sent to the GPU.
  struct Upload {
    bool sphericalLights = false, environment = false, probeSamples = false, volume = false;
    std::size_t bytes = 0;
  };

  // Creates the buffers in `context` (made current here and by every call below).
  explicit Lighting(Context& context);
  Lighting(Context& context, Bindings bindings);
  ~Lighting();
  Lighting(const Lighting&) = delete;
  Lighting& operator=(const Lighting&) = delete;

  // The scene's blocks (makeShadingBlocks) and its lighting volume. Throws Error as
  // makeShadingBlocks and packVolumeTexture do, uploading nothing then.
  Upload update(const Scene& scene);
  // Blocks built by the caller; `force` uploads them even when unchanged (for benchmarks).
  Upload update(const ShadingBlocks& blocks, bool force = false);
  // The volume looked up per pixel (null: none). The same pointer and order upload nothing.
  Upload updateVolume(std::shared_ptr<const RadianceVolume> volume, int shOrder);

  // Relighting on the GPU (docs/relighting.md). updateTransfer packs each of the transfer's
  // 1 + M^2 columns as the volume texture is packed (packVolumeTexture is linear in the probes;
  // columns without gradients get neighbour ones), uploads them once to a shader storage buffer
  // and gives the volume texture to this transfer (null: no transfer, no volume). relight(sky)
  // then writes texel = K + sum_j T_j sky_j into that texture with a compute shader
  // (volume_relight_comp.glsl), and bind() uses it as any volume. Terms of `sky` past the
  // transfer's order are dropped. The gradient limiter is not applied (it is not linear). Throws
  // Error when the packed columns exceed 8 of the GL's storage blocks, uploading nothing then.
  Upload updateTransfer(std::shared_ptr<const TransferVolume> transfer, int shOrder);
  void relight(const ShRgb& sky);
  bool hasTransfer() const { return !transferBuffers_.empty(); }

  // Binds the buffers at this object's points and the volume texture at its unit, points the
  // program's blocks (SphericalLights, EnvironmentSh, ProbeSamples) and uVolume there, and sets
  // the program's volume uniforms (uVolumeMin, uVolumeMax, uVolumeInvSpacing, uVolumeDims) when
  // it has them. The program need not be current (glProgramUniform).
  void bind(unsigned program) const;
  // Only the three buffers at their binding points (for programs that read no volume).
  void bindBuffers() const;

  bool hasVolume() const { return volumeTexture_ != 0; }
  // The volume's RGBA32F 3D texture (0: none), laid out as VolumeTexture, for a host's own reads.
  unsigned volumeTextureId() const { return volumeTexture_; }
  const Bindings& bindings() const { return bindings_; }

private:
  Context& context_;
  Bindings bindings_;
  unsigned buffers_[3] = {};
  ShadingBlocks uploaded_{};
  bool anyUploaded_ = false;
  unsigned volumeTexture_ = 0;
  VolumeTexture volume_;
  std::shared_ptr<const RadianceVolume> volumeSource_;
  int volumeOrder_ = 0;
  void replaceVolumeTexture(const VolumeTexture* packed); // null: none
  void dropTransfer();
  std::vector<unsigned> transferBuffers_; // the packed columns, in parts under the block limit
  unsigned relightProgram_ = 0;
  int transferSkyOrder_ = 0;
  std::pair<int, int> relightProgramKey_{0, 0}; // sky order, parts
  std::shared_ptr<const TransferVolume> transferSource_;
};

} // namespace prtlight::gl
