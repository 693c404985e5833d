#pragma once
// The commands, in the order `prtlight --help` lists them: name, one-line description, and whether
// the command needs the heavy libraries (image codecs, GL, Embree). The launcher serves every
// other command, and the top-level help, from the light CLI library (libprtlight_cli_light.so),
// which loads in milliseconds where OpenImageIO alone brings 260 shared libraries and 0.27 s.
// Header-only: the launcher includes it and links nothing else.
#include <string_view>

namespace prtlight::cli {

struct CommandInfo {
  const char* name;
  const char* description;
  bool heavy;
};

inline constexpr CommandInfo kCommands[] = {
    {"light", "project an analytic light to SH", false},
    {"project", "project an environment map to SH", true},
    {"rotate", "rotate coefficients (active: a light at d moves to R d)", false},
    {"eval", "evaluate radiance (or irradiance) at a direction", false},
    {"irradiance-map", "lat-long irradiance map of an environment map", true},
    {"export", "convert coefficients to another convention or format", false},
    {"haar", "Haar wavelet approximation of an environment map on cube faces", true},
    {"bake", "bake the scene's radiance volume by ray casting (Embree)", true},
    {"relight", "a transfer volume's radiance volume under a sky, without a re-bake", false},
    {"merge", "join shard files into one volume", false},
    {"probe", "look a volume up at a point", false},
    {"info", "describe a volume file", false},
    {"render", "render a scene file offscreen (docs/scene.md)", true},
};

inline constexpr const CommandInfo* findCommand(std::string_view name) {
  for (const CommandInfo& c : kCommands)
    if (name == c.name) return &c;
  return nullptr;
}

// The description of a command in the table (the add functions use it, so --help has one source).
inline constexpr const char* describe(std::string_view name) {
  const CommandInfo* c = findCommand(name);
  return c ? c->description : "";
}

} // namespace prtlight::cli
