// `prtlight info`: describe a volume file.
#include "commands.hpp"

#include <prtlight/io/volume_file.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string input;
};

} // namespace

Subcommand addInfo(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* infoCmd = app.add_subcommand("info", describe("info"));
  infoCmd->add_option("volume", o.input, "volume file")->required();
  return {infoCmd, [stored] {
            Options& a = *stored;
            const io::VolumeFileInfo i = io::inspectVolume(a.input);
            const auto& g = i.grid;
            nlohmann::json j = {{"version", i.version},
                                {"dims", {g.dims.x, g.dims.y, g.dims.z}},
                                {"order", g.order},
                                {"bounds_min", {g.boundsMin.x, g.boundsMin.y, g.boundsMin.z}},
                                {"bounds_max", {g.boundsMax.x, g.boundsMax.y, g.boundsMax.z}},
                                {"probes", g.probeCount()},
                                {"probe_range", {i.probeBegin, i.probeEnd}},
                                {"shard", {i.shardIndex, i.shardCount}},
                                {"gradients", i.hasGradients},
                                {"validity", i.hasValidity},
                                {"depth_moments", i.hasDepth},
                                {"bytes", i.fileBytes},
                                {"checksum", "ok"}};
            j["kind"] = i.skyOrder > 0 ? "transfer" : "radiance";
            if (i.skyOrder > 0) j["sky_order"] = i.skyOrder;
            const BakeRecord& b = i.bake;
            if (b.faceSize > 0) {
              static const char* kGradients[] = {"none", "neighbours", "analytic", "captures"};
              char hash[17];
              std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)b.sceneHash);
              j["bake"] = {{"face_size", b.faceSize},
                           {"quadrature", b.raysPerTexel == 0 ? std::string("texel centres")
                                                              : std::to_string(b.raysPerTexel) +
                                                                    " jittered rays per texel"},
                           {"bounces", b.bounces},
                           {"light_samples", b.lightSamples},
                           {"bounce_sky_samples", b.bounceSkySamples},
                           {"bounce_light_samples", b.bounceLightSamples},
                           {"gradients", kGradients[std::uint32_t(b.gradients) & 3]},
                           {"gradient_limiter",
                            b.gradientLimiter ? "monotonized central, extremum-aware" : "none"},
                           {"scene_hash", hash},
                           {"content", volumeContentName(b.content)}};
              nlohmann::json perPixel = nlohmann::json::array();
              for (int li = 0; li < 32; ++li)
                if (b.perPixelLights & (1u << li)) perPixel.push_back(li);
              j["bake"]["per_pixel_lights"] = perPixel;
            }
            emitJson(j, "");
          }};
}

} // namespace prtlight::cli
