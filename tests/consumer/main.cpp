// A downstream program built against the installed package.
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lighting/lights.hpp>

#include <cstdio>

int main() {
  const prtlight::ShRgb l = prtlight::directionalLight(3, glm::dvec3(0, 1, 0));
  std::printf("%s", prtlight::io::coeffsToJson(l).c_str());
  // Draw a small sphere with both renderers to prove the GL and CPU targets link and run.
  prtlight::Scene scene;
  scene.meshes.push_back(prtlight::makeSphere(glm::vec3(0), 1.0f, 16));
  scene.environment = l;
  auto context = prtlight::gl::createContext(prtlight::gl::Backend::OSMesa);
  prtlight::gl::Renderer renderer(*context);
  const prtlight::Image a = renderer.render(scene, 32, 32),
                        b = prtlight::cpu_ref::render(scene, 32, 32);
  return l.coeffs.size() == 9 && a.width == 32 && b.width == 32 ? 0 : 1;
}
