#include <prtlight/error.hpp>
#include <prtlight/io/volume_file.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prtlight::fuzz::scratchFile(".vol", data, size);
  try {
    (void)prtlight::io::readVolume(path);
  } catch (const prtlight::Error&) {
  }
  return 0;
}
