// `prtlight export`: convert coefficients to another convention or format.
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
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
};

} // namespace

Subcommand addExport(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* exportCmd =
      app.add_subcommand("export", "convert coefficients to another convention or format");
  exportCmd->add_option("coeffs", o.input, "coefficient JSON file")->required();
  exportCmd->add_option("--format", o.format, "json|threejs|flat-interleaved|flat-planar")
      ->default_str("json");
  exportCmd->add_option("--convention", o.convention,
                        "condon-shortley|no-condon-shortley (json and flat)");
  addOut(exportCmd, o.out);
  return {exportCmd, [stored] {
            Options& a = *stored;
            ShRgb c = io::loadCoeffs(a.input);
            if (!a.convention.empty()) c = toConvention(c, parseConvention(a.convention));
            if (a.format == "json") {
              emit(io::coeffsToJson(c), a.out);
            } else if (a.format == "threejs") {
              emit(io::toThreeJsLightProbe(c), a.out);
            } else if (a.format == "flat-interleaved" || a.format == "flat-planar") {
              const auto flat = toFlatArray(c, a.format == "flat-planar" ? FlatLayout::Planar
                                                                         : FlatLayout::Interleaved);
              nlohmann::json j = {{"order", c.order},
                                  {"convention", conventionName(c.convention)},
                                  {"layout", a.format == "flat-planar" ? "planar" : "interleaved"},
                                  {"data", flat}};
              emit(j.dump() + "\n", a.out);
            } else {
              throw Error("unknown --format \"" + a.format +
                          "\" (json, threejs, flat-interleaved, flat-planar)");
            }
          }};
}

} // namespace prtlight::cli
