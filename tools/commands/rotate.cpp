// `prtlight rotate`: rotate coefficients and the disc lights that come with them (active: a light
// at d moves to R d).
#include "commands.hpp"

#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/sh/rotation.hpp>

#include <glm/geometric.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string matrix;
  std::string out;
  std::string input;
};

} // namespace

Subcommand addRotate(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* rotateCmd = app.add_subcommand("rotate", describe("rotate"));
  rotateCmd->add_option("coeffs", o.input, "coefficient JSON file")->required();
  rotateCmd->add_option("--matrix", o.matrix, "row-major m00,m01,m02,m10,m11,m12,m20,m21,m22")
      ->required();
  addOut(rotateCmd, o.out);
  return {rotateCmd, [stored] {
            Options& a = *stored;
            const auto m = parseNumbers(a.matrix, 9, "--matrix");
            glm::dmat3 R;
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c) R[c][r] = m[3 * r + c]; // glm is column-major
            io::CoeffsFile file = io::loadCoeffsFile(a.input);
            file.coeffs = rotate(file.coeffs, R);
            for (auto& l : file.lights) l.direction = glm::normalize(R * l.direction);
            emit(io::coeffsToJson(file), a.out);
          }};
}

} // namespace prtlight::cli
