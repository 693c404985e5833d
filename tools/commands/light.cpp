// `prtlight light`: project an analytic light to SH.
#include "commands.hpp"

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/lighting/lights.hpp>

#include <cmath>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  int order = 3;
  std::string dir;
  std::string color = "1,1,1";
  std::string center;
  std::string at;
  std::string out;
  double halfAngle = NAN;
  double radius = NAN;
};

} // namespace

Subcommand addLight(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* light = app.add_subcommand("light", describe("light"));
  light->require_subcommand(1);
  auto* directional = light->add_subcommand("directional", "directional light (unit intensity)");
  directional->add_option("--dir", o.dir, "direction towards the light X,Y,Z")->required();
  auto* disc = light->add_subcommand("disc", "disc (cone) light of uniform radiance");
  disc->add_option("--dir", o.dir, "axis towards the light X,Y,Z")->required();
  disc->add_option("--half-angle", o.halfAngle,
                   "cone half-angle in radians, [0, pi] (within 1e-9 of an end is clamped to it)")
      ->required();
  auto* sphere = light->add_subcommand("sphere", "spherical light seen from a point");
  sphere->add_option("--center", o.center, "sphere centre X,Y,Z")->required();
  sphere->add_option("--radius", o.radius, "sphere radius (>= 0)")->required();
  sphere->add_option("--at", o.at, "sample point X,Y,Z")->required();
  for (auto* s : {directional, disc, sphere}) {
    addOrder(s, o.order);
    s->add_option("--color", o.color, "RGB radiance (intensity for directional)")
        ->default_str("1,1,1");
    addOut(s, o.out);
  }
  return {
      light, [stored, directional, disc, sphere] {
        Options& a = *stored;
        const glm::dvec3 color = parseVec3(a.color, "--color");
        if (directional->parsed()) {
          emit(io::coeffsToJson(directionalLight(a.order, parseVec3(a.dir, "--dir"), color)),
               a.out);
        } else if (disc->parsed()) {
          // Typed-in ends of the range ("3.14159265359") are pi to 12 digits, not errors.
          constexpr double kPi = 3.141592653589793, kSlack = 1e-9;
          if (a.halfAngle > kPi && a.halfAngle <= kPi + kSlack) a.halfAngle = kPi;
          if (a.halfAngle < 0.0 && a.halfAngle >= -kSlack) a.halfAngle = 0.0;
          emit(io::coeffsToJson(discLight(a.order, parseVec3(a.dir, "--dir"), a.halfAngle, color)),
               a.out);
        } else if (sphere->parsed()) {
          emit(io::coeffsToJson(sphereLight(a.order, parseVec3(a.center, "--center"), a.radius,
                                            parseVec3(a.at, "--at"), color)),
               a.out);
        }
      }};
}

} // namespace prtlight::cli
