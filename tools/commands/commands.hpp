#pragma once
// The subcommands of the prtlight CLI, one file each in commands/. Each declares itself and its
// options on the app and returns the function that runs it, which throws Error on bad input.
#include <functional>
#include <memory>

#include <CLI/CLI.hpp>

#include "command_table.hpp"

namespace prtlight::cli {

struct Subcommand {
  CLI::App* command;
  std::function<void()> run;
};

Subcommand addLight(CLI::App& app);   // light: project an analytic light to SH
Subcommand addProject(CLI::App& app); // project: project an environment map to SH
Subcommand
addRotate(CLI::App& app); // rotate: rotate coefficients (active: a light at d moves to R d)
Subcommand addEval(CLI::App& app); // eval: evaluate radiance (or irradiance) at a direction
Subcommand
addIrradianceMap(CLI::App& app); // irradiance-map: lat-long irradiance map of an environment map
Subcommand addExport(CLI::App& app); // export: convert coefficients to another convention or format
Subcommand
addHaar(CLI::App& app); // haar: Haar wavelet approximation of an environment map on cube faces
Subcommand addBake(CLI::App& app); // bake: bake the scene's radiance volume by ray casting (Embree)
Subcommand addRelight(CLI::App& app); // relight: a transfer volume under a sky, without a re-bake
Subcommand addMerge(CLI::App& app);   // merge: join shard files into one volume
Subcommand addProbe(CLI::App& app);   // probe: look a volume up at a point
Subcommand addInfo(CLI::App& app);    // info: describe a volume file
Subcommand addRender(CLI::App& app);  // render: render a scene file offscreen (docs/scene.md)

} // namespace prtlight::cli
