// `prtlight render`: render a scene file offscreen (docs/scene.md).
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/reference/renderer.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "cli_images.hpp"
#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string size;
  std::string out;
  std::string input;
  std::string backend = "auto";
  std::string exposure;   // empty: the scene's camera.exposure
  std::string background; // default: the scene's "background"
  int spp = 64, bounces = 1, bandLimit = 0;
  std::string seed = "1";
  std::string mode = "full";
  std::string errorOutput;
  std::string volume;
};

// The reference's image and its per-pixel standard error.
reference::Result renderReference(const Scene& scene, int w, int h, const Options& a) {
  reference::Settings settings;
  if (a.mode != "full" && a.mode != "unshadowed")
    throw Error("--mode must be full or unshadowed, got \"" + a.mode + "\"");
  settings.mode = a.mode == "full" ? reference::Mode::Full : reference::Mode::Unshadowed;
  settings.samplesPerPixel = a.spp;
  settings.bounces = a.bounces;
  settings.bandLimit = a.bandLimit;
  settings.seed = parseUint64(a.seed, "--seed");
  if (isatty(2))
    settings.progress = [](int done, int total) {
      std::fprintf(stderr, "\rreference: %d/%d rows", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  reference::Result r = reference::render(scene, w, h, settings);
  std::cerr << "reference: mean radiance " << r.meanRadiance << ", mean standard error "
            << r.meanStandardError << " (" << a.spp << " spp)\n";
  return r;
}

// A volume from a scene other than this one (or one since changed) still renders, but the light
// it holds is another scene's: said, with both hashes. A relit transfer volume records the scene
// without its sky, so both are tried.
void warnWhenVolumeIsFromAnotherScene(const Scene& scene, const RadianceVolume& v,
                                      const std::string& path) {
  if (v.bake.sceneHash == 0) return; // version 1 files record none
  Scene withoutSky = scene;
  withoutSky.environment = ShRgb();
  const std::uint64_t own = contentHash(scene);
  if (v.bake.sceneHash == own || v.bake.sceneHash == contentHash(withoutSky)) return;
  char text[96];
  std::snprintf(text, sizeof text, "%016llx, the scene's is %016llx",
                (unsigned long long)v.bake.sceneHash, (unsigned long long)own);
  std::cerr << "prtlight: warning: volume \"" << path
            << "\" was baked from another scene (or this one before a change): its scene hash is "
            << text << "\n";
}

} // namespace

Subcommand addRender(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* renderCmd = app.add_subcommand("render", describe("render"));
  renderCmd->add_option("scene", o.input, "scene JSON file")->required();
  renderCmd->add_option("--backend", o.backend, "auto|egl|egl-gpu|osmesa|cpu|reference")
      ->default_str("auto");
  renderCmd->add_option("--spp", o.spp, "reference: samples per pixel")
      ->default_str("64")
      ->check(CLI::Range(1, 1 << 20));
  renderCmd->add_option("--mode", o.mode, "reference: full (shadows, bounces) or unshadowed")
      ->default_str("full");
  renderCmd
      ->add_option("--bounces", o.bounces, "reference, full: reflections along a path (1: direct)")
      ->default_str("1")
      ->check(CLI::Range(1, 64));
  renderCmd
      ->add_option("--band-limit", o.bandLimit,
                   "reference, unshadowed: weigh light by the clamped cosine cut to bands l < N")
      ->default_str("0")
      ->check(CLI::Range(0, 16));
  renderCmd->add_option("--seed", o.seed, "reference: random seed")->default_str("1");
  renderCmd->add_option("--error-output", o.errorOutput,
                        "reference: also write the per-pixel standard error (EXR)");
  renderCmd->add_option("--volume", o.volume,
                        "light surfaces only through this baked volume (looked up per pixel, "
                        "gradient-aware); the scene's sky and lights are left out");
  renderCmd->add_option("--size", o.size, "output size WxH")->default_str("512x512");
  renderCmd->add_option("--exposure", o.exposure,
                        "8-bit outputs only: scale by 2^exposure (default: the scene's "
                        "camera.exposure, else 0)");
  renderCmd->add_option("--background", o.background,
                        "black|environment: what uncovered pixels show (default: the scene's "
                        "\"background\", else black)");
  addOut(renderCmd, o.out, true);
  return {
      renderCmd, [stored] {
        Options& a = *stored;
        int w = 512, h = 512;
        if (!a.size.empty()) parseSize(a.size, w, h);
        if (a.backend != "cpu" && a.backend != "reference")
          gl::parseBackend(a.backend); // validate before loading anything
        // The same range and words as the scene's camera.exposure.
        double exposure = std::nan("");
        if (!a.exposure.empty()) {
          const std::string range =
              "--exposure must be within -64..64 stops, got " + quoteForMessage(a.exposure);
          try {
            exposure = parseNumbers(a.exposure, 1, "--exposure")[0];
          } catch (const Error&) {
            throw Error(range);
          }
          if (!(std::abs(exposure) <= 64)) throw Error(range);
        }
        if (a.backend == "reference")
          parseUint64(a.seed, "--seed");
        else if (a.seed != "1")
          throw Error("--seed is for --backend reference");
        // Every output checked before the work, and written all or none.
        io::checkImageOutputPath(a.out, "-o");
        if (!a.errorOutput.empty()) {
          if (a.backend != "reference")
            throw Error("--error-output is for --backend reference (the others have no noise)");
          io::checkImageOutputPath(a.errorOutput, "--error-output");
          if (std::filesystem::absolute(a.errorOutput).lexically_normal() ==
              std::filesystem::absolute(a.out).lexically_normal())
            throw Error("--error-output and -o name the same file \"" + a.out + "\"");
          io::refuseOutputThatIsInput(a.errorOutput, {a.input, a.volume, a.out}, "--error-output");
        }
        io::refuseOutputThatIsInput(a.out, {a.input, a.volume}, "-o");
        Scene scene = io::loadScene(a.input);
        printLoadWarnings(scene);
        if (a.background == "environment")
          scene.background = Background::Environment;
        else if (a.background == "black")
          scene.background = Background::Black;
        else if (!a.background.empty())
          throw Error("--background must be black or environment, got \"" + a.background + "\"");
        // The volume path below clears the environment from the lighting; the background
        // still shows the sky the scene file names.
        const Scene sky = scene;
        if (!a.volume.empty()) {
          if (a.backend == "reference")
            throw Error("--volume is for the cpu and GL backends; the reference renders the "
                        "light itself");
          // Lit through the baked volume, plus exactly what its bake left out (its record's
          // content): the direct light of the lights drawn per pixel, and for an indirect-only
          // volume the sky, for a sky-indirect one the sky's disc and directional terms.
          // Anything else would count twice or be lost.
          io::VolumeFileInfo info;
          auto v = std::make_shared<RadianceVolume>(io::readVolume(a.volume, &info));
          // A shard's other probes read as zero: they would be drawn black.
          if (info.shardCount > 1 || info.probeBegin != 0 || info.probeEnd != v->grid.probeCount())
            throw Error("volume \"" + a.volume + "\" is shard " + std::to_string(info.shardIndex) +
                        "/" + std::to_string(info.shardCount) + " (probes " +
                        std::to_string(info.probeBegin) + ".." + std::to_string(info.probeEnd) +
                        " of " + std::to_string(v->grid.probeCount()) +
                        "); merge the shards first (prtlight merge)");
          if (v->gradients.empty()) throw Error("volume \"" + a.volume + "\" has no gradients");
          warnWhenVolumeIsFromAnotherScene(scene, *v, a.volume);
          scene = litThroughVolume(std::move(scene), std::move(v));
        }
        Image img, standardError;
        std::vector<std::uint8_t> covered;
        if (a.backend == "cpu" || a.backend == "reference") {
          if (a.backend == "cpu") {
            img = cpu_ref::render(scene, w, h);
          } else {
            reference::Result r = renderReference(scene, w, h, a);
            img = std::move(r.image);
            standardError = std::move(r.standardError);
          }
          if (scene.background == Background::Environment) {
            const cpu_ref::GBuffer g = cpu_ref::rasterize(scene, w, h);
            covered.resize(g.material.size());
            for (std::size_t i = 0; i < covered.size(); ++i) covered[i] = g.material[i] >= 0;
          }
        } else {
          std::string log;
          auto context = gl::createContext(gl::parseBackend(a.backend), &log);
          std::cerr << log;
          if (a.backend == "auto") // say what auto picked: hardware EGL, llvmpipe or OSMesa
            std::cerr << "prtlight: render: " << context->description() << "\n";
          gl::Renderer renderer(*context);
          img = renderer.render(scene, w, h);
          covered = renderer.coverage();
        }
        if (scene.background == Background::Environment) drawBackground(sky, img, covered);
        if (isEightBit(a.out)) {
          const float s = float(std::exp2(std::isnan(exposure) ? scene.camera.exposure : exposure));
          for (float& v : img.rgb) v *= s;
        }
        std::vector<io::PendingOutput> outputs{{a.out, encodeResultImage(a.out, img)}};
        if (!a.errorOutput.empty())
          outputs.push_back({a.errorOutput, encodeResultImage(a.errorOutput, standardError)});
        io::saveAll(outputs);
      }};
}

} // namespace prtlight::cli
