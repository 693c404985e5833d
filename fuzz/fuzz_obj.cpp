#include <prtlight/core/error.hpp>
#include <prtlight/io/scene_io.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prtlight::fuzz::scratchFile(".obj", data, size);
  try {
    (void)prtlight::io::loadObj(path);
  } catch (const prtlight::Error&) {
  }
  return 0;
}
