#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte picks the container OpenImageIO is asked to read; the rest is the file.
  if (size < 1) return 0;
  static const char* extensions[] = {".exr", ".hdr", ".png", ".tif"};
  const std::string path = prtlight::fuzz::scratchFile(extensions[data[0] % 4], data + 1, size - 1);
  try {
    const prtlight::io::EnvMap env = prtlight::io::loadEnvMap(path);
    prtlight::ProjectOptions opt;
    opt.skipNonFinite = true;
    if (env.layout == prtlight::io::EnvLayout::LatLong)
      (void)prtlight::projectLatLong(env.latLong, 2, opt);
    else
      (void)prtlight::projectCubeMap(env.cube, 2, opt);
  } catch (const prtlight::Error&) {
  }
  // The streamed path reads the same bytes through scanline bands (tiny bands: many reads).
  try {
    prtlight::ProjectOptions opt;
    opt.skipNonFinite = true;
    (void)prtlight::io::projectLatLongFile(path, 2, opt, 64);
  } catch (const prtlight::Error&) {
  }
  return 0;
}
