#pragma once
// A material's base-colour texture, as every renderer samples it: linear RGBA (sRGB files are
// decoded before filtering, so mip levels average light, not encoded values). scene/ holds the
// interface; io/ implements it on OpenImageIO's TextureSystem (mip-mapped, cached, memory-bound).
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

namespace prtlight {

enum class TextureWrap { Repeat, ClampToEdge, MirroredRepeat };

class Texture {
public:
  virtual ~Texture() = default;
  // Linear RGBA at texture coordinates uv (u right, v down from the image's first row, as glTF
  // has it), wrapped as the sampler says. `footprint` is the width of the area to average, in uv
  // units: 0 is a bilinear lookup in the finest level, larger widths blend mip levels
  // (trilinear), as a GPU does for a pixel of that footprint. Thread-safe.
  virtual glm::vec4 sample(glm::vec2 uv, float footprint) const = 0;
  // The finest level, linear RGBA, row-major from the first row: for GPU upload.
  virtual std::vector<float> finestLevel() const = 0;
  int width = 0, height = 0;
  TextureWrap wrapU = TextureWrap::Repeat, wrapV = TextureWrap::Repeat;
  bool nearestMagnification = false; // glTF magFilter NEAREST
  std::uint64_t contentHash = 0;     // of the decoded texels and the sampler (contentHash(Scene))
  std::string name;                  // for messages: the file and image it came from
};

} // namespace prtlight
