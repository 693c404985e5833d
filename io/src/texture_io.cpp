#include <prtlight/io/texture_io.hpp>

#include <prtlight/core/error.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include "oiio_open.hpp"

namespace prtlight::io {

namespace fs = std::filesystem;

namespace {

// 256 MB, or PRTLIGHT_TEXTURE_CACHE_MB (1..65536) where it is set to a whole number.
float cacheLimitMB() {
  static const float limit = [] {
    const char* v = std::getenv("PRTLIGHT_TEXTURE_CACHE_MB");
    if (!v || !*v) return 256.0f;
    char* end = nullptr;
    const long mb = std::strtol(v, &end, 10);
    if (*end != '\0' || mb < 1 || mb > 65536)
      throw Error("PRTLIGHT_TEXTURE_CACHE_MB must be a whole number of megabytes within 1..65536, "
                  "got \"" +
                  std::string(v) + "\"");
    return float(mb);
  }();
  return limit;
}

OIIO::TextureSystem& textureSystem() {
  static OIIO::TextureSystem* ts = [] {
    OIIO::TextureSystem* t = OIIO::TextureSystem::create(/*shared=*/false);
    t->attribute("max_memory_MB", cacheLimitMB());
    t->attribute("autotile", 0);
    return t;
  }();
  return *ts;
}

std::mutex& folderMutex() {
  static std::mutex mutex;
  return mutex;
}

// One folder per process for the mip-mapped files; each texture removes its own.
fs::path temporaryTextureFile() {
  static fs::path folder;
  static std::atomic<std::uint64_t> next{0};
  const std::lock_guard<std::mutex> lock(folderMutex());
  std::error_code exists;
  if (!folder.empty() && !fs::is_directory(folder, exists)) folder.clear();
  if (folder.empty()) {
    std::error_code ec;
    const fs::path base = fs::temp_directory_path(ec);
    if (ec) throw Error("textures: no temporary folder: " + ec.message());
    for (int attempt = 0; attempt < 100 && folder.empty(); ++attempt) {
      const fs::path candidate = base / ("prtlight-textures-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(attempt));
      if (fs::create_directory(candidate, ec)) folder = candidate;
    }
    if (folder.empty()) throw Error("textures: cannot make a temporary folder in " + base.string());
  }
  return folder / (std::to_string(next++) + ".exr");
}

OIIO::TextureOpt::Wrap oiioWrap(TextureWrap w) {
  switch (w) {
  case TextureWrap::ClampToEdge:
    return OIIO::TextureOpt::WrapClamp;
  case TextureWrap::MirroredRepeat:
    return OIIO::TextureOpt::WrapMirror;
  case TextureWrap::Repeat:
    break;
  }
  return OIIO::TextureOpt::WrapPeriodic;
}

class CachedTexture final : public Texture {
public:
  explicit CachedTexture(fs::path file) : file_(std::move(file)), filename_(file_.string()) {
    handle_ = textureSystem().get_texture_handle(filename_);
    if (!handle_) throw Error("textures: cannot open " + file_.string());
  }
  ~CachedTexture() override {
    textureSystem().invalidate(filename_);
    const std::lock_guard<std::mutex> lock(folderMutex());
    std::error_code ec;
    fs::remove(file_, ec);
    fs::remove(file_.parent_path(), ec); // the folder goes with the process's last texture
  }

  glm::vec4 sample(glm::vec2 uv, float footprint) const override {
    OIIO::TextureOpt opt;
    opt.swrap = oiioWrap(wrapU);
    opt.twrap = oiioWrap(wrapV);
    opt.interpmode =
        nearestMagnification ? OIIO::TextureOpt::InterpClosest : OIIO::TextureOpt::InterpBilinear;
    opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
    opt.fill = 1.0f;
    float rgba[4] = {0, 0, 0, 1};
    const float w = std::isfinite(footprint) ? std::max(0.0f, footprint) : 0.0f;
    textureSystem().texture(handle_, nullptr, opt, uv.x, uv.y, w, 0.0f, 0.0f, w, 4, rgba);
    return {rgba[0], rgba[1], rgba[2], rgba[3]};
  }

  std::vector<float> finestLevel() const override {
    std::vector<float> out(std::size_t(width) * height * 4);
    if (!textureSystem().imagecache()->get_pixels(filename_, 0, 0, 0, width, 0, height, 0, 1, 0, 4,
                                                  OIIO::TypeDesc::FLOAT, out.data()))
      throw Error("textures: cannot read back " + name);
    return out;
  }

private:
  fs::path file_;
  OIIO::ustring filename_;
  OIIO::TextureSystem::TextureHandle* handle_ = nullptr;
};

// OpenImageIO's messages may span lines; an error is one line.
std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

// An image's texels as 4 float channels, straight alpha: grey, grey + alpha, RGB or RGBA, as
// glTF's and OBJ's readers take them. `encoded`: stored as 8/16-bit integers (sRGB for colour).
struct DecodedImage {
  int width = 0, height = 0;
  bool encoded = false;
  std::vector<float> rgba;
};

DecodedImage decodeImage(OIIO::ImageInput& in, const std::string& name) {
  const OIIO::ImageSpec spec = in.spec();
  auto fail = [&](const std::string& why) -> void { throw Error("texture " + name + ": " + why); };
  if (spec.depth > 1 || spec.deep) fail("volume and deep images are not textures");
  if (spec.width < 1 || spec.height < 1) fail("the image is empty");
  if (spec.width > kMaxTextureSide || spec.height > kMaxTextureSide ||
      std::int64_t(spec.width) * spec.height > kMaxTextureTexels)
    fail(std::to_string(spec.width) + " x " + std::to_string(spec.height) +
         " texels is larger than the " + std::to_string(kMaxTextureSide) + " per side and " +
         std::to_string(kMaxTextureTexels) + " in all that prtlight takes");
  if (spec.nchannels < 1 || spec.nchannels > 4)
    fail(std::to_string(spec.nchannels) + " channels (1 to 4 are read)");
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  std::vector<float> raw(std::size_t(w) * h * nc);
  if (!in.read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, raw.data()))
    fail("cannot decode: " + oneLine(in.geterror()));
  DecodedImage image;
  image.width = w;
  image.height = h;
  image.encoded = !(spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                    spec.format.basetype == OIIO::TypeDesc::HALF ||
                    spec.format.basetype == OIIO::TypeDesc::DOUBLE);
  image.rgba.resize(std::size_t(w) * h * 4);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
    const float* p = &raw[i * nc];
    float* q = &image.rgba[i * 4];
    const bool grey = nc <= 2;
    for (int c = 0; c < 3; ++c) q[c] = grey ? p[0] : p[c];
    q[3] = nc == 2 ? p[1] : nc == 4 ? p[3] : 1.0f;
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(q[c])) fail("texel " + std::to_string(i) + " is not finite");
  }
  return image;
}

