#pragma once
// Image and environment-map files through OpenImageIO (any format it reads: EXR, HDR, PNG, ...).
#include <functional>
#include <string>

#include <prtlight/core/image.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::io {

// Reads any OpenImageIO image as linear RGB float (grey is replicated, alpha dropped). Throws
// Error naming the file for a missing, empty or unreadable file.
Image loadImage(const std::string& path);
struct ImageInfo {
  int width = 0, height = 0, channels = 0;
};
// The size of an image file without reading its pixels (throws Error as loadImage does).
ImageInfo inspectImage(const std::string& path);

// Projects a lat-long file to SH reading bands of scanlines (about bandBytes of float pixels at a
// time) through LatLongStream, so maps over loadImage's 4 GiB limit work in bounded memory; the
// result has the same bits as projectLatLong(loadImage(path)).
// `progress`, when given, is called with the fraction of rows projected after each band.
ShRgb projectLatLongFile(const std::string& path, int order, const ProjectOptions& options = {},
                         std::size_t bandBytes = std::size_t(256) << 20,
                         const std::function<void(double)>& progress = {});

// Writes by extension: .exr/.hdr/.tif as float; .png/.jpg as 8-bit with the sRGB transfer curve
// after clamping to [0, 1] (a preview: scale first if needed). Encoded in memory, then written by
// saveBytes (safe_write.hpp), so an existing file is never left half-written.
void saveImage(const std::string& path, const Image& image);
// The bytes saveImage would write (for io::saveAll: several outputs, all or none).
std::vector<unsigned char> encodeImage(const std::string& path, const Image& image);
// Before the work: the extension is one saveImage writes, and checkOutputPath holds. Error names
// `what` ("-o", "--error-output").
void checkImageOutputPath(const std::string& path, const std::string& what);

enum class EnvLayout { LatLong, HorizontalCross, VerticalCross, Faces };
const char* envLayoutName(EnvLayout layout);

struct EnvMap {
  EnvLayout layout = EnvLayout::LatLong;
  Image latLong; // when layout == LatLong
  CubeMap cube;  // otherwise
};

// Cross layouts (faces are size x size):
//   horizontal 4x3:  . +Y .  .        vertical 3x4:  . +Y .
//                   -X +Z +X -Z                     -X +Z +X
//                    . -Y .  .                       . -Y .
//                                                    . -Z .   (-Z turned 180 degrees)
// Each face is cut out as it stands (GL orientation, first row t = 0), except -Z in the vertical
// cross, which is turned by 180 degrees.
CubeMap cubeFromCross(const Image& cross, EnvLayout layout);
Image crossFromCube(const CubeMap& cube, EnvLayout layout); // the inverse, for tests and tools

// Loads an environment map. `spec` is one file, or six comma-separated face files in the order
// +X,-X,+Y,-Y,+Z,-Z. A single file is lat-long when its aspect is 2:1, a horizontal cross at 4:3
// and a vertical cross at 3:4; anything else is an error.
EnvMap loadEnvMap(const std::string& spec);
// Projects a map in any layout (lat-long, cross, six faces) to radiance SH of `order`.
ShRgb projectEnvMap(const EnvMap& env, int order, const ProjectOptions& options = {});

} // namespace prtlight::io
