// The README's main job (scripts/main-job.sh): the seed's "Varying Lighting" figure on the
// Stanford bunny. A room with a skylight open to a blender-data HDR sky, the bunny on the floor and
// two small spherical lights beside it. The radiance volume of the room is baked (Embree, one
// bounce, analytic gradients), then the bunny is drawn by the GL renderer (default
// backend: EGL or OSMesa) lit only by probe samples looked up in the volume: one sample at the
// bunny's centre, then eight at its bounding-box corners, each without and with gradients
// (Annen04). The ground truth is the reference renderer (prtlight::reference) at cpu_ref's
// G-buffer positions and normals. Writes
// out/*.png, out/*.exr and out/demo.json and out/demo_errors.csv, and prints timings and each
// image's error against the ground truth. `prtlight_demo OUT [SKY] --time-of-day` runs the time of
// day instead (time_of_day.hpp); `prtlight_demo OUT --scene FILE` a scene as authored
// (scene_file.hpp).
#include "core/internal/parallel_for.hpp"
#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/volume/volume.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "demo_parts.hpp"
#include "scene_file.hpp"
#include "time_of_day.hpp"

using namespace prtlight;
using namespace prtlight::demo;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    const auto flag = std::find(args.begin(), args.end(), "--time-of-day");
    const bool timeOfDay = flag != args.end();
    if (timeOfDay) args.erase(flag);
    std::string sceneFile;
    if (const auto s = std::find(args.begin(), args.end(), "--scene"); s != args.end()) {
      if (s + 1 == args.end()) throw Error("--scene needs a scene file");
      sceneFile = *(s + 1);
      args.erase(s, s + 2);
    }
    if (args.size() > 2)
      throw Error("usage: prtlight_demo [OUT] [SKY.exr] [--time-of-day | --scene FILE]");
    const fs::path outDir = !args.empty() ? args[0] : "out";
    if (!sceneFile.empty()) {
      fs::create_directories(outDir);
      return runSceneFile(outDir, sceneFile);
    }
    const std::string sky =
        args.size() > 1 ? args[1] : "/usr/share/blender/datafiles/studiolights/world/sunset.exr";
    fs::create_directories(outDir);
    if (timeOfDay) return runTimeOfDay(outDir, sky);
    const auto start = Clock::now();
    nlohmann::json report;

    // The full scene (what the bake and the ground truth see).
    auto t = Clock::now();
    const Scene scene = demoScene(sky);
    report["sky"] = sky;
    report["seconds_project_sky"] = seconds(t);

    // The bunny receives: the volume and the ground truth see the room, the lights and the sky,
    // so the figure measures how well samples carry the lighting, not self-shadowing (which needs
    // transfer vectors, not probes).
    Scene lighting = scene;
    lighting.meshes = {scene.meshes[1]};

    // Bake.
    bake::BakeSettings settings;
    settings.grid = demoGrid();
    settings.faceSize = 32;
    settings.bounces = 1;
    // Analytic gradients (Annen04) from the same rays: per-pixel lookups 6.7 % against the
    // reference, against 6.8 % for central differences of extra captures (7 bakes a probe, 6.7x
    // the bake time), 17.8 % for neighbour differences and 20.4 % without gradients
    // (docs/volume.md). Not slope-limited: on this smooth sky the limiter keeps most but not all
    // of their gain (9.3 %).
    settings.analyticGradients = true;
    const bool terminal = isatty(2);
    int lastDecile = -1;
    t = Clock::now();
    RadianceVolume volume = bake::bakeVolume(
        lighting, settings, 0, settings.grid.probeCount(), [&](std::size_t done, std::size_t all) {
          const double s = seconds(t), eta = done ? s * double(all - done) / double(done) : 0.0;
          if (terminal) {
            std::fprintf(stderr, "\rbaking %zu/%zu probes, ETA %.0f s   ", done, all, eta);
          } else if (int(10 * done / std::max<std::size_t>(all, 1)) > lastDecile) {
            lastDecile = int(10 * done / std::max<std::size_t>(all, 1));
            std::fprintf(stderr, "baking %zu/%zu probes, ETA %.0f s\n", done, all, eta);
          }
        });
    if (terminal) std::fprintf(stderr, "\n");
    report["seconds_bake"] = seconds(t);
    report["probes"] = settings.grid.probeCount();
    io::writeVolume((outDir / "demo.vol").string(), volume);

    // What is drawn: the bunny alone, lit by probe samples only.
    Scene view = demoView(scene);
    const int size = 320;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : view.meshes[0].positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 centre = (lo + hi) * 0.5f;

    // Ground truth: the reference renderer at cpu_ref's G-buffer positions and normals. It
    // shares nothing with the bake: the full HDR map through the skylight (not its SH), the lights
    // as spheres with shadow rays, and as many reflections as the bake's bounces give the bunny
    // (the bake's 1 bounce lights the room, which the bunny then reflects: 2). Beside it, the
    // method's error floor: a perfect order-3 irradiance per pixel, i.e. the same incident light
    // weighed by the order-3 kernel (the best any order-3 probe at that point could do).
    t = Clock::now();
    const cpu_ref::GBuffer gb = cpu_ref::rasterize(view, size, size);
    reference::Settings truthSettings;
    truthSettings.mode = reference::Mode::Full;
    truthSettings.bounces = settings.bounces + 1;
    const reference::Renderer truthRenderer(lighting, truthSettings);
    reference::Settings floorSettings = truthSettings;
    floorSettings.bandLimit = scene.shOrder;
    const reference::Renderer floorRenderer(lighting, floorSettings);
    const int truthSamples = 256;
    Image truth(size, size), floorImage(size, size), truthNoise(size, size);
    detail::parallelFor(0, size, [&](int y) {
      for (int x = 0; x < size; ++x) {
        const std::size_t i = std::size_t(y) * size + x;
        if (gb.material[i] < 0) continue;
        const glm::dvec3 p(gb.position[i]), n(gb.normal[i]);
        const glm::dvec3 albedo =
            glm::dvec3(view.materials[gb.material[i]].albedo) / std::numbers::pi;
        const auto e = truthRenderer.irradiance(p, n, truthSamples, i);
        const auto f = floorRenderer.irradiance(p, n, truthSamples, i);
        for (int k = 0; k < 3; ++k) {
          truth.rgb[3 * i + k] = float(albedo[k] * e.value[k]);
          truthNoise.rgb[3 * i + k] = float(albedo[k] * e.standardError[k]);
          floorImage.rgb[3 * i + k] = float(albedo[k] * f.value[k]);
        }
      }
    });
    double noise2 = 0, truth2 = 0; // the truth's own noise: its standard errors against it
    for (std::size_t i = 0; i < truth.rgb.size(); ++i)
      noise2 += double(truthNoise.rgb[i]) * truthNoise.rgb[i],
          truth2 += double(truth.rgb[i]) * truth.rgb[i];
    const double truthNoiseRms = truth2 > 0 ? std::sqrt(noise2 / truth2) : 0.0;
    const double errorFloor = relativeRms(floorImage, truth, gb.material);
    report["ground_truth"] = {{"renderer", "reference, full mode"},
                              {"samples_per_pixel", truthSamples},
                              {"bounces", truthSettings.bounces},
                              {"relative_noise", truthNoiseRms}};
    report["error_floor_order3"] = errorFloor;
    report["seconds_ground_truth"] = seconds(t);

    // Exposure from the ground truth on the bunny's pixels.
    const float exposure = exposureFor(truth, &gb.material);

    std::string log;
    auto context = gl::createContext(gl::Backend::Auto, &log);
    std::fputs(log.c_str(), stderr);
    report["backend"] = context->description();
    gl::Renderer renderer(*context);
    renderer.setScene(view);
    struct Variant {
      const char* name;
      const char* label; // the figure's caption
      bool eight, gradients;
    };
    const Variant variants[] = {{"one_sample", "1 sample", false, false},
                                {"one_sample_gradient", "1 + gradient", false, true},
                                {"eight_samples", "8 samples", true, false},
                                {"eight_samples_gradient", "8 + gradients", true, true}};
    std::vector<Image> panels;
    const Captions captions;
    std::ostringstream csv; // written by the safe-write path once complete
    csv << "image,samples,gradients,relative_rms,render_ms,error_floor\n";
    std::printf("%-24s %10s %12s %12s\n", "image", "render ms", "rel. RMS", "SH floor");
    for (const Variant& var : variants) {
      view.probeSamples.clear();
      if (!var.eight) {
        view.probeSamples.push_back(sampleAt(volume, centre, var.gradients));
      } else {
        for (int c = 0; c < 8; ++c)
          view.probeSamples.push_back(sampleAt(
              volume, glm::vec3(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z),
              var.gradients));
      }
      t = Clock::now();
      renderer.setScene(view);
      const Image img = renderer.renderFrame(size, size);
      const double ms = 1e3 * seconds(t);
      const double err = relativeRms(img, truth, gb.material);
      std::printf("%-24s %10.1f %11.2f%% %11.2f%%\n", var.name, ms, 100 * err, 100 * errorFloor);
      report["images"][var.name] = {
          {"render_ms", ms}, {"relative_rms", err}, {"error_floor", errorFloor}};
      csv << var.name << "," << (var.eight ? 8 : 1) << "," << (var.gradients ? 1 : 0) << "," << err
          << "," << ms << "," << errorFloor << "\n";
      io::saveImage((outDir / (std::string(var.name) + ".exr")).string(), img);
      io::saveImage((outDir / (std::string(var.name) + ".png")).string(), scaled(img, exposure));
      panels.push_back(scaled(img, exposure));
      captions.draw(panels.back(), std::string(var.label) + "  " + percent(err));
    }
    // The same volume looked up per pixel on the GPU (3D texture, gradient-aware trilinear).
    {
      view.probeSamples.clear();
      view.lightingVolume = std::make_shared<const RadianceVolume>(volume);
      t = Clock::now();
      renderer.setScene(view);
      const Image img = renderer.renderFrame(size, size);
      const double ms = 1e3 * seconds(t);
      const double err = relativeRms(img, truth, gb.material);
      std::printf("%-24s %10.1f %11.2f%% %11.2f%%\n", "volume_per_pixel", ms, 100 * err,
                  100 * errorFloor);
      report["images"]["volume_per_pixel"] = {
          {"render_ms", ms}, {"relative_rms", err}, {"error_floor", errorFloor}};
      csv << "volume_per_pixel,0,1," << err << "," << ms << "," << errorFloor << "\n";
      io::saveImage((outDir / "volume_per_pixel.exr").string(), img);
      io::saveImage((outDir / "volume_per_pixel.png").string(), scaled(img, exposure));
      panels.push_back(scaled(img, exposure));
      captions.draw(panels.back(), "volume/pixel  " + percent(err));
      view.lightingVolume.reset();
    }
    std::printf("%-24s %10.1f %12s   (reference, %d spp, relative noise %.2f%%)\n", "ground_truth",
                1e3 * report["seconds_ground_truth"].get<double>(), "-", truthSamples,
                100 * truthNoiseRms);
    io::saveImage((outDir / "error_floor_order3.exr").string(), floorImage);
    io::saveImage((outDir / "ground_truth.exr").string(), truth);
    io::saveImage((outDir / "ground_truth.png").string(), scaled(truth, exposure));
    panels.push_back(scaled(truth, exposure));
    captions.draw(panels.back(), "ground truth");
    io::saveImage((outDir / "figure.png").string(), strip(panels));
    report["seconds_total"] = seconds(start);
    io::saveText((outDir / "demo_errors.csv").string(), csv.str());
    io::saveText((outDir / "demo.json").string(), report.dump(2) + "\n");
    std::printf("bake %.1f s (%zu probes), ground truth %.1f s, total %.1f s on %s; wrote %s/\n",
                report["seconds_bake"].get<double>(), settings.grid.probeCount(),
                report["seconds_ground_truth"].get<double>(), report["seconds_total"].get<double>(),
                context->description().c_str(), outDir.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prtlight demo: error: %s\n", e.what());
    return 1;
  }
}
