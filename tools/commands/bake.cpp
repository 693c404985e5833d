// `prtlight bake`: bake the scene's radiance volume by ray casting (Embree).
#include "commands.hpp"

#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/texture_io.hpp>
#include <prtlight/io/volume_file.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <set>
#include <string>
#include <unistd.h>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string out;
  std::string input;
  int bakeFace = 32;
  int bounces = 0;
  int checkpoints = 1;
  int raysPerTexel = 4, lightSamples = 256;
  std::string limiter = "mc";
  std::string shard;
  std::string gradients = "auto";
  int transferSkyOrder = 0;
  std::string content = "everything";
};

// Checkpointed bakes: the probe range is cut into `pieces` equal runs, each written atomically as
// OUT.partK-of-N once baked. A rerun after an interruption reuses every piece file that is valid
// (checksum) and covers the expected probes of the same grid, and bakes the rest. Probes are
// deterministic, so the result has the same bytes as an uninterrupted bake.
std::string checkpointPath(const std::string& out, int k, int pieces) {
  return io::siblingPath(out, ".part" + std::to_string(k) + "-of-" + std::to_string(pieces));
}

using Progress = std::function<void(std::size_t, std::size_t)>;

// Whether a checkpoint file read back covers probes [b, e) of this grid, baked with this record.
bool pieceMatches(const io::VolumeFileInfo& info, std::size_t b, std::size_t e,
                  const VolumeGrid& grid, const BakeRecord& expected) {
  const auto& g = info.grid;
  return info.probeBegin == b && info.probeEnd == e && g.dims == grid.dims &&
         g.order == grid.order && g.boundsMin == grid.boundsMin && g.boundsMax == grid.boundsMax &&
         info.bake == expected;
}

// What the checkpoint loop does with one kind of volume (radiance or transfer).
template <class Volume> struct PieceKind {
  // Reads a piece file; true when it is usable for [b, e). May throw (corrupt: baked again).
  std::function<bool(const std::string& path, std::size_t b, std::size_t e, Volume& piece)> read;
  std::function<Volume(std::size_t b, std::size_t e, const Progress& progress)> bake;
  std::function<void(const std::string& path, const Volume& piece, std::size_t b, std::size_t e,
                     int k)>
      write;
  // Takes the piece's probes into the result.
  std::function<void(const std::string& path, const Volume& piece, std::size_t b, std::size_t e)>
      keep;
};

// The probe range cut into `pieces` runs, each reused from its file when valid, else baked and
// written; a piece of another scene, or baked with other settings, is never reused.
template <class Volume>
void bakePieces(const std::string& out, int pieces, std::size_t begin, std::size_t end,
                const Progress& progress, const PieceKind<Volume>& kind) {
  const std::size_t total = end - begin;
  // Fault injection for the resume test: die by SIGKILL after writing this many pieces.
  const char* killAfter = std::getenv("PRTLIGHT_FAULT_KILL_AFTER_PIECES");
  int written = 0, reused = 0;
  std::size_t done = 0;
  for (int k = 0; k < pieces; ++k) {
    const std::size_t b = begin + total * k / pieces, e = begin + total * (k + 1) / pieces;
    const std::string path = checkpointPath(out, k, pieces);
    Volume piece;
    bool have = false;
    if (std::filesystem::exists(path)) {
      try {
        have = kind.read(path, b, e, piece);
      } catch (const Error&) {
        have = false; // corrupt or foreign: baked again below
      }
      if (!have) std::cerr << "prtlight: re-baking checkpoint " << path << " (unusable)\n";
    }
    if (have) {
      ++reused;
    } else {
      piece = kind.bake(b, e, [&](std::size_t d, std::size_t) {
        if (progress) progress(done + d, total);
      });
      kind.write(path, piece, b, e, k);
      ++written;
      if (killAfter && written >= std::atoi(killAfter)) std::raise(SIGKILL);
    }
    kind.keep(path, piece, b, e);
    done += e - b;
    if (progress) progress(done, total);
  }
  if (reused > 0)
    std::cerr << "prtlight: resumed: " << reused << " of " << pieces
              << " checkpoints were already baked\n";
}

