// `prtlight eval`: evaluate radiance (or irradiance) at a direction.
#include "commands.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iostream>
#include <vector>

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/safe_write.hpp>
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
  std::string dirsFile;
  std::string out;
  std::string input;
  bool irradiance = false;
};

} // namespace

namespace {

// Radiance, or irradiance, of the coefficients plus the disc lights that came with them (their
// irradiance in closed form, horizon clipped: discIrradiance).
glm::dvec3 evaluate(const io::CoeffsFile& file, const glm::dvec3& d, bool irradiance) {
  glm::dvec3 v = irradiance ? evalIrradiance(file.coeffs, d) : evalSh(file.coeffs, d);
  for (const auto& l : file.lights) {
    if (irradiance)
      v += l.radiance *
           discIrradiance(glm::dot(d, l.direction), std::min(l.halfAngle, 1.5707963267948966));
    else if (glm::dot(d, l.direction) >= std::cos(l.halfAngle))
      v += l.radiance;
  }
  return v;
}

// One direction per line, "X,Y,Z" or "X Y Z"; blank lines and lines starting with # are skipped.
std::vector<glm::dvec3> readDirections(const std::string& path) {
  if (path != "-") io::requireRegularFile(path, "directions file");
  std::ifstream in;
  if (path != "-") in.open(path);
  std::istream& src = path == "-" ? std::cin : in;
  std::vector<glm::dvec3> dirs;
  std::string line;
  for (std::size_t lineNo = 1; std::getline(src, line); ++lineNo) {
    if (line.find('\0') != std::string::npos)
      throw Error("\"" + path + "\" line " + std::to_string(lineNo) +
                  " holds a NUL byte: it is not a text file of directions");
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::string text = line.substr(first);
    while (!text.empty() && std::isspace((unsigned char)text.back())) text.pop_back();
    std::replace(text.begin(), text.end(), ' ', ',');
    text.erase(
        std::unique(text.begin(), text.end(), [](char x, char y) { return x == ',' && y == ','; }),
        text.end());
    const std::string what = "\"" + path + "\" line " + std::to_string(lineNo);
    dirs.push_back(unitDirection(parseVec3(text, what), what.c_str()));
  }
  if (dirs.empty()) throw Error("\"" + path + "\" has no directions");
  return dirs;
}

} // namespace

Subcommand addEval(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* evalCmd = app.add_subcommand("eval", describe("eval"));
  evalCmd->add_option("coeffs", o.input, "coefficient JSON file")->required();
  auto* dirOption = evalCmd->add_option("--dir", o.dir, "direction X,Y,Z");
  evalCmd
      ->add_option("--dirs", o.dirsFile,
                   "file of directions, one X,Y,Z (or X Y Z) per line; - for stdin")
      ->excludes(dirOption);
  evalCmd->add_flag("--irradiance", o.irradiance,
                    "E(n) = integral L max(0, n.w) dw (not divided by pi)");
  addOut(evalCmd, o.out);
  return {evalCmd, [stored] {
            Options& a = *stored;
            if (a.input == "-" && a.dirsFile == "-")
              throw Error("the coefficients and --dirs cannot both be read from stdin");
            const io::CoeffsFile file = io::loadCoeffsFile(a.input);
            const bool irr = a.irradiance;
            const char* key = irr ? "irradiance" : "radiance";
            if (!a.dirsFile.empty()) {
              nlohmann::json dirs = nlohmann::json::array(), values = nlohmann::json::array();
              for (const glm::dvec3& d : readDirections(a.dirsFile)) {
                const glm::dvec3 v = evaluate(file, d, irr);
                dirs.push_back({d.x, d.y, d.z});
                values.push_back({v.x, v.y, v.z});
              }
              emitJson({{"dirs", dirs}, {key, values}}, a.out);
              return;
            }
            if (a.dir.empty()) throw Error("eval needs --dir X,Y,Z or --dirs FILE");
            const glm::dvec3 d = unitDirection(parseVec3(a.dir, "--dir"), "--dir");
            const glm::dvec3 v = evaluate(file, d, irr);
            emitJson({{"dir", {d.x, d.y, d.z}}, {key, {v.x, v.y, v.z}}}, a.out);
          }};
}

} // namespace prtlight::cli
