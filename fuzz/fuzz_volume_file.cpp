#include <prtlight/core/error.hpp>
#include <prtlight/io/volume_file.hpp>

#include "fuzz_common.hpp"

#include <cstring>

#ifndef PRTLIGHT_FUZZ_REPLAY
// Structure-aware: almost no random mutation keeps the trailing FNV-1a checksum valid, so without
// this the fuzzer tests the rejection and little else. After libFuzzer's own mutation, 15 of 16
// inputs get their checksum recomputed (the file format's definition, docs/volume.md), so the
// header and payload checks and the lookups behind them see the mutated bytes; the 16th keeps its
// bytes, so the checksum rejection stays covered.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize);

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t maxSize, unsigned int seed) {
  size = LLVMFuzzerMutate(data, size, maxSize);
  if (size < 16 || seed % 16 == 0) return size;
  std::uint64_t h = 1469598103934665603ull; // FNV-1a 64 offset basis and prime
  for (std::size_t i = 0; i + 8 < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
  std::memcpy(data + size - 8, &h, 8);
  return size;
}
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prtlight::fuzz::scratchFile(".vol", data, size);
  // readVolume allocates the whole grid a header names, even for a shard of a few probes (up to
  // the documented 8 GB limit, checkGrid): a legitimate allocation that only outgrows libFuzzer's
  // 4 GB malloc limit. Such headers are parsed by inspectVolume and MappedVolume below instead.
  constexpr double kHarnessGridBytes = 256.0 * (1 << 20);
  try {
    const prtlight::io::VolumeFileInfo info = prtlight::io::inspectVolume(path);
    const auto& g = info.grid;
    if (double(g.probeCount()) * g.order * g.order * 12 * 4 <= kHarnessGridBytes)
      (void)prtlight::io::readVolume(path);
  } catch (const prtlight::Error&) {
  }
  // The mapped reader validates the same way and then reads in place: look up at a few points.
  try {
    const prtlight::io::MappedVolume mapped(path);
    float out[3 * 64 * 64];
    const auto& g = mapped.view().grid;
    if (std::size_t(g.order) * g.order * 3 <= sizeof out / sizeof out[0])
      for (double t : {-1.0, 0.25, 0.5, 2.0})
        prtlight::lookup(mapped.view(), g.boundsMin + t * (g.boundsMax - g.boundsMin),
                         prtlight::LookupMode::Trilinear, out);
  } catch (const prtlight::Error&) {
  }
  return 0;
}
