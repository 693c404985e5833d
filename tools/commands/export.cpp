// `prtlight export`: convert coefficients to another convention or format.
#include "commands.hpp"

#include <algorithm>
#include <cmath>

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/threejs_grid.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/coeffs.hpp>
#include <prtlight/sh/rotation.hpp>

#include <iostream>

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
  std::string placement = "prtlight";
};

// A radiance volume (a bake, or a relit transfer volume) as three.js's LightProbeGridWebGL atlas.
void exportThreeJsGrid(const Options& a) {
  if (!a.convention.empty() || !a.lights.empty() || a.placement != "prtlight")
    throw Error("--convention, --lights and --placement do not apply to --format threejs-grid");
  io::checkOutputPath(a.out, "-o");
  io::refuseOutputThatIsInput(a.out, {a.input}, "-o");
  io::VolumeFileInfo info;
  const RadianceVolume v = io::readVolume(a.input, &info);
  if (info.shardCount > 1 || info.probeBegin != 0 || info.probeEnd != v.grid.probeCount())
    throw Error("volume \"" + a.input + "\" is shard " + std::to_string(info.shardIndex) + "/" +
                std::to_string(info.shardCount) + "; merge the shards first (prtlight merge)");
  const io::ThreeJsGrid grid = io::toThreeJsGrid(v);
  if (v.grid.order > 3)
    std::cerr << "prtlight: warning: three.js's grid holds L2 (order 3): bands 3.."
              << v.grid.order - 1 << " of \"" << a.input << "\" are left out\n";
  if (v.grid.order < 3)
    std::cerr << "prtlight: warning: \"" << a.input << "\" has order " << v.grid.order
              << ": the grid's bands " << v.grid.order << "..2 are zero\n";
  if (grid.filledProbes > 0)
    std::cerr
        << "prtlight: warning: " << grid.filledProbes
        << " invalid probe(s) (inside geometry) filled from their valid neighbours, as the GL "
           "volume texture fills them\n";
  const std::vector<unsigned char> bytes = io::encodeThreeJsGridFile(grid);
  io::saveBytes(a.out, bytes.data(), bytes.size());
}

} // namespace

Subcommand addExport(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* exportCmd = app.add_subcommand("export", describe("export"));
  exportCmd
      ->add_option("coeffs", o.input,
                   "coefficient JSON file (a radiance volume file for --format threejs-grid)")
      ->required();
  exportCmd
      ->add_option("--format", o.format,
                   "json|threejs|filament|unity|flat-interleaved|flat-planar|threejs-grid")
      ->default_str("json");
  exportCmd->add_option("--convention", o.convention,
                        "condon-shortley|no-condon-shortley (json and flat)");
  exportCmd->add_option("--lights", o.lights,
                        "disc lights in the file (project --extract-sun): fold (added to the "
                        "coefficients) or, threejs only, directional (DirectionalLight entries); "
                        "json keeps them as they are");
  exportCmd
      ->add_option("--placement", o.placement,
                   "filament only: prtlight (the map as prtlight and three.js place it) or cmgen "
                   "(turned -90 degrees about +Y, where cmgen puts the same lat-long map in its "
                   "cubemap and skybox; docs/conventions.md)")
      ->default_str("prtlight");
  addOut(exportCmd, o.out);
  return {exportCmd, [stored] {
            Options& a = *stored;
            if (a.format == "threejs-grid") return exportThreeJsGrid(a);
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
            if (a.placement != "prtlight" && a.placement != "cmgen")
              throw Error("--placement must be prtlight or cmgen, got \"" + a.placement + "\"");
            if (a.placement == "cmgen" && a.format != "filament")
              throw Error("--placement cmgen is for --format filament");
            if (a.format == "filament") {
              // cmgen reads column u of a lat-long map at atan2(x, z) = 2 pi (u - 1/2) and then
              // mirrors x (its default), so the light prtlight places at d it shows at
              // (-d.z, d.y, d.x): R_y(-90 degrees), applied actively.
              if (a.placement == "cmgen") c = rotate(c, glm::dmat3(0, 0, 1, 0, 1, 0, -1, 0, 0));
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
                          "\" (json, threejs, filament, unity, flat-interleaved, flat-planar, "
                          "threejs-grid)");
            }
          }};
}

} // namespace prtlight::cli