// sRGB-encoded colour to linear light; alpha stays as stored.
void linearize(DecodedImage& image, const std::string& name) {
  if (!image.encoded) return;
  OIIO::ImageBuf rgba(OIIO::ImageSpec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT));
  rgba.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.rgba.data());
  if (!OIIO::ImageBufAlgo::colorconvert(rgba, rgba, "sRGB", "linear", false))
    throw Error("texture " + name + ": cannot decode sRGB: " + oneLine(rgba.geterror()));
  rgba.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.rgba.data());
  image.encoded = false;
}

// One value per texel of a w x h image, resampled to toW x toH texels (OpenImageIO's resize
// filter); the TextureSystem then filters it with the texture it joins.
std::vector<float> resampled(std::vector<float> value, int w, int h, int toW, int toH,
                             const std::string& what) {
  if (w == toW && h == toH) return value;
  OIIO::ImageBuf source(OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::FLOAT));
  source.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, value.data());
  OIIO::ImageBuf resized(OIIO::ImageSpec(toW, toH, 1, OIIO::TypeDesc::FLOAT));
  if (!OIIO::ImageBufAlgo::resize(resized, source))
    throw Error("texture " + what + ": cannot resample it: " + oneLine(resized.geterror()));
  value.resize(std::size_t(toW) * toH);
  resized.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, value.data());
  return value;
}

DecodedImage decodeBytes(const EncodedImage& encoded) {
  if (encoded.size == 0) throw Error("texture " + encoded.name + ": no image data");
  OIIO::Filesystem::IOMemReader memory(encoded.bytes, encoded.size);
  std::string why;
  auto in = detail::openImageInput("texture." + encoded.extension, &memory, why);
  if (!in) throw Error("texture " + encoded.name + ": not an image: " + oneLine(why));
  return decodeImage(*in, encoded.name);
}

// Decodes sRGB colour to linear (alpha stays as stored), makes the mip levels and opens them in
// the TextureSystem.
std::shared_ptr<const Texture> cacheTexture(DecodedImage image, const std::string& name,
                                            const TextureSampling& sampling) {
  auto fail = [&](const std::string& why) -> void { throw Error("texture " + name + ": " + why); };
  const int w = image.width, h = image.height;
  linearize(image, name);
  OIIO::ImageBuf rgba(OIIO::ImageSpec(w, h, 4, OIIO::TypeDesc::FLOAT));
  rgba.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.rgba.data());
  const std::vector<float>& texels = image.rgba;
  std::uint64_t hash = fnv1a(texels.data(), texels.size() * sizeof(float));
  hash = fnv1a(&sampling, sizeof sampling, hash);
  const fs::path file = temporaryTextureFile();
  OIIO::ImageSpec config;
  config.format = OIIO::TypeDesc::HALF;
  config.tile_width = 64;
  config.tile_height = 64;
  config.tile_depth = 1;
  config.attribute("maketx:filtername", "box");
  if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, rgba, file.string(),
                                        config))
    fail("cannot make its mip levels: " + oneLine(OIIO::geterror()));
  auto texture = std::make_shared<CachedTexture>(file);
  texture->width = w;
  texture->height = h;
  texture->wrapU = sampling.wrapU;
  texture->wrapV = sampling.wrapV;
  texture->nearestMagnification = sampling.nearestMagnification;
  texture->contentHash = hash;
  texture->name = name;
  return texture;
}

