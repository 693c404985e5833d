#include <prtlight/core/error.hpp>
#include <prtlight/io/scene_io.hpp>

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    // Relative paths resolve into an empty folder: mesh and map files are missing, by design.
    (void)prtlight::io::parseScene(std::string(reinterpret_cast<const char*>(data), size),
                                   "/nonexistent", "fuzz");
  } catch (const prtlight::Error&) {
  }
  return 0;
}
