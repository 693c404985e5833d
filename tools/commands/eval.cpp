// `prtlight eval`: evaluate radiance (or irradiance) at a direction.
#include "commands.hpp"

#include <algorithm>
#include <cmath>

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>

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
            const io::CoeffsFile file = io::loadCoeffsFile(a.input);
            const ShRgb& c = file.coeffs;
            const glm::dvec3 d = unitDirection(parseVec3(a.dir, "--dir"), "--dir");
            glm::dvec3 v = a.irradiance ? evalIrradiance(c, d) : evalSh(c, d);
            // The disc lights that came with the coefficients: radiance inside each cap, and
            // their irradiance in closed form, horizon clipped (discIrradiance).
            for (const auto& l : file.lights) {
              if (a.irradiance)
                v += l.radiance * discIrradiance(glm::dot(d, l.direction),
                                                 std::min(l.halfAngle, 1.5707963267948966));
              else if (glm::dot(d, l.direction) >= std::cos(l.halfAngle))
                v += l.radiance;
            }
            nlohmann::json j = {{"dir", {d.x, d.y, d.z}},
                                {a.irradiance ? "irradiance" : "radiance", {v.x, v.y, v.z}}};
            emitJson(j, a.out);
          }};
}

} // namespace prtlight::cli
