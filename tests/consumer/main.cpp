// A downstream program built against the installed package.
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lights.hpp>

#include <cstdio>

int main() {
  const prtlight::ShRgb l = prtlight::directionalLight(3, glm::dvec3(0, 1, 0));
  std::printf("%s", prtlight::io::coeffsToJson(l).c_str());
  return l.coeffs.size() == 9 ? 0 : 1;
}