DecodedImage readImageFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error("texture \"" + path +
                "\": " + (fs::exists(path, ec) ? "is not a regular file" : "no such file"));
  std::string why;
  auto in = detail::openImageInput(path, nullptr, why);
  if (!in) throw Error("texture \"" + path + "\": not an image: " + oneLine(why));
  return decodeImage(*in, "\"" + path + "\"");
}

} // namespace

std::shared_ptr<const Texture> loadTexture(const std::string& path,
                                           const TextureSampling& sampling) {
  return cacheTexture(readImageFile(path), "\"" + path + "\"", sampling);
}

std::shared_ptr<const Texture> loadTextureWithMask(const std::string& colourPath,
                                                   const std::string& maskPath, MaskChannel channel,
                                                   const TextureSampling& sampling) {
  const DecodedImage mask = readImageFile(maskPath);
  DecodedImage image;
  if (colourPath.empty()) {
    image.width = mask.width;
    image.height = mask.height;
    image.rgba.assign(mask.rgba.size(), 1.0f);
  } else {
    image = readImageFile(colourPath);
  }
  // The mask's value per texel, as stored: a mask is data, not an sRGB-encoded colour.
  const int pick = channel == MaskChannel::Green ? 1 : channel == MaskChannel::Blue ? 2 : 0;
  std::vector<float> value(std::size_t(mask.width) * mask.height);
  bool opaqueAlpha = true;
  for (std::size_t i = 0; i < value.size(); ++i) opaqueAlpha &= mask.rgba[i * 4 + 3] == 1.0f;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const float* p = &mask.rgba[i * 4];
    if (channel == MaskChannel::Luminance)
      value[i] = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
    else if (channel == MaskChannel::AlphaElseFirst)
      value[i] = opaqueAlpha ? p[0] : p[3];
    else
      value[i] = p[pick];
  }
  value = resampled(std::move(value), mask.width, mask.height, image.width, image.height,
                    "\"" + maskPath + "\"");
  for (std::size_t i = 0; i < value.size(); ++i)
    image.rgba[i * 4 + 3] *= std::clamp(value[i], 0.0f, 1.0f);
  const std::string name =
      (colourPath.empty() ? std::string() : "\"" + colourPath + "\" with the mask ") + "\"" +
      maskPath + "\"";
  return cacheTexture(std::move(image), name, sampling);
}

std::shared_ptr<const Texture> decodeTexture(const unsigned char* bytes, std::size_t size,
                                             const std::string& extension, const std::string& name,
                                             const TextureSampling& sampling) {
  return cacheTexture(decodeBytes({bytes, size, extension, name}), name, sampling);
}

std::shared_ptr<const Texture> decodeDiffuseAlbedo(const EncodedImage* baseColour,
                                                   const EncodedImage& metallicRoughness,
                                                   float metallicFactor,
                                                   const TextureSampling& sampling) {
  const DecodedImage metal = decodeBytes(metallicRoughness);
  DecodedImage image;
  if (baseColour) {
    image = decodeBytes(*baseColour);
    linearize(image, baseColour->name);
  } else {
    image.width = metal.width;
    image.height = metal.height;
    image.rgba.assign(metal.rgba.size(), 1.0f);
  }
  // Metalness is the blue channel, stored linearly (glTF 2.0, "Metallic-Roughness Material").
  std::vector<float> metalness(std::size_t(metal.width) * metal.height);
  for (std::size_t i = 0; i < metalness.size(); ++i) metalness[i] = metal.rgba[i * 4 + 2];
  metalness = resampled(std::move(metalness), metal.width, metal.height, image.width, image.height,
                        metallicRoughness.name);
  for (std::size_t i = 0; i < metalness.size(); ++i) {
    const float diffuse = 1.0f - metallicFactor * std::clamp(metalness[i], 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c) image.rgba[i * 4 + std::size_t(c)] *= diffuse;
  }
  const std::string name =
      (baseColour ? baseColour->name + " with the metalness of " : "") + metallicRoughness.name;
  return cacheTexture(std::move(image), name, sampling);
}

std::int64_t textureCacheLimitBytes() {
  return std::int64_t(cacheLimitMB()) * 1024 * 1024;
}

std::int64_t textureCacheUsedBytes() {
  long long used = 0;
  textureSystem().imagecache()->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64,
                                             &used);
  return used;
}

} // namespace prtlight::io
