// `prtlight relight`: a transfer volume's radiance volume under a sky (no re-bake).
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string input, sky, out;
  double turnDegrees = 0.0;
  std::string axis = "0,1,0";
  std::string limiter = "mc";
};

} // namespace

Subcommand addRelight(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* cmd = app.add_subcommand("relight", describe("relight"));
  cmd->add_option("transfer", o.input, "transfer volume (prtlight bake --transfer)")->required();
  cmd->add_option("--sky", o.sky,
                  "the sky's coefficient JSON (prtlight project; a sun or lights it carries are "
                  "folded in at the transfer's sky order)")
      ->required();
  cmd->add_option("--turn", o.turnDegrees,
                  "turn the sky by this many degrees about --axis (time of day)")
      ->default_str("0");
  cmd->add_option("--axis", o.axis, "the turn's axis x,y,z")->default_str("0,1,0");
  cmd->add_option("--gradient-limiter", o.limiter,
                  "mc: slope-limit the relit gradients, as prtlight bake does; none: as relit")
      ->default_str("mc");
  addOut(cmd, o.out, true);
  return {
      cmd, [stored] {
        Options& a = *stored;
        if (a.limiter != "mc" && a.limiter != "none")
          throw Error("--gradient-limiter must be mc or none, got \"" + a.limiter + "\"");
        if (!std::isfinite(a.turnDegrees)) throw Error("--turn must be a finite number of degrees");
        const glm::dvec3 given = parseVec3(a.axis, "--axis");
        // Scaled by its largest component first: 1e300 or 1e-200 have a direction even
        // where their length overflows or underflows.
        const double largest = std::max({std::abs(given.x), std::abs(given.y), std::abs(given.z)});
        if (largest == 0.0) throw Error("--axis must not be zero");
        const glm::dvec3 axis = glm::normalize(given / largest);
        io::checkOutputPath(a.out, "-o");
        io::refuseOutputThatIsInput(a.out, {a.input, a.sky}, "-o");
        const io::OutputLock lock(a.out); // every volume writer: docs/reliability.md
        io::VolumeFileInfo info;
        const TransferVolume transfer = io::readTransferVolume(a.input, &info);
        io::CoeffsFile file = io::loadCoeffsFile(a.sky);
        ShRgb sky =
            withOrder(toConvention(file.coeffs, ShConvention::CondonShortley), transfer.skyOrder);
        for (const auto& l : file.lights)
          sky += discLight(transfer.skyOrder, l.direction, l.halfAngle, l.radiance);
        if (a.turnDegrees != 0.0)
          sky = rotate(sky, glm::dmat3(glm::rotate(
                                glm::dmat4(1.0), a.turnDegrees * std::numbers::pi / 180.0, axis)));
        RadianceVolume v = relight(transfer, sky);
        // A shard relights into the same shard of the radiance volume: `prtlight merge` joins
        // them, and does the neighbour work (gradients, limiter) that needs every probe.
        const bool shard = info.shardCount > 1 || info.probeBegin != 0 ||
                           info.probeEnd != transfer.grid.probeCount();
        // Neighbour gradients and the limiter are not in the transfer rows: the first is
        // linear (the same as relighting baked ones), the second is not (docs/relighting.md).
        if (!transfer.hasGradients) {
          v.bake.gradients = GradientSource::Neighbours;
          if (shard) {
            v.gradients.clear(); // merge computes them, as for baked shards
          } else {
            v.gradients.assign(v.coeffs.size() * 3, 0.0f);
            gradientsFromNeighbours(v);
          }
        }
        if (a.limiter == "mc") {
          if (!shard) limitGradients(v);
          v.bake.gradientLimiter = 1; // for a shard: merge applies it
        }
        io::writeVolume(a.out, v, info.probeBegin, info.probeEnd, info.shardIndex, info.shardCount);
      }};
}

} // namespace prtlight::cli
