#include "scene_file.hpp"

#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/reference/renderer.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "demo_parts.hpp"

namespace prtlight::demo {

namespace {

glm::dvec3 meanOver(const Image& img, const std::vector<int>& material) {
  glm::dvec3 sum(0.0);
  std::size_t n = 0;
  for (std::size_t i = 0; i < material.size(); ++i) {
    if (material[i] < 0) continue;
    sum += glm::dvec3(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
    ++n;
  }
  return n ? sum / double(n) : sum;
}

double luminance(const glm::dvec3& c) {
  return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

} // namespace

int runSceneFile(const std::filesystem::path& outDir, const std::string& scenePath) {
  const auto start = Clock::now();
  nlohmann::json report;
  report["scene"] = scenePath;
  const Scene scene = io::loadScene(scenePath);
  for (const std::string& w : scene.loadWarnings)
    std::fprintf(stderr, "prtlight_demo: warning: %s\n", w.c_str());
  if (!scene.volume) throw Error("\"" + scenePath + "\" has no \"volume\" section to bake");
  // The spherical lights are drawn per pixel (unshadowed, as the renderer's lights are), the
  // sky and every bounce come from the volume.
  Scene baked = scene;
  for (SphericalLightSource& l : baked.sphericalLights) l.inProbes = false;
  bake::BakeSettings settings;
  settings.grid = *scene.volume;
  settings.faceSize = 32;
  settings.bounces = 8;
  settings.analyticGradients = true;
  settings.content = VolumeContent::SkyAndIndirect;
  auto t = Clock::now();
  auto volume = std::make_shared<RadianceVolume>(
      bake::bakeVolume(baked, settings, 0, settings.grid.probeCount()));
  report["seconds_bake"] = seconds(t);
  report["probes"] = settings.grid.probeCount();
  io::writeVolume((outDir / "scene.vol").string(), *volume);

  const int width = 320, height = 240;
  t = Clock::now();
  reference::Settings truthSettings;
  truthSettings.mode = reference::Mode::Full;
  truthSettings.samplesPerPixel = 256;
  truthSettings.bounces = 12;
  const reference::Result truth = reference::render(scene, width, height, truthSettings);
  report["seconds_reference"] = seconds(t);
  const cpu_ref::GBuffer gb = cpu_ref::rasterize(scene, width, height);

  std::string log;
  auto context = gl::createContext(gl::Backend::Auto, &log);
  std::fputs(log.c_str(), stderr);
  report["backend"] = context->description();
  gl::Renderer renderer(*context);
  renderer.setScene(litThroughVolume(baked, volume));
  t = Clock::now();
  const Image img = renderer.renderFrame(width, height);
  report["render_ms"] = 1e3 * seconds(t);

  const glm::dvec3 got = meanOver(img, gb.material), want = meanOver(truth.image, gb.material);
  Image plusNoise = truth.image; // the reference's own error, as a relative RMS like the image's
  for (std::size_t i = 0; i < plusNoise.rgb.size(); ++i)
    plusNoise.rgb[i] += truth.standardError.rgb[i];
  const double rms = relativeRms(img, truth.image, gb.material),
               noise = relativeRms(plusNoise, truth.image, gb.material);
  report["mean_ratio_rgb"] = {got.x / want.x, got.y / want.y, got.z / want.z};
  report["mean_ratio_luminance"] = luminance(got) / luminance(want);
  report["relative_rms"] = rms;
  report["reference_relative_noise"] = noise;
  report["reference"] = {{"samples_per_pixel", truthSettings.samplesPerPixel},
                         {"bounces", truthSettings.bounces}};
  const float exposure = exposureFor(truth.image, &gb.material);
  io::saveImage((outDir / "scene.exr").string(), img);
  io::saveImage((outDir / "scene.png").string(), scaled(img, exposure));
  io::saveImage((outDir / "scene_reference.exr").string(), truth.image);
  io::saveImage((outDir / "scene_reference.png").string(), scaled(truth.image, exposure));
  report["seconds_total"] = seconds(start);
  io::saveText((outDir / "scene.json").string(), report.dump(2) + "\n");
  std::printf("%s: bake %.1f s (%zu probes), reference %.1f s, GL frame %.1f ms on %s\n",
              scenePath.c_str(), report["seconds_bake"].get<double>(), settings.grid.probeCount(),
              report["seconds_reference"].get<double>(), report["render_ms"].get<double>(),
              context->description().c_str());
  std::printf("through the volume vs the reference: mean %+.1f %% (luminance; R %+.1f, G %+.1f, B "
              "%+.1f), relative RMS %.1f %% (reference noise %.1f %%); wrote %s/scene.*\n",
              100 * (luminance(got) / luminance(want) - 1), 100 * (got.x / want.x - 1),
              100 * (got.y / want.y - 1), 100 * (got.z / want.z - 1), 100 * rms, 100 * noise,
              outDir.string().c_str());
  return 0;
}

} // namespace prtlight::demo
