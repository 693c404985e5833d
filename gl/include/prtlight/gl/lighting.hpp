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

#include <prtlight/gl/context.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/gpu/volume_texture.hpp>
#include <prtlight/scene/scene.hpp>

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

  // Binds the buffers at this object's points and the volume texture at its unit, points the
  // program's blocks (SphericalLights, EnvironmentSh, ProbeSamples) and uVolume there, and sets
  // the program's volume uniforms (uVolumeMin, uVolumeMax, uVolumeInvSpacing, uVolumeDims) when
  // it has them. The program need not be current (glProgramUniform).
  void bind(unsigned program) const;
  // Only the three buffers at their binding points (for programs that read no volume).
  void bindBuffers() const;

  bool hasVolume() const { return volumeTexture_ != 0; }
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
};

} // namespace prtlight::gl
