// `prtlight probe`: look a volume up at a point.
#include "commands.hpp"

#include <iostream>

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/volume_file.hpp>

#include <vector>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string at;
  std::string out;
  std::string input;
  std::string normal;
  std::string lookupMode = "trilinear";
};

} // namespace

Subcommand addProbe(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* probeCmd = app.add_subcommand("probe", describe("probe"));
  probeCmd->add_option("volume", o.input, "volume file")->required();
  probeCmd->add_option("--at", o.at, "query point X,Y,Z")->required();
  probeCmd->add_option("--lookup", o.lookupMode, "trilinear|gradient")->default_str("trilinear");
  probeCmd->add_option("--normal", o.normal,
                       "NX,NY,NZ: the receiving surface's normal (back-face weighting)");
  addOut(probeCmd, o.out);
  return {probeCmd, [stored] {
            Options& a = *stored;
            if (a.lookupMode != "trilinear" && a.lookupMode != "gradient")
              throw Error("--lookup must be trilinear or gradient");
            const glm::dvec3 q = parseVec3(a.at, "--at");
            // Mapped, not read: only the pages around q are touched, whatever the file's size.
            const io::MappedVolume v(a.input);
            const auto& g = v.view().grid;
            for (int axis = 0; axis < 3; ++axis)
              if (q[axis] < g.boundsMin[axis] || q[axis] > g.boundsMax[axis]) {
                std::cerr << "prtlight: warning: --at " << a.at
                          << " is outside the volume's box; the lookup is clamped to it\n";
                break;
              }
            const int order = v.view().grid.order;
            std::vector<float> c(std::size_t(order) * order * 3);
            LookupOptions options;
            options.mode =
                a.lookupMode == "gradient" ? LookupMode::Gradient : LookupMode::Trilinear;
            glm::dvec3 normal;
            if (!a.normal.empty()) {
              normal = parseVec3(a.normal, "--normal");
              options.normal = &normal;
            }
            lookup(v.view(), q, options, c.data());
            // The volume holds floats: print each as the shortest decimal that reads back to the
            // same float, not the float widened to double (0.28209478, not 0.2820947766304016).
            ShRgb r(order);
            for (std::size_t i = 0; i < r.coeffs.size(); ++i)
              r.coeffs[i] = glm::dvec3(shortestDecimal(c[3 * i]), shortestDecimal(c[3 * i + 1]),
                                       shortestDecimal(c[3 * i + 2]));
            emit(io::coeffsToJson(r), a.out);
          }};
}

} // namespace prtlight::cli
