// The shadowed-relighting pictures of docs/haar.md: the whole Stanford bunny on a floor (every
// vertex) relit under sunrise.exr by SH transfer (order 10, 100 terms) and Haar transfer (face 16,
// K = 100 of 1,536), next to a ground truth (bake::ShadowedReference at face 32, full-resolution
// map) and unshadowed order-3 SH irradiance, all drawn by the GL renderer from per-vertex exit
// radiance. Usage: prtlight_relight_images OUT_DIR [MAP]. Prints each image's error.
#include <prtlight/bake/transfer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/image_diff.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

using namespace prtlight;

namespace {

double relativeRms(const Image& a, const Image& truth) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = double(a.rgb[i]) - truth.rgb[i];
    num += d * d;
    den += double(truth.rgb[i]) * truth.rgb[i];
  }
  return std::sqrt(num / den);
}

} // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "out/relight";
  const std::string mapPath =
      argc > 2 ? argv[2] : "/usr/share/blender/datafiles/studiolights/world/sunrise.exr";
  std::filesystem::create_directories(out);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  Scene scene = io::loadScene(PRTLIGHT_BENCH_SCENES "/bunny.json");
  scene.sphericalLights.clear();
  scene.environment = ShRgb();
  Mesh& bunny = scene.meshes[0];
  const Mesh floor = testing::floorBelow(bunny);
  Scene occluders = scene;
  occluders.meshes.push_back(floor);
  const bake::RayScene rays(occluders);
  const Image map = io::loadImage(mapPath);

  bake::TransferSettings ts;
  ts.shOrder = 10;
  ts.faceSize = 16;
  const bake::VertexTransfer transfer =
      bake::computeTransfer(rays, bunny.positions, bunny.normals, ts);
  std::printf("transfer for %zu vertices: %.1f s\n", bunny.positions.size(), elapsed());
  const bake::ShadowedReference reference(rays, bunny.positions, bunny.normals, 32);
  std::printf("reference visibility: %.1f s\n", elapsed());

  const glm::vec3 k = scene.materials[bunny.material].albedo / std::numbers::pi_v<float>;
  auto draw = [&](const std::vector<glm::vec3>& irradiance) {
    Scene s = scene;
    s.meshes[0].vertexRadiance.resize(irradiance.size());
    for (std::size_t v = 0; v < irradiance.size(); ++v)
      s.meshes[0].vertexRadiance[v] = k * glm::max(irradiance[v], glm::vec3(0.0f));
    auto context = gl::createContext(gl::Backend::Auto);
    gl::Renderer renderer(*context);
    return renderer.render(s, 320, 320);
  };
  const Image truth = draw(reference.irradiance(map, glm::dmat3(1.0)));
  const ShRgb sh = projectLatLong(map, 10);
  const Image shImage = draw(bake::relightSh(transfer, sh));
  const Image haarImage =
      draw(bake::relightHaar(transfer, bake::sparseHaarLight(resampleToCube(map, 16), 100)));
  std::vector<glm::vec3> unshadowed(bunny.positions.size());
  const ShRgb sh3 = withOrder(sh, 3);
  for (std::size_t v = 0; v < unshadowed.size(); ++v)
    unshadowed[v] = glm::vec3(evalIrradiance(sh3, glm::dvec3(glm::normalize(bunny.normals[v]))));
  const Image plain = draw(unshadowed);

  // Exposure: the ground truth's brightest 1 % at 0.9.
  std::vector<float> lum;
  for (std::size_t i = 0; i + 2 < truth.rgb.size(); i += 3)
    lum.push_back(0.2126f * truth.rgb[i] + 0.7152f * truth.rgb[i + 1] + 0.0722f * truth.rgb[i + 2]);
  std::nth_element(lum.begin(), lum.begin() + lum.size() * 99 / 100, lum.end());
  const float exposure = 0.9f / std::max(1e-6f, lum[lum.size() * 99 / 100]);
  const Image* panels[] = {&plain, &shImage, &haarImage, &truth};
  const char* names[] = {"unshadowed_sh3", "shadowed_sh10", "shadowed_haar100", "ground_truth"};
  Image strip(4 * 320 + 3 * 4, 320);
  std::fill(strip.rgb.begin(), strip.rgb.end(), 1.0f);
  for (int p = 0; p < 4; ++p) {
    Image e = *panels[p];
    for (float& v : e.rgb) v *= exposure;
    io::saveImage((out / (std::string(names[p]) + ".png")).string(), e);
    for (int y = 0; y < 320; ++y)
      std::copy(e.pixel(0, y), e.pixel(0, y) + 3 * 320, strip.pixel(p * 324, y));
    if (p < 3)
      std::printf("%-18s relative RMS vs ground truth %.2f %%\n", names[p],
                  100 * relativeRms(*panels[p], truth));
  }
  io::saveImage((out / "relight_figure.png").string(), strip);
  std::printf("total %.1f s; wrote %s\n", elapsed(), out.string().c_str());
}
