// `prtlight merge`: join shard files into one volume.
#include "commands.hpp"

#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/volume_file.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string out;
  std::vector<std::string> inputs;
};

} // namespace

Subcommand addMerge(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* mergeCmd = app.add_subcommand("merge", describe("merge"));
  mergeCmd->add_option("shards", o.inputs, "shard files")->required();
  addOut(mergeCmd, o.out, true);
  return {mergeCmd, [stored] {
            Options& a = *stored;
            io::checkOutputPath(a.out, "-o");
            const io::OutputLock lock(a.out);
            io::refuseOutputThatIsInput(a.out, a.inputs, "-o");
            // Transfer shards (bake --transfer --shard) merge into a transfer volume.
            if (io::inspectVolume(a.inputs.front()).skyOrder > 0)
              io::writeTransferVolume(a.out, io::mergeTransferShards(a.inputs));
            else
              io::writeVolume(a.out, io::mergeShards(a.inputs));
          }};
}

} // namespace prtlight::cli
