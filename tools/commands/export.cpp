// `prtlight export`: convert coefficients to another convention or format.
#include "commands.hpp"

#include <algorithm>
#include <cmath>

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/coeffs.hpp>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string out;
  std::string input;
  std::string format = "json";
  std::string convention;
  std::string lights;
};

} // namespace

Subcommand addExport(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* exportCmd = app.add_subcommand("export", describe("export"));
  exportCmd->add_option("coeffs", o.input, "coefficient JSON file")->required();
  exportCmd
      ->add_option("--format", o.format, "json|threejs|filament|unity|flat-interleaved|flat-planar")
      ->default_str("json");
  exportCmd->add_option("--convention", o.convention,
                        "condon-shortley|no-condon-shortley (json and flat)");
  exportCmd->add_option("--lights", o.lights,
                        "disc lights in the file (project --extract-sun): fold (added to the "
                        "coefficients) or, threejs only, directional (DirectionalLight entries); "
                        "json keeps them as they are");
  addOut(exportCmd, o.out);
  return {exportCmd, [stored] {
            Options& a = *stored;
            io::CoeffsFile file = io::loadCoeffsFile(a.input);
            if (!a.lights.empty() && a.lights != "fold" && a.lights != "directional")
              throw Error("--lights must be fold or directional, got \"" + a.lights + "\"");
            if (a.lights == "directional" && a.format != "threejs")
              throw Error("--lights directional is for --format threejs");
            // Folding adds each disc's SH at the file's order: the light is kept, at the cost of
            // the ringing SH alone has for a small bright source.
            if (a.lights == "fold") {
              for (const auto& l : file.lights)
                file.coeffs +=
                    toConvention(discLight(file.coeffs.order, l.direction, l.halfAngle, l.radiance),
                                 file.coeffs.convention);
              file.lights.clear();
            }
            if (!file.lights.empty() && a.format != "json" && a.lights != "directional")
              throw Error("\"" + a.input + "\" carries " + std::to_string(file.lights.size()) +
                          " disc light(s) that --format " + a.format +
                          " cannot hold: pass --lights fold" +
                          (a.format == "threejs" ? " or --lights directional" : ""));
            ShRgb& c = file.coeffs;
            if (!a.convention.empty() &&
                (a.format == "threejs" || a.format == "filament" || a.format == "unity"))
              throw Error("--convention does not apply to --format " + a.format +
                          ": the engine has one convention, which the export always uses");
            if (!a.convention.empty()) c = toConvention(c, parseConvention(a.convention));
            if (a.format == "filament") {
              emit(io::toFilamentShTxt(c), a.out);
            } else if (a.format == "unity") {
              emit(io::toUnitySphericalHarmonicsL2(c), a.out);
            } else if (a.format == "json") {
              emit(io::coeffsToJson(file), a.out);
            } else if (a.format == "threejs") {
              std::string probe = io::toThreeJsLightProbe(c);
              if (!file.lights.empty()) {
                // three.js shades a DirectionalLight with irradiance color * intensity * n.l (no
                // 1/pi, as E here): its intensity is the disc's E facing it, pi L sin^2(tau).
                nlohmann::json all = nlohmann::json::array();
                for (const auto& l : file.lights) {
                  const double s2 = std::pow(std::sin(l.halfAngle), 2);
                  const glm::dvec3 e = 3.141592653589793 * s2 * l.radiance;
                  const double peak = std::max({e.x, e.y, e.z});
                  const glm::dvec3 color = peak > 0 ? e / peak : glm::dvec3(0.0);
                  all.push_back({{"type", "DirectionalLight"},
                                 {"direction", {l.direction.x, l.direction.y, l.direction.z}},
                                 {"color", {color.x, color.y, color.z}},
                                 {"intensity", peak}});
                }
                nlohmann::json j = nlohmann::json::parse(probe);
                j["directionalLights"] = all;
                emitJson(j, a.out);
              } else {
                emit(probe, a.out);
              }
            } else if (a.format == "flat-interleaved" || a.format == "flat-planar") {
              const auto flat = toFlatArray(c, a.format == "flat-planar" ? FlatLayout::Planar
                                                                         : FlatLayout::Interleaved);
              nlohmann::json j = {{"order", c.order},
                                  {"convention", conventionName(c.convention)},
                                  {"layout", a.format == "flat-planar" ? "planar" : "interleaved"},
                                  {"data", flat}};
              emitJson(j, a.out);
            } else {
              throw Error("unknown --format \"" + a.format +
                          "\" (json, threejs, filament, unity, flat-interleaved, flat-planar)");
            }
          }};
}

} // namespace prtlight::cli
