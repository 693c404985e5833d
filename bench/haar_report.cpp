// Writes the Haar vs SH comparison of docs/haar.md as CSV on stdout: for each blender-data map,
// face size and K, the K-term Haar approximation (area-weighted, per channel) against SH with
// about K coefficients (order round(sqrt(K))), on the map's relative L2 error and the irradiance
// error (mean over 64 normals, relative to the mean irradiance, brute force on the face texels).
// Also the dominant-light split: order-3 irradiance error with and without the extracted sun.
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/lighting/sun.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

using namespace prtlight;

namespace {

double lum(const glm::dvec3& v) {
  return 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z;
}

std::vector<glm::dvec3> fibonacci(int n) {
  std::vector<glm::dvec3> d;
  const double g = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n, s = std::sqrt(1.0 - z * z);
    d.push_back({s * std::cos(g * k), z, s * std::sin(g * k)});
  }
  return d;
}

} // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "/usr/share/blender/datafiles/studiolights/world";
  const char* maps[] = {"city",  "courtyard", "forest",  "interior",
                        "night", "studio",    "sunrise", "sunset"};
  const auto normals = fibonacci(64);
  std::printf("map,face,k,haar_map_rel_l2,sh_order,sh_map_rel_l2,haar_irr_err,sh_irr_err\n");
  for (const char* name : maps) {
    const Image map = io::loadImage(dir + "/" + name + ".exr");
    for (int face : {32, 64}) {
      const CubeMap cube = resampleToCube(map, face);
      std::vector<double> truth;
      double mean = 0;
      for (const auto& n : normals)
        truth.push_back(lum(cubeIrradiance(cube, n))), mean += truth.back() / normals.size();
      for (std::size_t k : {10, 100, 1000}) {
        HaarCube h = haarTransform(cube);
        keepLargest(h, k);
        const CubeMap approx = haarReconstruct(h);
        const int order = std::max(1, int(std::lround(std::sqrt(double(k)))));
        const ShRgb sh = projectCubeMap(cube, order);
        const CubeMap shMap =
            cubeMapFromFunction(face, [&](const glm::dvec3& d) { return evalSh(sh, d); });
        double haarErr = 0, shErr = 0;
        for (std::size_t i = 0; i < normals.size(); ++i) {
          haarErr += std::abs(lum(cubeIrradiance(approx, normals[i])) - truth[i]) / normals.size();
          shErr += std::abs(lum(evalIrradiance(sh, normals[i])) - truth[i]) / normals.size();
        }
        std::printf("%s,%d,%zu,%.5f,%d,%.5f,%.5f,%.5f\n", name, face, k,
                    relativeL2Error(cube, approx), order, relativeL2Error(cube, shMap),
                    haarErr / mean, shErr / mean);
        std::fflush(stdout);
      }
    }
  }
  // Dominant light: order-3 irradiance with and without the extracted sun, brute force on the map.
  std::printf("\nmap,sh3_irr_err,sh3_plus_sun_irr_err,sun_half_angle,sun_solid_angle\n");
  for (const char* name : maps) {
    const Image map = io::loadImage(dir + "/" + name + ".exr");
    std::vector<double> truth;
    double mean = 0;
    for (const auto& n : normals) {
      const double e = lum(latLongIrradiance(map, n));
      truth.push_back(e);
      mean += e / normals.size();
    }
    const ShRgb sh = projectLatLong(map, 3);
    const SunSplit split = extractSun(map);
    const ShRgb res = projectLatLong(split.residual, 3);
    const ShRgb disc = discLight(48, split.sun.direction, split.sun.halfAngle, split.sun.radiance);
    double e0 = 0, e1 = 0;
    for (std::size_t i = 0; i < normals.size(); ++i) {
      e0 += std::abs(lum(evalIrradiance(sh, normals[i])) - truth[i]) / normals.size();
      e1 += std::abs(lum(evalIrradiance(res, normals[i]) + evalIrradiance(disc, normals[i])) -
                     truth[i]) /
            normals.size();
    }
    std::printf("%s,%.5f,%.5f,%.5f,%.6f\n", name, e0 / mean, e1 / mean, split.sun.halfAngle,
                split.sun.solidAngle);
  }
  return 0;
}
