#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const prtlight::ShRgb c =
        prtlight::io::coeffsFromJson(std::string(reinterpret_cast<const char*>(data), size));
    (void)prtlight::io::coeffsToJson(c); // what was read must write back
  } catch (const prtlight::Error&) {
  }
  return 0;
}
