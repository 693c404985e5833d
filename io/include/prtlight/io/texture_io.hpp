#pragma once
// Textures from files or from bytes inside a file (a GLB's buffer views, data URIs), on
// OpenImageIO's TextureSystem. Decoding: 8- and 16-bit images are sRGB-encoded (glTF's base
// colour, OBJ's map_Kd as renderers read it) and decoded to linear light before the mip levels
// are made; float images (EXR, HDR) are linear already. The levels live in a tiled, mip-mapped
// half-float file in a per-process temporary folder, removed with the texture, so the
// TextureSystem pages them in tiles under its memory limit (textureCacheLimitBytes).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <prtlight/scene/texture.hpp>

namespace prtlight::io {

struct TextureSampling {
  TextureWrap wrapU = TextureWrap::Repeat, wrapV = TextureWrap::Repeat;
  bool nearestMagnification = false;
};

// The largest side and texel count taken; a larger image is refused before it is decoded.
inline constexpr int kMaxTextureSide = 16384;
inline constexpr std::int64_t kMaxTextureTexels = std::int64_t(1) << 26;

// Throws Error naming the file when it is missing, is not an image OpenImageIO reads, has 0 or
// more than 4 channels, or is larger than the bounds above. `name` is for messages.
std::shared_ptr<const Texture> loadTexture(const std::string& path,
                                           const TextureSampling& sampling);
// Which of a mask image's values is its coverage (OBJ's map_d, -imfchan r/g/b/l; m, the default,
// is AlphaElseFirst): the alpha channel where the image has a non-opaque one, else the first
// channel, so a grey mask and an RGBA image with cut-outs (as Blender's OBJ exporter names it) both
// work.
enum class MaskChannel { AlphaElseFirst, Red, Green, Blue, Luminance };
// A colour texture (white where `colourPath` is empty) whose alpha is multiplied by the mask's
// value as stored (a mask is not sRGB-encoded), the mask resampled to the colour's size.
std::shared_ptr<const Texture> loadTextureWithMask(const std::string& colourPath,
                                                   const std::string& maskPath, MaskChannel channel,
                                                   const TextureSampling& sampling);
// The same from encoded bytes; `extension` ("png", "jpg") tells OpenImageIO the format.
std::shared_ptr<const Texture> decodeTexture(const unsigned char* bytes, std::size_t size,
                                             const std::string& extension, const std::string& name,
                                             const TextureSampling& sampling);

// Encoded bytes as decodeTexture takes them.
struct EncodedImage {
  const unsigned char* bytes = nullptr;
  std::size_t size = 0;
  std::string extension, name;
};
// glTF's metallicRoughnessTexture folded into a diffuse albedo texture (a metal reflects no
// diffuse light): RGB = the base colour's, sRGB-decoded (white where `baseColour` is null), x (1 -
// metallicFactor x the metallic-roughness image's blue channel, as stored: glTF keeps metalness
// linear); alpha the base colour's. The metalness is resampled to the base colour's size.
std::shared_ptr<const Texture> decodeDiffuseAlbedo(const EncodedImage* baseColour,
                                                   const EncodedImage& metallicRoughness,
                                                   float metallicFactor,
                                                   const TextureSampling& sampling);

// The texture cache's memory limit (256 MB, or the environment's PRTLIGHT_TEXTURE_CACHE_MB), and
// the tile memory it holds now (OpenImageIO's statistic
// stat:cache_memory_used): what a bake's textures cost in memory.
std::int64_t textureCacheLimitBytes();
std::int64_t textureCacheUsedBytes();

} // namespace prtlight::io
