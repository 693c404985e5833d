// The prtlight command-line tool. The commands that compute numbers print one JSON object on
// stdout unless -o is given (the ones that make files require -o); bad input gives one line on
// stderr and a non-zero exit (1: bad input, 2: bad usage). The subcommands live in commands/, one
// file each; this file holds their table. It is built twice, as the full and the light loadable
// library that the `prtlight` launcher (launcher.cpp) opens.
#include <prtlight/core/error.hpp>

#include <algorithm>
#include <iostream>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_table.hpp"
#include "commands/commands.hpp"

namespace {

using AddSubcommand = prtlight::cli::Subcommand (*)(CLI::App&);

struct Entry {
  const char* name;
  AddSubcommand add;
};

// What this library implements. The light build (PRTLIGHT_CLI_LIGHT) has the commands that need
// no image codecs, GL or Embree; the others appear in its --help and nowhere else, since the
// launcher sends them to the full library.
constexpr Entry kImplemented[] = {
    {"light", prtlight::cli::addLight},     {"rotate", prtlight::cli::addRotate},
    {"eval", prtlight::cli::addEval},       {"export", prtlight::cli::addExport},
    {"merge", prtlight::cli::addMerge},     {"probe", prtlight::cli::addProbe},
    {"info", prtlight::cli::addInfo},       {"relight", prtlight::cli::addRelight},
#ifndef PRTLIGHT_CLI_LIGHT
    {"project", prtlight::cli::addProject}, {"irradiance-map", prtlight::cli::addIrradianceMap},
    {"haar", prtlight::cli::addHaar},       {"bake", prtlight::cli::addBake},
    {"render", prtlight::cli::addRender},
#endif
};

prtlight::cli::Subcommand addListedOnly(CLI::App& app, const prtlight::cli::CommandInfo& info) {
  CLI::App* command = app.add_subcommand(info.name, info.description);
  command->allow_extras();
  return {command, [name = std::string(info.name)] {
            throw prtlight::Error("\"" + name + "\" is served by the full CLI library");
          }};
}

} // namespace

extern "C" int prtlight_cli_main(int argc, char** argv) {
  CLI::App app{"prtlight: spherical-harmonic lighting tools (docs/cli.md)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("prtlight ") + PRTLIGHT_VERSION);
  std::vector<prtlight::cli::Subcommand> subcommands;
  for (const prtlight::cli::CommandInfo& info : prtlight::cli::kCommands) {
    const Entry* entry = nullptr;
    for (const Entry& e : kImplemented)
      if (std::string_view(e.name) == info.name) entry = &e;
    subcommands.push_back(entry ? entry->add(app) : addListedOnly(app, info));
  }

  // An unknown command word is named as such (CLI11 would say "A subcommand is required").
  if (argc >= 2 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const auto& s : subcommands) {
      known = known || s.command->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + s.command->get_name();
    }
    if (!known) {
      std::cerr << "prtlight: error: unknown command \"" << argv[1] << "\" (commands: " << names
                << "; see prtlight --help)\n";
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    // Point at the help of the deepest command the words named: `prtlight light --help`.
    std::string where = "prtlight";
    const CLI::App* level = &app;
    for (int i = 1; i < argc && level; ++i) {
      const CLI::App* next = nullptr;
      for (const CLI::App* sub : level->get_subcommands([](const CLI::App*) { return true; }))
        if (sub->get_name() == argv[i]) next = sub;
      if (!next) break;
      where += " " + next->get_name();
      level = next;
    }
    std::cerr << "prtlight: error: " << msg << " (see " << where << " --help)\n";
    return 2;
  }

  try {
    for (const auto& s : subcommands)
      if (s.command->parsed()) s.run();
  } catch (const prtlight::Error& e) {
    std::cerr << "prtlight: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "prtlight: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "prtlight: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
