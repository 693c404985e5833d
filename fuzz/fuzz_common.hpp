#pragma once
// Helpers for the libFuzzer targets: inputs that the library reads from files go through a
// per-process scratch file.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include <unistd.h>

namespace prtlight::fuzz {

inline std::string scratchFile(const char* extension, const std::uint8_t* data, std::size_t size) {
  const std::string path = "/tmp/prtlight-fuzz-" + std::to_string(getpid()) + extension;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

} // namespace prtlight::fuzz
