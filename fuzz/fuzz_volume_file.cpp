#include <prtlight/core/error.hpp>
#include <prtlight/io/volume_file.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prtlight::fuzz::scratchFile(".vol", data, size);
  try {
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
