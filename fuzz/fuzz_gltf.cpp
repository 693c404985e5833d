#include <prtlight/core/error.hpp>
#include <prtlight/io/scene_io.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Binary glTF starts with "glTF"; anything else is tried as JSON glTF.
  const bool binary =
      size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  const std::string path = prtlight::fuzz::scratchFile(binary ? ".glb" : ".gltf", data, size);
  try {
    (void)prtlight::io::loadGltf(path);
  } catch (const prtlight::Error&) {
  }
  return 0;
}
