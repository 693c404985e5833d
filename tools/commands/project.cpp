// `prtlight project`: project an environment map to SH.
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/sun.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <functional>

#include <nlohmann/json.hpp>

#include "cli_images.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  int order = 3;
  std::string window = "none";
  std::string out;
  std::string input;
  double cutoff = 0.0;
  bool skipNonFinite = false;
  bool extractSun = false;
  int extractLightsCount = 0;
  bool stream = false;
  std::string cubeConvention = "gl";
};

} // namespace

Subcommand addProject(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* project = app.add_subcommand("project", describe("project"));
  project
      ->add_option("envmap", o.input,
                   "lat-long (2:1), cross (4:3, 3:4) or six files +X,-X,+Y,-Y,+Z,-Z")
      ->required();
  addOrder(project, o.order);
  project
      ->add_option("--window", o.window,
                   "none|hanning|lanczos|auto (auto: non-negative irradiance)")
      ->default_str("none");
  project->add_option("--cutoff", o.cutoff, "window cutoff w (default: the order)");
  project->add_flag("--skip-nonfinite", o.skipNonFinite,
                    "count NaN/Inf texels as zero instead of failing");
  project->add_flag("--stream", o.stream,
                    "lat-long maps are always read in bands of rows (never loaded whole); kept for "
                    "scripts, and an error for other layouts");
  project->add_flag("--extract-sun", o.extractSun,
                    "lat-long only: split off the brightest region as a disc light; coeffs are "
                    "the residual's, bands l < 3 refit with the light's radiance on the map's "
                    "irradiance (docs/haar.md)");
  project
      ->add_option("--extract-lights", o.extractLightsCount,
                   "lat-long only: like --extract-sun with up to N disc lights (\"lights\")")
      ->check(CLI::Range(1, 16));
  project
      ->add_option("--cube-convention", o.cubeConvention,
                   "cube maps: gl (the GL spec's face layout) or threejs (faces as a three.js "
                   "CubeTexture shows them: mirrored in x; docs/conventions.md)")
      ->default_str("gl");
  addOut(project, o.out);
  return {project, [stored] {
            Options& a = *stored;
            checkOrder(a.order);
            if (a.cubeConvention != "gl" && a.cubeConvention != "threejs")
              throw Error("--cube-convention must be gl or threejs, got \"" + a.cubeConvention +
                          "\"");
            const bool mirrored = a.cubeConvention == "threejs";
            const WindowKind wk = parseWindowKind(a.window.c_str());
            // Every plain lat-long projection reads its file in bands of scanlines (the same bits
            // as in memory, tested), so large maps never hold a float copy and show progress.
            const bool split = a.extractSun || a.extractLightsCount > 0;
            if (a.stream && a.input.find(',') != std::string::npos)
              throw Error("--stream is for lat-long maps; six comma-separated faces are a cube");
            if (!split && !mirrored && a.input.find(',') == std::string::npos) {
              const io::ImageInfo info = io::inspectImage(a.input);
              if (std::int64_t(info.width) == 2 * std::int64_t(info.height)) {
                ProjectOptions options;
                options.skipNonFinite = a.skipNonFinite;
                Progress progress("projecting " + a.input);
                const ShRgb c = io::projectLatLongFile(a.input, a.order, options,
                                                       std::size_t(256) << 20, std::ref(progress));
                emit(io::coeffsToJson(applyWindow(c, wk, a.cutoff)), a.out);
                return;
              }
              if (a.stream)
                throw Error("--stream is for lat-long maps; \"" + a.input + "\" is not 2:1");
            }
            io::EnvMap env = io::loadEnvMap(a.input);
            if (mirrored && env.layout == io::EnvLayout::LatLong)
              throw Error("--cube-convention is for cube maps (six faces or a cross); \"" +
                          a.input + "\" is a lat-long map");
            if (!split) {
              // three.js samples a CubeTexture mirrored in x, so its faces light its world as
              // the mirror image of the GL reading.
              const ShRgb c = projectEnv(env, a.order, a.skipNonFinite);
              emit(io::coeffsToJson(applyWindow(mirrored ? mirrorX(c) : c, wk, a.cutoff)), a.out);
              return;
            }
            if (env.layout != io::EnvLayout::LatLong)
              throw Error("--extract-sun and --extract-lights need a lat-long map");
            if (countNonFinite(env.latLong) > 0 && !a.skipNonFinite)
              throw Error("\"" + a.input + "\" has " + std::to_string(countNonFinite(env.latLong)) +
                          " non-finite texels (--skip-nonfinite makes them zero)");
            if (a.skipNonFinite)
              for (float& v : env.latLong.rgb)
                if (!std::isfinite(v)) v = 0.0f;
            const LightsSplit lights =
                extractLights(env.latLong, std::max(1, a.extractLightsCount), a.order);
            io::CoeffsFile file;
            file.coeffs = applyWindow(lights.residualSh, wk, a.cutoff);
            file.lights = lights.lights;
            file.asSun = a.extractLightsCount == 0;
            emit(io::coeffsToJson(file), a.out);
          }};
}

} // namespace prtlight::cli
