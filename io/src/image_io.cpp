#include <prtlight/io/image_io.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/io/safe_write.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "oiio_open.hpp"

namespace prtlight::io {

namespace fs = std::filesystem;

namespace {

float linearToSrgb(float v) {
  v = std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

} // namespace

namespace {

std::unique_ptr<OIIO::ImageInput> openInput(const std::string& path) {
  std::error_code ec;
  requireRegularFile(path, "");
  if (fs::file_size(path, ec) == 0) throw Error("cannot read \"" + path + "\": the file is empty");
  std::string why;
  auto in = detail::openImageInput(path, nullptr, why);
  if (!in) {
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error("cannot read image \"" + path + "\": " + (why.empty() ? "unknown format" : why));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw Error("image \"" + path + "\" has no pixels");
  return in;
}

} // namespace

ImageInfo inspectImage(const std::string& path) {
  const auto in = openInput(path);
  return {in->spec().width, in->spec().height, in->spec().nchannels};
}

ShRgb projectLatLongFile(const std::string& path, int order, const ProjectOptions& options,
                         std::size_t bandBytes, const std::function<void(double)>& progress) {
  const auto in = openInput(path);
  const OIIO::ImageSpec& spec = in->spec();
  const int w = spec.width, h = spec.height, nch = spec.nchannels;
  if (std::int64_t(w) != 2 * std::int64_t(h))
    throw Error("\"" + path + "\" is " + std::to_string(w) + "x" + std::to_string(h) +
                ", not a 2:1 lat-long map");
  LatLongStream stream(w, h, order, options);
  const std::size_t rowBytes = std::size_t(w) * std::max(nch, 3) * sizeof(float);
  const int align = LatLongStream::kRowAlignment;
  const int band = int(std::clamp<std::size_t>(bandBytes / rowBytes / align, 1,
                                               std::size_t(h + align - 1) / align)) *
                   align;
  std::vector<float> raw(std::size_t(band) * w * nch), rgb(std::size_t(band) * w * 3);
  for (int y = 0; y < h; y += band) {
    const int rows = std::min(band, h - y);
    if (!in->read_scanlines(0, 0, y, y + rows, 0, 0, nch, OIIO::TypeDesc::FLOAT, raw.data())) {
      std::string why = in->geterror();
      std::replace(why.begin(), why.end(), '\n', ' ');
      throw Error("cannot read image \"" + path + "\": " + (why.empty() ? "corrupt data" : why));
    }
    for (std::size_t i = 0; i < std::size_t(rows) * w; ++i)
      for (int c = 0; c < 3; ++c) rgb[3 * i + c] = raw[i * nch + std::min(c, nch >= 3 ? c : 0)];
    stream.addRows(y, rows, rgb.data());
    if (progress) progress(double(y + rows) / h);
  }
  return stream.finish();
}

Image loadImage(const std::string& path) {
  auto in = openInput(path);
  const OIIO::ImageSpec& spec = in->spec();
  const int w = spec.width, h = spec.height, nch = spec.nchannels;
  // Refuse images whose float copy would not fit comfortably, before allocating it.
  constexpr double kMaxImageBytes = 4.0 * (1ull << 30);
  const double bytes = double(w) * h * std::max(nch, 3) * sizeof(float);
  if (bytes > kMaxImageBytes)
    throw Error("image \"" + path + "\" is " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                std::to_string(nch) + ": " + std::to_string(bytes / (1ull << 30)) +
                " GiB as float, over the 4 GiB limit");
  std::vector<float> pixels(std::size_t(w) * h * nch);
  if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, pixels.data())) {
    std::string why = in->geterror();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error("cannot read image \"" + path + "\": " + (why.empty() ? "corrupt data" : why));
  }
  in->close();
  Image img(w, h);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * i + c] = pixels[i * nch + std::min(c, nch >= 3 ? c : 0)];
  return img;
}

namespace {

// The lower-case extension of an image output, or an Error when saveImage cannot write it.
std::string imageExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".exr" && ext != ".hdr" &&
      ext != ".tif" && ext != ".tiff")
    throw Error("cannot write \"" + path + "\": use .exr, .hdr, .tif, .png or .jpg");
  return ext;
}

} // namespace

