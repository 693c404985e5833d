// The shadowed-relighting tables of docs/haar.md, as CSV on stdout: the Stanford bunny on a floor,
// transfer vectors for ~500 of its vertices (every 70th), relit under the 8 blender-data maps
// turned by 0 and 90 degrees about +Y, in Haar (faces 32 and 64, K = 10, 100, 1000) and SH
// (orders 3, 10, 32: about K coefficients), against bake::ShadowedReference (face 128 visibility,
// full-resolution map). Then the relit flicker of one map through 360 one-degree steps, with and
// without pre-blur. Usage: prtlight_relight_report > docs/data/relight_report.csv
#include <prtlight/bake/transfer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/testing/fixtures.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

using namespace prtlight;
using prtlight::testing::relativeRms;

namespace {

glm::dmat3 yaw(double degrees) {
  return glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::dvec3(0, 1, 0)));
}

} // namespace

int main() {
  const auto start = std::chrono::steady_clock::now();
  Scene scene;
  Mesh bunny = io::loadObj("/usr/share/glmark2/models/bunny.obj");
  const Mesh floor = testing::floorBelow(bunny);
  scene.meshes = {bunny, floor};
  const bake::RayScene rays(scene);
  std::vector<glm::vec3> pos, nrm;
  for (std::size_t v = 0; v < bunny.positions.size(); v += 70) {
    pos.push_back(bunny.positions[v]);
    nrm.push_back(bunny.normals[v]);
  }
  std::fprintf(stderr, "%zu vertices\n", pos.size());
  bake::TransferSettings s32;
  s32.shOrder = 32;
  s32.faceSize = 32;
  const bake::VertexTransfer t32 = bake::computeTransfer(rays, pos, nrm, s32);
  bake::TransferSettings s64;
  s64.shOrder = 0;
  s64.faceSize = 64;
  const bake::VertexTransfer t64 = bake::computeTransfer(rays, pos, nrm, s64);
  const bake::ShadowedReference reference(rays, pos, nrm, 128);
  std::fprintf(stderr, "transfer + reference visibility: %.1f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());

  std::printf("map,rotation_deg,basis,face,k,relit_relative_rms\n");
  const char* maps[] = {"city",  "courtyard", "forest",  "interior",
                        "night", "studio",    "sunrise", "sunset"};
  for (const char* name : maps) {
    const Image map = io::loadImage(
        std::string("/usr/share/blender/datafiles/studiolights/world/") + name + ".exr");
    const ShRgb sh32 = projectLatLong(map, 32);
    const CubeMap cube32 = resampleToCube(map, 32), cube64 = resampleToCube(map, 64);
    for (double deg : {0.0, 90.0}) {
      const glm::dmat3 R = yaw(deg);
      const auto truth = reference.irradiance(map, R);
      const ShRgb light = rotate(sh32, R);
      for (int order : {3, 10, 32})
        std::printf("%s,%g,sh,0,%d,%.5f\n", name, deg, order * order,
                    relativeRms(bake::relightSh(t32, withOrder(light, order)), truth));
      for (int face : {32, 64}) {
        const CubeMap turned = rotateCubeMap(face == 32 ? cube32 : cube64, R);
        for (std::size_t k : {std::size_t(10), std::size_t(100), std::size_t(1000)})
          std::printf("%s,%g,haar,%d,%zu,%.5f\n", name, deg, face, k,
                      relativeRms(bake::relightHaar(face == 32 ? t32 : t64,
                                                    bake::sparseHaarLight(turned, k)),
                                  truth));
      }
    }
    std::fflush(stdout);
  }

  // Relit flicker: 360 steps of one degree, Haar face 32 with K = 100. "excess" is the frame to
  // frame change of the error (approximation minus reference), relative to the reference's RMS.
  std::printf(
      "\nflicker_map,blur_rad,k,mean_excess_change,max_excess_change,mean_reference_change\n");
  const Image map = io::loadImage("/usr/share/blender/datafiles/studiolights/world/sunrise.exr");
  const CubeMap cube = resampleToCube(map, 32);
  for (double blur : {0.0, 0.03, 0.06}) {
    std::vector<glm::vec3> prevError, prevTruth;
    double sumExcess = 0, maxExcess = 0, sumRef = 0;
    for (int step = 0; step <= 360; ++step) {
      const glm::dmat3 R = yaw(step);
      const auto truth = reference.irradiance(map, R);
      const auto relit =
          bake::relightHaar(t32, bake::sparseHaarLight(rotateCubeMap(cube, R, blur), 100));
      std::vector<glm::vec3> err(relit.size());
      double rms = 0;
      for (std::size_t v = 0; v < relit.size(); ++v) {
        err[v] = relit[v] - truth[v];
        rms += glm::dot(glm::dvec3(truth[v]), glm::dvec3(truth[v]));
      }
      rms = std::sqrt(rms / double(relit.size()));
      if (step > 0) {
        double de = 0, dt = 0;
        for (std::size_t v = 0; v < relit.size(); ++v) {
          const glm::dvec3 a = glm::dvec3(err[v] - prevError[v]),
                           b = glm::dvec3(truth[v] - prevTruth[v]);
          de += glm::dot(a, a), dt += glm::dot(b, b);
        }
        const double excess = std::sqrt(de / double(relit.size())) / rms;
        sumExcess += excess, maxExcess = std::max(maxExcess, excess);
        sumRef += std::sqrt(dt / double(relit.size())) / rms;
      }
      prevError = err, prevTruth = truth;
    }
    std::printf("sunrise,%g,100,%.5f,%.5f,%.5f\n", blur, sumExcess / 360, maxExcess, sumRef / 360);
  }
  std::fprintf(stderr, "total %.1f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}