RadianceVolume bakeWithCheckpoints(const Scene& scene, const bake::BakeSettings& settings,
                                   std::size_t begin, std::size_t end, const std::string& out,
                                   int pieces, const Progress& progress) {
  if (pieces <= 1) return bake::bakeVolume(scene, settings, begin, end, progress);
  RadianceVolume v(settings.grid, settings.analyticGradients);
  const BakeRecord expected = bake::bakeRecord(scene, settings);
  v.bake = expected;
  const std::size_t n = v.coeffsPerProbe() * 3;
  PieceKind<RadianceVolume> kind;
  kind.read = [&](const std::string& path, std::size_t b, std::size_t e, RadianceVolume& piece) {
    io::VolumeFileInfo info;
    piece = io::readVolume(path, &info);
    return pieceMatches(info, b, e, settings.grid, expected);
  };
  kind.bake = [&](std::size_t b, std::size_t e, const Progress& p) {
    RadianceVolume piece = bake::bakeVolume(scene, settings, b, e, p);
    if (!settings.analyticGradients) piece.gradients.clear();
    return piece;
  };
  kind.write = [&](const std::string& path, const RadianceVolume& piece, std::size_t b,
                   std::size_t e, int k) {
    io::writeVolume(path, piece, b, e, std::uint32_t(k), std::uint32_t(pieces));
  };
  kind.keep = [&](const std::string& path, const RadianceVolume& piece, std::size_t b,
                  std::size_t e) {
    std::copy(piece.coeffs.begin() + b * n, piece.coeffs.begin() + e * n, v.coeffs.begin() + b * n);
    std::copy(piece.valid.begin() + b, piece.valid.begin() + e, v.valid.begin() + b);
    if (!piece.depth.empty()) {
      if (v.depth.empty()) v.depth.assign(v.grid.probeCount() * 12, 0.0f);
      std::copy(piece.depth.begin() + b * 12, piece.depth.begin() + e * 12,
                v.depth.begin() + b * 12);
    }
    if (settings.analyticGradients) {
      if (piece.gradients.empty()) // a checkpoint from a bake without them: bake it again
        throw Error("checkpoint " + path + " has no gradients; delete it to re-bake");
      std::copy(piece.gradients.begin() + b * 3 * n, piece.gradients.begin() + e * 3 * n,
                v.gradients.begin() + b * 3 * n);
    }
  };
  bakePieces(out, pieces, begin, end, progress, kind);
  return v;
}

// The same for transfer bakes (docs/relighting.md): pieces are transfer-volume shard files.
TransferVolume bakeTransferWithCheckpoints(const Scene& scene, const bake::BakeSettings& settings,
                                           int skyOrder, std::size_t begin, std::size_t end,
                                           const std::string& out, int pieces,
                                           const Progress& progress) {
  if (pieces <= 1) return bake::bakeTransferVolume(scene, settings, skyOrder, begin, end, progress);
  Scene withoutSky = scene;
  withoutSky.environment = ShRgb();
  const BakeRecord expected = bake::bakeRecord(withoutSky, settings);
  TransferVolume v;
  PieceKind<TransferVolume> kind;
  kind.read = [&](const std::string& path, std::size_t b, std::size_t e, TransferVolume& piece) {
    io::VolumeFileInfo info;
    piece = io::readTransferVolume(path, &info); // a radiance piece throws: baked again
    return pieceMatches(info, b, e, settings.grid, expected) && info.skyOrder == skyOrder;
  };
  kind.bake = [&](std::size_t b, std::size_t e, const Progress& p) {
    return bake::bakeTransferVolume(scene, settings, skyOrder, b, e, p);
  };
  kind.write = [&](const std::string& path, const TransferVolume& piece, std::size_t b,
                   std::size_t e, int k) {
    io::writeTransferVolume(path, piece, b, e, std::uint32_t(k), std::uint32_t(pieces));
  };
  kind.keep = [&](const std::string&, const TransferVolume& piece, std::size_t b, std::size_t e) {
    if (v.constant.empty()) v = piece; // the shape (and this piece's probes)
    copyProbes(piece, b, e, v);
  };
  bakePieces(out, pieces, begin, end, progress, kind);
  return v;
}

// When most probes came out invalid (inside geometry), the usual cause is a mesh facing the wrong
// way: a room's walls facing out. Rays from a sample of the invalid probes name the mesh they hit
// from behind most often.
void warnWhenMostProbesAreInvalid(const Scene& scene, const VolumeGrid& grid,
                                  const std::vector<std::uint8_t>& valid, std::size_t begin,
                                  std::size_t end) {
  std::vector<std::size_t> invalid;
  for (std::size_t p = begin; p < end; ++p)
    if (!valid[p]) invalid.push_back(p);
  if (end <= begin || 2 * invalid.size() <= end - begin || scene.meshes.empty()) return;
  const bake::RayScene rays(scene);
  std::vector<std::size_t> hits(scene.meshes.size(), 0);
  const std::size_t stride = std::max<std::size_t>(1, invalid.size() / 64);
  for (std::size_t k = 0; k < invalid.size(); k += stride) {
    const glm::vec3 p(grid.probePosition(invalid[k]));
    for (int i = 0; i < 256; ++i) { // a spherical Fibonacci set of directions
      const double z = 1.0 - (i + 0.5) / 128.0, r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double phi = 2.399963229728653 * i;
      const glm::vec3 d(float(r * std::cos(phi)), float(z), float(r * std::sin(phi)));
      const auto h = rays.intersect(p, d, 1e30f);
      if (h.hit && h.backFace) ++hits[std::size_t(h.mesh)];
    }
  }
  const std::size_t worst = std::size_t(std::max_element(hits.begin(), hits.end()) - hits.begin());
  std::cerr << "prtlight: warning: " << invalid.size() << " of " << end - begin
            << " probes are invalid (inside geometry)";
  if (hits[worst] > 0)
    std::cerr << "; their rays meet " << scene.meshes[worst].name
              << " from behind most often: if it is a room, give it \"faces\": \"flip\" (or "
                 "\"auto\")";
  std::cerr << "\n";
}

