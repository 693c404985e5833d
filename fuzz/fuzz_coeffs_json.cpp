#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>

#include <string>

// The whole coefficient file, with its keys: "sun", "lights" and their fields, unknown and
// duplicate keys (refused), as every command that reads coefficients sees it.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const prtlight::io::CoeffsFile f =
        prtlight::io::coeffsFileFromJson(std::string(reinterpret_cast<const char*>(data), size));
    (void)prtlight::io::coeffsToJson(f); // what was read must write back
  } catch (const prtlight::Error&) {
  }
  return 0;
}
