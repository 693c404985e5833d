// The time-of-day figures of docs/relighting.md: the room with a skylight (testing::
// roomWithSkylight, its light and block kept) under a sky with a sun-like lobe that turns through
// 24 steps. One transfer bake (5^3 probes, order 3, 2 bounces, analytic gradients, limited after
// each relight) is relit per step and compared with a full re-bake under the turned sky, and the
// room lit through the relit volume (cpu_ref, per-pixel lookup) with the reference renderer in
// full mode (3 reflections) under the same sky; at every 6th step also the floor: the reference
// in full mode with its light band-limited to order 3 (a perfect order-3 probe at every point).
// Prints CSV; writes a strip of 6 steps (relit | reference) to OUT/time_of_day.png.
// Usage: prtlight_time_of_day_report [OUT] > docs/data/time_of_day.csv (about 10 minutes).
#include <prtlight/bake/bake.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/testing/fixtures.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

using namespace prtlight;

namespace {

using reference::Score;
using reference::score;

} // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "out/time_of_day";
  std::filesystem::create_directories(out);
  const Scene room = testing::roomWithSkylight();
  // A sun-like sky: a bright disc (half-angle 0.25 rad) over a blue ambient, at order 3.
  ShRgb sky = discLight(3, glm::normalize(glm::dvec3(0.3, 1.0, 0.2)), 0.25, glm::dvec3(40, 36, 30));
  sky += ambientLight(3, glm::dvec3(0.6, 0.8, 1.2));
  bake::BakeSettings settings;
  settings.grid.boundsMin = {-0.98, 0.02, -0.98};
  settings.grid.boundsMax = {0.98, 1.98, 0.98};
  settings.grid.dims = {5, 5, 5};
  settings.grid.order = 3;
  settings.faceSize = 16;
  settings.bounces = 2;
  settings.analyticGradients = true;
  const TransferVolume transfer = bake::bakeTransferVolume(room, settings, 3);
  const int size = 96, steps = 24;
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.2, 0.3, 1.0));
  reference::Settings rs;
  rs.mode = reference::Mode::Full;
  rs.bounces = settings.bounces + 1;
  rs.samplesPerPixel = 1024;
  std::printf("step,degrees,relit_vs_rebake,mean_ratio,relative_rms,floor_relative_rms\n");
  std::vector<Image> strip;
  float exposure = 0.0f;
  RadianceVolume relit;
  for (int step = 0; step < steps; ++step) {
    const double degrees = 360.0 * step / steps;
    const ShRgb turned =
        rotate(sky, glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), axis)));
    relight(transfer, turned, relit);
    limitGradients(relit);
    Scene lit = room;
    lit.environment = turned;
    RadianceVolume rebaked = bake::bakeVolume(lit, settings, 0, settings.grid.probeCount());
    limitGradients(rebaked);
    Scene throughVolume = lit;
    throughVolume.environment = ShRgb();
    throughVolume.sphericalLights.clear();
    throughVolume.lightingVolume = std::make_shared<RadianceVolume>(relit);
    const Image image = cpu_ref::render(throughVolume, size, size);
    rs.seed = std::uint64_t(step + 1);
    rs.bandLimit = 0;
    const reference::Result truth = reference::render(lit, size, size, rs);
    const Score s = score(image, truth);
    double floorRms = std::nan("");
    if (step % 6 == 0) {
      rs.bandLimit = 3;
      const reference::Result perfect = reference::render(lit, size, size, rs);
      floorRms = score(perfect.image, truth, &perfect.standardError).relativeRms;
      if (exposure == 0.0f) exposure = float(0.4 / std::max(1e-6, truth.meanRadiance));
      Image pair(2 * size + 2, size);
      std::fill(pair.rgb.begin(), pair.rgb.end(), 1.0f);
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
          for (int c = 0; c < 3; ++c) {
            pair.pixel(x, y)[c] = exposure * image.pixel(x, y)[c];
            pair.pixel(size + 2 + x, y)[c] = exposure * truth.image.pixel(x, y)[c];
          }
      strip.push_back(pair);
    }
    std::printf("%d,%.1f,%.3g,%.4f,%.4f,%.4f\n", step, degrees,
                maxRelativeDifference(relit, rebaked), s.brightnessRatio, s.relativeRms, floorRms);
    std::fflush(stdout);
  }
  const int w = strip.front().width, h = strip.front().height;
  Image all(w, int(strip.size()) * (h + 2));
  std::fill(all.rgb.begin(), all.rgb.end(), 1.0f);
  for (std::size_t k = 0; k < strip.size(); ++k)
    for (int y = 0; y < h; ++y)
      std::copy(strip[k].pixel(0, y), strip[k].pixel(0, y) + 3 * w,
                all.pixel(0, int(k) * (h + 2) + y));
  io::saveImage((out / "time_of_day.png").string(), all);
}
