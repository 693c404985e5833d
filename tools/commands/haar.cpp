// `prtlight haar`: Haar wavelet approximation of an environment map on cube faces.
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <iostream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "cli_images.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string out;
  std::string input;
  bool luminance = false;
  std::string channels = "luminance";
  int face = 64;
  int keep = 100;
  int bits = 0;
  int flickerSteps = 0;
  double blur = 0.0;
  std::string rotateSpec;
  std::string ranking = "area";
};

} // namespace

Subcommand addHaar(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* haarCmd = app.add_subcommand("haar", describe("haar"));
  haarCmd->add_option("envmap", o.input, "environment map, as for project")->required();
  haarCmd->add_option("--face", o.face, "cube face size (power of two)")->default_str("64");
  haarCmd->add_option("--keep", o.keep, "coefficients kept over all six faces (per channel)")
      ->default_str("100");
  haarCmd->add_option("--rotate", o.rotateSpec,
                      "AXIS,DEGREES: turn the map first (AXIS x, y or z, or X,Y,Z,DEGREES)");
  haarCmd->add_option("--blur", o.blur, "pre-blur on the sphere, Gaussian sigma in radians")
      ->default_str("0");
  haarCmd->add_option("--ranking", o.ranking, "area|magnitude")->default_str("area");
  haarCmd
      ->add_option("--channels", o.channels,
                   "luminance: keep K positions ranked on luminance, all three channels each "
                   "(no false-colour blocks); per-channel: K per channel (docs/haar.md)")
      ->default_str("luminance");
  haarCmd->add_flag("--luminance", o.luminance, "the same as --channels luminance (the default)");
  haarCmd->add_option("--quantize", o.bits, "quantise kept coefficients to this many bits (0: off)")
      ->default_str("0");
  haarCmd->add_option("--flicker", o.flickerSteps,
                      "instead: turn the map STEPS times by 1 degree about --rotate's axis "
                      "(default y) and report flicker");
  addOut(haarCmd, o.out);
  return {
      haarCmd, [stored] {
        Options& a = *stored;
        const io::EnvMap env = io::loadEnvMap(a.input);
        if (a.keep < 0) throw Error("--keep must be >= 0");
        const HaarRanking ranking = a.ranking == "area" ? HaarRanking::AreaWeighted
                                    : a.ranking == "magnitude"
                                        ? HaarRanking::Magnitude
                                        : throw Error("--ranking must be area or magnitude");
        CubeMap cube = env.layout == io::EnvLayout::LatLong ? resampleToCube(env.latLong, a.face)
                                                            : resampleToCube(env.cube, a.face);
        if (a.flickerSteps > 0) {
          glm::dvec3 axis(0, 1, 0);
          if (!a.rotateSpec.empty()) {
            const std::string head = a.rotateSpec.substr(0, a.rotateSpec.find(','));
            if (head == "x" || head == "y" || head == "z")
              axis = glm::dvec3(head == "x", head == "y", head == "z");
            else
              axis = unitDirection(parseVec3(head == a.rotateSpec
                                                 ? a.rotateSpec
                                                 : a.rotateSpec.substr(0, a.rotateSpec.rfind(',')),
                                             "--rotate axis"));
          }
          Progress progress("flicker over " + std::to_string(a.flickerSteps) + " steps");
          const FlickerStats f = measureFlicker(cube, axis, a.flickerSteps, 1.0,
                                                std::size_t(a.keep), a.blur, std::ref(progress));
          nlohmann::json j = {{"face", a.face},
                              {"keep", a.keep},
                              {"steps", a.flickerSteps},
                              {"blur", a.blur},
                              {"mean_churn", f.meanChurn},
                              {"max_churn", f.maxChurn},
                              {"mean_excess_irradiance_change", f.meanExcessChange},
                              {"mean_relative_l2_error", f.meanRelativeL2}};
          emitJson(j, "");
          return;
        }
        if (!a.rotateSpec.empty() || a.blur > 0.0) {
          glm::dmat3 R(1.0);
          if (!a.rotateSpec.empty()) {
            glm::dvec3 axis;
            double degrees;
            const auto comma = a.rotateSpec.find(',');
            const std::string head = a.rotateSpec.substr(0, comma);
            if (head == "x" || head == "y" || head == "z") {
              axis = glm::dvec3(head == "x", head == "y", head == "z");
              degrees = parseNumbers(
                  a.rotateSpec.substr(comma == std::string::npos ? a.rotateSpec.size() : comma + 1),
                  1, "--rotate")[0];
            } else {
              const auto v = parseNumbers(a.rotateSpec, 4, "--rotate");
              axis = unitDirection(glm::dvec3(v[0], v[1], v[2]), "--rotate axis");
              degrees = v[3];
            }
            R = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), axis));
          }
          cube = rotateCubeMap(cube, R, a.blur);
        }
        if (a.channels != "luminance" && a.channels != "per-channel")
          throw Error("--channels must be luminance or per-channel, got \"" + a.channels + "\"");
        if (a.luminance && a.channels == "per-channel")
          throw Error("--luminance and --channels per-channel contradict each other");
        HaarCube h = haarTransform(cube);
        const HaarSelection sel = keepLargest(
            h, std::size_t(a.keep), ranking,
            a.channels == "per-channel" ? HaarChannels::PerChannel : HaarChannels::Luminance);
        std::size_t bytes = 0;
        if (a.bits > 0) bytes = quantize(h, a.bits);
        const CubeMap rec = haarReconstruct(h);
        const double err = relativeL2Error(cube, rec);
        if (!a.out.empty())
          saveResultImage(a.out, io::crossFromCube(rec, io::EnvLayout::HorizontalCross));
        nlohmann::json j = {{"face", a.face},
                            {"keep", a.keep},
                            {"kept", {sel.kept[0], sel.kept[1], sel.kept[2]}},
                            {"total", 6 * a.face * a.face},
                            {"relative_l2_error", err}};
        if (a.bits > 0) j["quantized_bytes"] = bytes;
        emitJson(j, "");
      }};
}

} // namespace prtlight::cli