void checkImageOutputPath(const std::string& path, const std::string& what) {
  try {
    imageExtension(path);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  checkOutputPath(path, what);
}

void saveImage(const std::string& path, const Image& image) {
  const std::vector<unsigned char> encoded = encodeImage(path, image);
  saveBytes(path, encoded.data(), encoded.size());
}

std::vector<unsigned char> encodeImage(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw Error("cannot save an empty image");
  const std::string ext = imageExtension(path);
  const bool eightBit = ext == ".png" || ext == ".jpg" || ext == ".jpeg";
  // Encoded in memory, then written by saveBytes: the codecs never touch the file system, so a
  // full disk cannot leave a truncated PNG in place of the old file (libpng does not report the
  // failed write) or end the process inside libjpeg.
  auto out = OIIO::ImageOutput::create(path);
  if (!out || !out->supports("ioproxy"))
    throw Error("cannot write \"" + path + "\": " + OIIO::geterror());
  std::vector<unsigned char> encoded;
  OIIO::Filesystem::IOVecOutput memory(encoded);
  out->set_ioproxy(&memory);
  OIIO::ImageSpec spec(image.width, image.height, 3,
                       eightBit ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
  bool ok = out->open(path, spec);
  if (ok) {
    if (eightBit) {
      std::vector<unsigned char> bytes(image.rgb.size());
      for (std::size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = (unsigned char)std::lround(255.0f * linearToSrgb(image.rgb[i]));
      ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    } else {
      ok = out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data());
    }
    ok = out->close() && ok;
  }
  if (!ok || encoded.empty()) {
    std::string why = out->geterror();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error("cannot write \"" + path + "\": " + (why.empty() ? "encoding failed" : why));
  }
  return encoded;
}

const char* envLayoutName(EnvLayout layout) {
  switch (layout) {
  case EnvLayout::LatLong:
    return "lat-long";
  case EnvLayout::HorizontalCross:
    return "horizontal-cross";
  case EnvLayout::VerticalCross:
    return "vertical-cross";
  case EnvLayout::Faces:
    return "six-faces";
  }
  return "?";
}

namespace {

struct CrossSlot {
  int face, col, row;
  bool turned; // turned 180 degrees in the cross
};

const CrossSlot kHorizontal[6] = {{kPosX, 2, 1, false}, {kNegX, 0, 1, false}, {kPosY, 1, 0, false},
                                  {kNegY, 1, 2, false}, {kPosZ, 1, 1, false}, {kNegZ, 3, 1, false}};
const CrossSlot kVertical[6] = {{kPosX, 2, 1, false}, {kNegX, 0, 1, false}, {kPosY, 1, 0, false},
                                {kNegY, 1, 2, false}, {kPosZ, 1, 1, false}, {kNegZ, 1, 3, true}};

const CrossSlot* slotsFor(EnvLayout layout) {
  if (layout == EnvLayout::HorizontalCross) return kHorizontal;
  if (layout == EnvLayout::VerticalCross) return kVertical;
  throw Error("not a cross layout");
}

} // namespace

CubeMap cubeFromCross(const Image& cross, EnvLayout layout) {
  const CrossSlot* slots = slotsFor(layout);
  const bool horizontal = layout == EnvLayout::HorizontalCross;
  const int size = horizontal ? cross.width / 4 : cross.width / 3;
  if (size <= 0 || cross.width != size * (horizontal ? 4 : 3) ||
      cross.height != size * (horizontal ? 3 : 4))
    throw Error(std::string("image of ") + std::to_string(cross.width) + "x" +
                std::to_string(cross.height) + " is not a " + envLayoutName(layout));
  CubeMap cube;
  cube.size = size;
  for (int k = 0; k < 6; ++k) {
    const CrossSlot& s = slots[k];
    Image& f = cube.faces[s.face];
    f = Image(size, size);
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        const int si = s.turned ? size - 1 - i : i, sj = s.turned ? size - 1 - j : j;
        const float* p = cross.pixel(s.col * size + si, s.row * size + sj);
        std::copy(p, p + 3, f.pixel(i, j));
      }
  }
  return cube;
}

Image crossFromCube(const CubeMap& cube, EnvLayout layout) {
  checkCubeMap(cube);
  const CrossSlot* slots = slotsFor(layout);
  const bool horizontal = layout == EnvLayout::HorizontalCross;
  const int size = cube.size;
  Image cross(size * (horizontal ? 4 : 3), size * (horizontal ? 3 : 4));
  for (int k = 0; k < 6; ++k) {
    const CrossSlot& s = slots[k];
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        const int si = s.turned ? size - 1 - i : i, sj = s.turned ? size - 1 - j : j;
        const float* p = cube.faces[s.face].pixel(i, j);
        std::copy(p, p + 3, cross.pixel(s.col * size + si, s.row * size + sj));
      }
  }
  return cross;
}

EnvMap loadEnvMap(const std::string& spec) {
  EnvMap env;
  if (spec.find(',') != std::string::npos) {
    std::vector<std::string> paths;
    std::stringstream ss(spec);
    for (std::string p; std::getline(ss, p, ',');) paths.push_back(p);
    if (paths.size() != 6)
      throw Error("a cube map needs six comma-separated face files (+X,-X,+Y,-Y,+Z,-Z), got " +
                  std::to_string(paths.size()));
    env.layout = EnvLayout::Faces;
    for (int f = 0; f < 6; ++f) env.cube.faces[f] = loadImage(paths[f]);
    env.cube.size = env.cube.faces[0].width;
    for (int f = 0; f < 6; ++f)
      if (env.cube.faces[f].width != env.cube.size || env.cube.faces[f].height != env.cube.size)
        throw Error("cube face \"" + paths[f] + "\" is not square or differs in size from +X");
    return env;
  }
  Image img = loadImage(spec);
  if (img.width == 2 * img.height) {
    env.layout = EnvLayout::LatLong;
    env.latLong = std::move(img);
  } else if (img.width * 3 == img.height * 4) {
    env.layout = EnvLayout::HorizontalCross;
    env.cube = cubeFromCross(img, env.layout);
  } else if (img.width * 4 == img.height * 3) {
    env.layout = EnvLayout::VerticalCross;
    env.cube = cubeFromCross(img, env.layout);
  } else {
    throw Error("\"" + spec + "\" is " + std::to_string(img.width) + "x" +
                std::to_string(img.height) +
                ": expected a 2:1 lat-long map, a 4:3 or 3:4 cross, or six face files");
  }
  return env;
}

ShRgb projectEnvMap(const EnvMap& env, int order, const ProjectOptions& options) {
  return env.layout == EnvLayout::LatLong ? projectLatLong(env.latLong, order, options)
                                          : projectCubeMap(env.cube, order, options);
}

} // namespace prtlight::io
