// `prtlight eval`: evaluate radiance (or irradiance) at a direction.
#include "commands.hpp"

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/sh/sh.hpp>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string dir;
  std::string out;
  std::string input;
  bool irradiance = false;
};

} // namespace

Subcommand addEval(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* evalCmd = app.add_subcommand("eval", "evaluate radiance (or irradiance) at a direction");
  evalCmd->add_option("coeffs", o.input, "coefficient JSON file")->required();
  evalCmd->add_option("--dir", o.dir, "direction X,Y,Z")->required();
  evalCmd->add_flag("--irradiance", o.irradiance,
                    "E(n) = integral L max(0, n.w) dw (not divided by pi)");
  addOut(evalCmd, o.out);
  return {evalCmd, [stored] {
            Options& a = *stored;
            const ShRgb c = io::loadCoeffs(a.input);
            const glm::dvec3 d = unitDirection(parseVec3(a.dir, "--dir"), "--dir");
            const glm::dvec3 v = a.irradiance ? evalIrradiance(c, d) : evalSh(c, d);
            nlohmann::json j = {{"dir", {d.x, d.y, d.z}},
                                {a.irradiance ? "irradiance" : "radiance", {v.x, v.y, v.z}}};
            emit(j.dump() + "\n", a.out);
          }};
}

} // namespace prtlight::cli