void removeCheckpoints(const std::string& out, int pieces) {
  if (pieces <= 1) return;
  for (int k = 0; k < pieces; ++k) {
    std::error_code ec;
    std::filesystem::remove(checkpointPath(out, k, pieces), ec);
  }
}

// What the scene's textures cost the bake in memory: the TextureSystem's tiles, under its limit.
void reportTextureMemory(const Scene& scene) {
  std::set<const Texture*> textures;
  std::int64_t texels = 0;
  for (const Material& m : scene.materials)
    if (m.albedoTexture && textures.insert(m.albedoTexture.get()).second)
      texels += std::int64_t(m.albedoTexture->width) * m.albedoTexture->height;
  if (textures.empty()) return;
  std::fprintf(stderr,
               "prtlight: %zu texture(s), %.1f Mtexels; the texture cache holds %.1f MB of its "
               "%.0f MB limit\n",
               textures.size(), double(texels) / 1e6,
               double(io::textureCacheUsedBytes()) / (1024.0 * 1024.0),
               double(io::textureCacheLimitBytes()) / (1024.0 * 1024.0));
}

} // namespace

Subcommand addBake(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* bakeCmd = app.add_subcommand("bake", describe("bake"));
  bakeCmd->add_option("scene", o.input, "scene JSON with a \"volume\" section")->required();
  bakeCmd->add_option("--shard", o.shard,
                      "K/N: bake only the K-th of N equal probe ranges (0-based)");
  bakeCmd->add_option("--face", o.bakeFace, "virtual cube face size per probe")->default_str("32");
  bakeCmd
      ->add_option("--rays-per-texel", o.raysPerTexel,
                   "jittered rays per cube texel (0: one through each texel's centre)")
      ->default_str("4")
      ->check(CLI::Range(0, 64));
  bakeCmd
      ->add_option("--light-samples", o.lightSamples,
                   "shadow rays per spherical light at each probe (partial visibility)")
      ->default_str("256")
      ->check(CLI::Range(1, 65536));
  bakeCmd
      ->add_option("--gradients", o.gradients,
                   "auto (analytic at orders 2..5, else neighbours), neighbours (central "
                   "differences between probes) or analytic (Annen04)")
      ->default_str("auto");
  bakeCmd
      ->add_option("--gradient-limiter", o.limiter,
                   "mc: slope-limit the gradients (monotonized central, extremum-aware; "
                   "docs/volume.md), so that extrapolation never overshoots a shadow edge; none: "
                   "as computed")
      ->default_str("mc");
  bakeCmd
      ->add_option("--bounces", o.bounces,
                   "0: emitters and sky; 1: surfaces lit directly; N (up to 16): N bounces through "
                   "the volume")
      ->default_str("0");
  bakeCmd
      ->add_option("--checkpoints", o.checkpoints,
                   "bake in N pieces, each saved as OUT.partK-of-N; a rerun resumes from them")
      ->default_str("1")
      ->check(CLI::Range(1, 100000));
  bakeCmd
      ->add_option(
          "--transfer", o.transferSkyOrder,
          "M: bake a transfer volume for skies of SH order M instead (relight it under any "
          "sky with prtlight relight; the scene's own sky is ignored)")
      ->check(CLI::Range(1, 8));
  bakeCmd
      ->add_option("--content", o.content,
                   "everything; sky-indirect (no direct light from the spherical lights and the "
                   "sky's disc and directional terms: the renderer draws those); indirect (no "
                   "direct light at all). Bounces always carry all the light (docs/volume.md)")
      ->default_str("everything");
  addOut(bakeCmd, o.out, true);
  return {bakeCmd, [stored] {
            Options& a = *stored;
            std::uint32_t shardIndex = 0, shardCount = 1;
            if (!a.shard.empty()) {
              const auto slash = a.shard.find('/');
              auto toUint = [&](const std::string& t) {
                if (t.empty() || t.size() > 6 ||
                    t.find_first_not_of("0123456789") != std::string::npos)
                  throw Error("--shard expects K/N with 0 <= K < N, got \"" + a.shard + "\"");
                return std::uint32_t(std::stoul(t));
              };
              if (slash == std::string::npos)
                throw Error("--shard expects K/N, got \"" + a.shard + "\"");
              shardIndex = toUint(a.shard.substr(0, slash));
              shardCount = toUint(a.shard.substr(slash + 1));
              if (shardCount == 0 || shardIndex >= shardCount)
                throw Error("--shard expects K/N with 0 <= K < N, got \"" + a.shard + "\"");
            }
            // The output is checked before the work: a night-long bake must not die at its end.
            if (a.transferSkyOrder > 0 && a.out == "-")
              throw Error("--transfer needs a file for -o");
            if (a.checkpoints > 1 && a.out == "-")
              throw Error("--checkpoints needs a file for -o (the pieces are written beside it)");
            io::checkOutputPath(a.out, "-o");
            io::refuseOutputThatIsInput(a.out, {a.input}, "-o");
            const io::OutputLock lock(a.out); // one bake (or merge, relight) per output at a time
            VolumeContent content = VolumeContent::Everything;
            if (a.content == "sky-indirect")
              content = VolumeContent::SkyAndIndirect;
            else if (a.content == "indirect")
              content = VolumeContent::IndirectOnly;
            else if (a.content != "everything")
              throw Error("--content must be everything, sky-indirect or indirect, got \"" +
                          a.content + "\"");
            const Scene scene = io::loadScene(a.input);
            printLoadWarnings(scene);
            if (!scene.volume) throw Error("\"" + a.input + "\" has no \"volume\" section");
            bake::BakeSettings settings;
            settings.grid = *scene.volume;
            settings.faceSize = a.bakeFace;
            settings.raysPerTexel = a.raysPerTexel;
            settings.lightSamples = a.lightSamples;
            settings.bounces = a.bounces;
            settings.content = content;
            if (a.gradients != "auto" && a.gradients != "neighbours" && a.gradients != "analytic")
              throw Error("--gradients must be auto, neighbours or analytic, got \"" + a.gradients +
                          "\"");
            // Analytic and slope-limited: never measured worse than trilinear by more than 1 %, and
            // 2.5x better near lights (docs/volume.md, "Gradient lookups").
            settings.analyticGradients =
                a.gradients == "analytic" ||
                (a.gradients == "auto" && settings.grid.order >= 2 && settings.grid.order <= 5);
            if (a.limiter != "mc" && a.limiter != "none")
              throw Error("--gradient-limiter must be mc or none, got \"" + a.limiter + "\"");
            const bool limit = a.limiter == "mc";
            const std::size_t total = settings.grid.probeCount();
            const std::size_t begin = total * shardIndex / shardCount,
                              end = total * (shardIndex + 1) / shardCount;
            const bool terminal = isatty(2);
            const auto start = std::chrono::steady_clock::now();
            auto progress = [&](std::size_t done, std::size_t all) {
              if (!terminal) return;
              const double s =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              const double eta = done > 0 ? s * double(all - done) / double(done) : 0.0;
              std::fprintf(stderr, "\rbaking %zu/%zu probes (%.0f%%), ETA %.0f s   ", done, all,
                           all ? 100.0 * double(done) / double(all) : 100.0, eta);
              if (done == all) std::fprintf(stderr, "\n");
            };
            if (a.transferSkyOrder > 0) {
              const TransferVolume t = bakeTransferWithCheckpoints(
                  scene, settings, a.transferSkyOrder, begin, end, a.out, a.checkpoints, progress);
              io::writeTransferVolume(a.out, t, begin, end, shardIndex, shardCount);
              removeCheckpoints(a.out, a.checkpoints);
              warnWhenMostProbesAreInvalid(scene, t.grid, t.valid, begin, end);
              reportTextureMemory(scene);
              return;
            }
            RadianceVolume v =
                bakeWithCheckpoints(scene, settings, begin, end, a.out, a.checkpoints, progress);
            if (settings.analyticGradients) {
              // per probe: kept in every shard
            } else if (shardCount == 1) {
              gradientsFromNeighbours(v);
            } else {
              v.gradients.clear(); // neighbours across shards are only known at merge time
            }
            if (limit && shardCount == 1)
              limitGradients(v);
            else if (limit)
              v.bake.gradientLimiter = 1; // merge applies it: limiting needs every neighbour
            io::writeVolume(a.out, v, begin, end, shardIndex, shardCount);
            removeCheckpoints(a.out, a.checkpoints);
            warnWhenMostProbesAreInvalid(scene, v.grid, v.valid, begin, end);
            reportTextureMemory(scene);
          }};
}

} // namespace prtlight::cli
