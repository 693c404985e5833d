// The defects of issue 14, each as a user meets it: one clean error line and a non-zero exit (or
// the right result), and an output file that was there before is byte-identical afterwards.
#include <prtlight/io/image_io.hpp>
#include <prtlight/testing/tolerance.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <glm/vec3.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using namespace prtlight::cli_test;
using nlohmann::json;

namespace {

const std::string kPrecious = "precious bytes that must survive\n";
const std::string kRegressions = PRTLIGHT_FUZZ_REGRESSIONS;

// A fresh output path holding kPrecious.
std::string preciousFile(const std::string& name) {
  return writeFile(name, kPrecious);
}

// Runs args, which must fail cleanly with `expect` in its one stderr line, and checks that `out`
// (when given) still holds kPrecious and that no temporary sibling was left beside it.
void expectRefusal(const std::string& args, const std::string& expect, const std::string& out = "",
                   const std::string& prefix = "") {
  const Result r = run(args, prefix);
  EXPECT_NE(r.code, 0) << args;
  EXPECT_LT(r.code, 128) << "killed or crashed: " << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\nstderr: " << r.err;
  EXPECT_EQ(r.err.rfind("prtlight: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << args << "\nstderr: " << r.err;
  if (out.empty()) return;
  EXPECT_TRUE(slurp(out) == kPrecious) << out << " was changed by: " << args;
  const fs::path target(out);
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    EXPECT_EQ(e.path().filename().string().rfind("." + target.filename().string() + ".tmp", 0),
              std::string::npos)
        << "temporary file left behind: " << e.path();
}

std::string sceneWithMesh(const std::string& name, const std::string& meshEntry) {
  return writeFile(name, R"({"meshes": [)" + meshEntry + R"(],
    "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0.2, 0.2, 0.2]}}],
    "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]}})");
}

// A character device of our own in the scratch folder (null: 1,3; full: 1,7), so that a CLI that
// wrongly replaces its target replaces this node, not the machine's /dev/null. Empty when the
// process may not create device nodes (not root).
std::string scratchDevice(const std::string& name, unsigned minor) {
  const fs::path p = scratchDir() / (std::to_string(getpid()) + "-" + name);
  fs::remove(p);
  if (::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, minor)) != 0) return "";
  return p.string();
}

bool isCharacterDevice(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

bool sanitized() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return true;
#else
  return false;
#endif
}

} // namespace

// Defect 1: 40 glTF nodes that each list the next twice are 2^39 instances.
TEST(CliReliability, SharedGltfNodesAreBoundedNotExpanded) {
  const std::string gltf = kRegressions + "/gltf/node_dag_2pow39_instances.gltf";
  const std::string scene = sceneWithMesh("dag.json", R"({"gltf": ")" + gltf + R"("})");
  const std::string out = preciousFile("dag.vol"), image = preciousFile("dag.png");
  expectRefusal("bake " + scene + " -o " + out, "more than 100000 node instances", out);
  expectRefusal("render " + scene + " --backend cpu --size 8x8 -o " + image,
                "more than 100000 node instances", image);
}

// Defect 2: a full disk, met here as a file-size limit (`ulimit -f`, so the write fails with
// EFBIG) and as /dev/full (ENOSPC), for every output format.
TEST(CliReliability, FailedWritesKeepTheOldFileInEveryFormat) {
  const std::string limit = "ulimit -f 2;"; // 1 KiB (512-byte blocks) or 2 KiB: below every output
  const std::string forest = kForest;
  const std::string json = preciousFile("full.json");
  expectRefusal("light directional --dir 0,1,0 --order 8 -o " + json, "too large", json, limit);
  for (const std::string ext : {"png", "jpg", "exr", "hdr", "tif"}) {
    const std::string out = preciousFile("full." + ext);
    expectRefusal("irradiance-map " + forest + " --order 3 --size 256x128 -o " + out, "too large",
                  out, limit);
  }
  const std::string scene = sceneWithMesh("full_scene.json", R"({"sphere": {"radius": 0.5}})");
  const std::string vol = preciousFile("full.vol");
  expectRefusal("bake " + scene + " --face 8 -o " + vol, "too large", vol, limit);
  const std::string full = scratchDevice("full", 7);
  if (full.empty()) GTEST_SKIP() << "cannot create a device node (not root): the ENOSPC case";
  expectRefusal("light directional --dir 0,1,0 --order 3 -o " + full, "No space left");
  EXPECT_TRUE(isCharacterDevice(full)) << full << " (a full device) was replaced";
  fs::remove(full);
}

// Defect 4: outputs that are not regular files are written through, never replaced.
TEST(CliReliability, DevicesFifosAndSymlinksAreWrittenThrough) {
  if (const std::string null = scratchDevice("null", 3); !null.empty()) {
    const Result r = run("light directional --dir 0,1,0 --order 3 -o " + null);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(isCharacterDevice(null)) << null << " (a null device) was replaced";
    fs::remove(null);
  }

  const Result dash = run("light directional --dir 0,1,0 --order 2 -o -");
  ASSERT_EQ(dash.code, 0) << dash.err;
  EXPECT_EQ(json::parse(dash.out)["order"], 2);

  const fs::path target = scratchDir() / (std::to_string(getpid()) + "-link-target.json");
  const fs::path link = scratchDir() / (std::to_string(getpid()) + "-link.json");
  fs::remove(link);
  fs::remove(target);
  fs::create_symlink(target.filename(), link);
  const Result viaLink = run("light directional --dir 0,1,0 --order 2 -o " + link.string());
  ASSERT_EQ(viaLink.code, 0) << viaLink.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link))) << "the symlink was replaced";
  EXPECT_EQ(json::parse(slurp(target))["order"], 2);

  const fs::path fifo = scratchDir() / (std::to_string(getpid()) + "-nobody-reads");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectRefusal("light directional --dir 0,1,0 --order 2 -o " + fifo.string(),
                "nothing is reading it");
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::remove(fifo);

  const std::string folder = (scratchDir() / (std::to_string(getpid()) + "-a-folder")).string();
  fs::create_directories(folder);
  expectRefusal("light directional --dir 0,1,0 --order 2 -o " + folder, "it is a folder");
  EXPECT_TRUE(fs::is_directory(folder));
}

// Defect 5: low memory. Thread creation in a library's static constructor used to abort the
// process before main; now every outcome is a result or one error line.
TEST(CliReliability, LowMemoryIsAResultOrOneErrorLine) {
  if (sanitized()) GTEST_SKIP() << "the sanitizers' shadow memory does not fit under ulimit -v";
  // `light` is served by the light library; `project` loads the full one, whose libraries start
  // threads in their static constructors (the case that used to abort before main). Between
  // about 600 and 660 MB those constructors throw std::bad_alloc or crash (OpenImageIO's string
  // table); the sweep crosses that band in steps smaller than it.
  std::vector<std::pair<std::string, int>> runs;
  for (int limit : {300000, 450000, 600000, 800000})
    runs.emplace_back("light directional --dir 0,1,0 --order 3", limit);
  for (int limit = 300000; limit <= 900000; limit += 10000)
    runs.emplace_back("project " + kForest + " --order 2", limit);
  for (const auto& [command, limit] : runs) {
    const Result r = run(command, "ulimit -v " + std::to_string(limit) + ";");
    EXPECT_LT(r.code, 128) << "killed at ulimit -v " << limit << ": " << command << "\n" << r.err;
    if (r.code == 0) {
      EXPECT_FALSE(json::parse(r.out)["coeffs"].empty());
    } else {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << limit << ": " << r.err;
      EXPECT_EQ(r.err.rfind("prtlight: error: ", 0), 0u) << limit << ": " << r.err;
    }
  }
}

// Defect 6: values that overflow float are refused where they enter, and results that are not
// finite are never written.
TEST(CliReliability, OverflowIsRefusedNotWritten) {
  const std::string out = preciousFile("overflow.vol");
  const std::string huge = writeFile("huge_intensity.json", R"({"meshes": [{"sphere": {}}],
    "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [1, 1, 1]}, "intensity": 1e39}],
    "volume": {"min": [-3, -3, -3], "max": [3, 3, 3], "dims": [2, 2, 2]}})");
  expectRefusal("bake " + huge + " -o " + out, "environment[0].intensity: is outside float range",
                out);
  const std::string product = writeFile("huge_product.json", R"({"meshes": [{"sphere": {}}],
    "environment": [{"hemisphere": {"sky": [3e38, 1, 1], "ground": [1, 1, 1]}, "intensity": 3e38}],
    "volume": {"min": [-3, -3, -3], "max": [3, 3, 3], "dims": [2, 2, 2]}})");
  expectRefusal("bake " + product + " -o " + out, "environment[0]: its light overflows", out);
  const std::string coeffs = writeFile(
      "huge_coeffs.json",
      R"({"order": 2, "coeffs": [[1e308, 1e308, 1e308], [0, 0, 0], [1e308, 0, 0], [0, 0, 0]]})");
  const std::string json = preciousFile("overflow.json");
  expectRefusal("eval " + coeffs + " --dir 0,1,0 --irradiance -o " + json,
                "the result is not finite (irradiance[0])", json);
  // A volume that holds inf, with a valid checksum, is refused at open, not at every lookup.
  expectRefusal("info " + kRegressions + "/volume_file/inf_coefficient_valid_checksum.vol",
                "holds a non-finite value");
  expectRefusal("probe " + kRegressions + "/volume_file/nan_coefficient_valid_checksum.vol" +
                    " --at 0,0,0",
                "holds a non-finite value");
}

// Defect 7: what the loaders used to accept silently.
TEST(CliReliability, LoadersRefuseWhatTheyCannotRead) {
  const std::string out = preciousFile("lenient.vol");
  for (const char* obj : {"vertex_nan", "vertex_inf", "vertex_abc", "vertex_overflows_float"}) {
    const std::string path = kRegressions + "/obj/" + obj + ".obj";
    expectRefusal("bake " + sceneWithMesh("lenient.json", R"({"obj": ")" + path + R"("})") +
                      " -o " + out,
                  "line ", out);
  }
  expectRefusal("bake " +
                    sceneWithMesh("vec2.json", R"({"gltf": ")" + kRegressions +
                                                   R"(/gltf/position_accessor_vec2.gltf"})") +
                    " -o " + out,
                "must be VEC3 for POSITION and NORMAL, not VEC2", out);
  expectRefusal("bake " + sceneWithMesh("two_kinds.json", R"({"obj": "a.obj", "sphere": {}})") +
                    " -o " + out,
                "names both \"obj\" and \"sphere\"", out);
  const std::string twoTerms = writeFile("two_terms.json", R"({"meshes": [{"sphere": {}}],
    "environment": [{"directional": {"dir": [0, 1, 0]}, "hemisphere": {"sky": [1, 1, 1], "ground": [0, 0, 0]}}],
    "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]}})");
  expectRefusal("bake " + twoTerms + " -o " + out, "names both \"directional\" and \"hemisphere\"",
                out);
  for (const char* order : {"1", "6", "2.5"}) {
    const std::string scene = writeFile("order.json", R"({"meshes": [{"sphere": {}}],
      "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2], "order": )" +
                                                          std::string(order) + "}}");
    expectRefusal("bake " + scene + " -o " + out, "volume.order: must be an integer within 2..5",
                  out);
  }
}

// Defect 8: messages that say what happened.
TEST(CliReliability, MessagesNameTheRealProblem) {
  const std::string folder = (scratchDir() / (std::to_string(getpid()) + "-input-folder")).string();
  fs::create_directories(folder);
  expectRefusal("info " + folder, "it is a folder");
  expectRefusal("project " + folder + " --order 2", "it is a folder");
  expectRefusal("render " + folder + " -o x.png", "it is a folder");
  expectRefusal("eval " + folder + " --dir 0,1,0", "it is a folder");
  expectRefusal("light directional --dir 0,1,0 --order 2 -o " + folder, "it is a folder");
  expectRefusal("info " + kRegressions + "/volume_file/forged_payload_size_valid_checksum.vol",
                "records a payload of");
  // One --size limit, the same words from every command that takes one.
  expectRefusal("render " + kForest + " --size 20000x10 -o x.png", "within 1..16384 per side");
  expectRefusal("irradiance-map " + kForest + " --order 3 --size 20000x10 -o x.png",
                "within 1..16384 per side");
}

TEST(CliReliability, InfoShowsTheDepthMomentsFlag) {
  const std::string scene = sceneWithMesh("info_scene.json", R"({"sphere": {"radius": 0.5}})");
  const std::string vol = writeFile("info.vol", "");
  const Result bake = run("bake " + scene + " --face 8 -o " + vol);
  ASSERT_EQ(bake.code, 0) << bake.err;
  const Result info = run("info " + vol);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_TRUE(json::parse(info.out).contains("depth_moments")) << info.out;
}

// Defect 3: a second command aimed at an output another one is building is refused.
TEST(CliReliability, ConcurrentWritersToOneOutputAreRefused) {
  const std::string scene = sceneWithMesh("locked_scene.json", R"({"sphere": {"radius": 0.5}})");
  const std::string out = preciousFile("locked.vol");
  // The lock as another bake holds it: flock on OUT.lock (docs/reliability.md).
  const std::string lockPath = out + ".lock";
  const int fd = ::open(lockPath.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  expectRefusal("bake " + scene + " --face 8 --checkpoints 2 -o " + out,
                "is being written by another prtlight command", out);
  expectRefusal("merge " + out + " -o " + out, "is being written by another prtlight command", out);
  ::close(fd);
  fs::remove(lockPath); // the test's own file: prtlight leaves a lock it did not make in place
  const Result free = run("bake " + scene + " --face 8 --checkpoints 2 -o " + out);
  EXPECT_EQ(free.code, 0) << free.err;
  EXPECT_FALSE(fs::exists(lockPath)) << "the lock file outlived the bake";
}

// ---- Issue 36: the second reliability pass. One test per defect, through the real CLI. ----

namespace {

// Every file in `folder` whose name starts with `prefix`, for "nothing was left behind".
std::vector<std::string> filesStartingWith(const fs::path& folder, const std::string& prefix) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.path().filename().string().rfind(prefix, 0) == 0)
      found.push_back(e.path().filename().string());
  return found;
}

// A closed axis-aligned box as OBJ text, faces wound outwards.
std::string boxObj(glm::dvec3 lo, glm::dvec3 hi) {
  std::string s;
  for (int i = 0; i < 8; ++i)
    s += "v " + std::to_string(i & 4 ? hi.x : lo.x) + " " + std::to_string(i & 2 ? hi.y : lo.y) +
         " " + std::to_string(i & 1 ? hi.z : lo.z) + "\n";
  for (const char* quad : {"1 2 4 3", "5 7 8 6", "1 5 6 2", "3 4 8 7", "1 3 7 5", "2 6 8 4"}) {
    int a, b, c, d;
    std::sscanf(quad, "%d %d %d %d", &a, &b, &c, &d);
    s += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\nf " +
         std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
  }
  return s;
}

std::string sphereSceneWithVolume(const std::string& name, const std::string& volume) {
  return writeFile(name, R"({"meshes": [{"sphere": {"radius": 0.5}}],
    "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0.2, 0.2, 0.2]}}],
    "volume": )" + volume + "}");
}

const std::string kPlainSky =
    R"({"order": 2, "coeffs": [[1, 1, 1], [0, 0, 0], [0.5, 0.5, 0.5], [0, 0, 0]]})";

} // namespace

// Defect 1: a box beyond Embree's ray range (|x| <= 1.844e18, its FLT_LARGE) aborted inside
// Embree; a box whose probes are closer than float can tell apart baked garbage.
TEST(CliReliabilitySecondPass, FarBoxesAreRefusedWithTheFieldsName) {
  const std::string out = preciousFile("far.vol");
  expectRefusal(
      "bake " +
          sphereSceneWithVolume(
              "far.json", R"({"min": [1e20, 0, 0], "max": [2e20, 1, 1], "dims": [2, 2, 2]})") +
          " --face 4 -o " + out,
      "volume.min: x = 1e+20 is beyond the ray caster's range", out);
  expectRefusal(
      "bake " +
          sphereSceneWithVolume("far_max.json",
                                R"({"min": [0, 0, -3e18], "max": [1, 1, 0], "dims": [2, 2, 2]})") +
          " --face 4 -o " + out,
      "volume.min: z = -3e+18 is beyond the ray caster's range", out);
  expectRefusal(
      "bake " +
          sphereSceneWithVolume(
              "fine.json",
              R"({"min": [1e10, 0, 0], "max": [1.0001e10, 1, 1], "dims": [1000, 2, 2]})") +
          " --face 4 -o " + out,
      "below float precision", out);
  expectRefusal("bake " +
                    sceneWithMesh("far_mesh.json", R"({"sphere": {"center": [3e18, 0, 0]}})") +
                    " --face 4 -o " + out,
                "meshes[0]: a vertex lies beyond the ray caster's range", out);
  // Inside the range, far from the origin: it bakes, with bounces leaving far geometry.
  const std::string scene = writeFile(
      "near_limit.json", R"({"meshes": [{"sphere": {"center": [9.5e17, 0, 0], "radius": 1e13}}],
    "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0.2, 0.2, 0.2]}}],
    "volume": {"min": [9e17, 0, 0], "max": [1e18, 1e13, 1e13], "dims": [2, 2, 2]}})");
  const Result r = run("bake " + scene + " --face 4 --bounces 1 -o " + writeFile("near.vol", ""));
  EXPECT_EQ(r.code, 0) << r.err;
}

// Defects 2 and 3: a transfer shard relit into a volume that claimed to be whole, drawn with
// black probes.
TEST(CliReliabilitySecondPass, RelitShardsStayShardsAndMergeIntoTheWholeRelight) {
  const std::string scene = sphereSceneWithVolume(
      "shards.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [3, 3, 3]})");
  const std::string sky = writeFile("shard_sky.json", kPlainSky);
  std::vector<std::string> relit;
  for (int k = 0; k < 3; ++k) {
    const std::string t = writeFile("t" + std::to_string(k) + ".vol", "");
    ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 --gradients neighbours --shard " +
                  std::to_string(k) + "/3 -o " + t)
                  .code,
              0);
    relit.push_back(writeFile("r" + std::to_string(k) + ".vol", ""));
    const Result r = run("relight " + t + " --sky " + sky + " -o " + relit.back());
    ASSERT_EQ(r.code, 0) << r.err;
    const json info = json::parse(run("info " + relit.back()).out);
    EXPECT_EQ(info["shard"], json::array({k, 3})) << info.dump();
    EXPECT_EQ(info["probe_range"], json::array({9 * k, 9 * (k + 1)})) << info.dump();
  }
  // An empty shard (more shards than probes) is still a shard, not a whole volume of zeros.
  const std::string empty = writeFile("t_empty.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 --shard 0/40 -o " + empty).code, 0);
  const std::string emptyRelit = writeFile("r_empty.vol", "");
  ASSERT_EQ(run("relight " + empty + " --sky " + sky + " -o " + emptyRelit).code, 0);
  EXPECT_EQ(json::parse(run("info " + emptyRelit).out)["shard"], json::array({0, 40}));

  const std::string image = preciousFile("shard.png");
  expectRefusal("render " + scene + " --backend cpu --size 8x8 --volume " + relit[1] + " -o " +
                    image,
                "is shard 1/3 (probes 9..18 of 27); merge the shards first", image);

  // The merged relit shards are the relit whole: the same bytes.
  const std::string whole = writeFile("t_whole.vol", ""), wholeRelit = writeFile("r_whole.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 --gradients neighbours -o " + whole).code,
            0);
  ASSERT_EQ(run("relight " + whole + " --sky " + sky + " -o " + wholeRelit).code, 0);
  const std::string merged = writeFile("r_merged.vol", "");
  const Result m = run("merge " + relit[0] + " " + relit[1] + " " + relit[2] + " -o " + merged);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(slurp(merged) == slurp(wholeRelit))
      << "merged relit shards differ from the relit whole";
}

// Defect 4: glTF normals that are NaN, inf or vanishing, refused at load with the file's name.
TEST(CliReliabilitySecondPass, GltfNormalsThatAreNotUnitVectorsAreRefusedAtLoad) {
  // One triangle; positions and normals as raw float32 in a data URI.
  auto triangle = [](float nx, float ny, float nz) {
    const float data[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, nx, ny, nz, 0, 0, 1, 0, 0, 1};
    const std::string enc = dataUri(data, sizeof data);
    return R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}}]}],
      "buffers": [{"byteLength": 72, "uri": ")" +
           enc + R"("}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}]})";
  };
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  for (const auto& [n, name] :
       {std::pair{glm::vec3(nan, 0, 1), "nan"}, std::pair{glm::vec3(0, inf, 0), "inf"},
        std::pair{glm::vec3(1e-30f, 0, 0), "tiny"}, std::pair{glm::vec3(0, 0, 0), "zero"}}) {
    const std::string gltf =
        writeFile(std::string("normal_") + name + ".gltf", triangle(n.x, n.y, n.z));
    const std::string scene =
        sceneWithMesh(std::string("normal_") + name + ".json", R"({"gltf": ")" + gltf + R"("})");
    for (const std::string backend : {"cpu", "reference"}) {
      const std::string image = preciousFile(std::string("normal_") + name + ".exr");
      expectRefusal("render " + scene + " --backend " + backend + " --spp 1 --size 8x8 -o " + image,
                    "NORMAL accessor 1 vertex 0 is (", image);
    }
  }
  // A unit normal loads.
  const std::string good = writeFile("normal_good.gltf", triangle(0, 0, 1));
  const Result r =
      run("render " + sceneWithMesh("normal_good.json", R"({"gltf": ")" + good + R"("})") +
          " --backend cpu --size 8x8 -o " + writeFile("good.exr", ""));
  EXPECT_EQ(r.code, 0) << r.err;
}

// Defect 5: a camera straight above its target rendered black with the default up.
TEST(CliReliabilitySecondPass, TopDownCamerasPickAnUpAndSaySo) {
  const std::string scene = writeFile("top_down.json", R"({"meshes": [{"sphere": {}}],
    "camera": {"position": [0, 5, 0], "target": [0, 0, 0]},
    "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0.2, 0.2, 0.2]}}]})");
  const std::string image = writeFile("top_down.exr", "");
  const Result r = run("render " + scene + " --backend cpu --size 16x16 -o " + image);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("prtlight: warning: camera: it looks straight down"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("using up [0, 0, -1]"), std::string::npos) << r.err;
  // The sphere fills the middle: lit by the sky above, so the centre pixel is bright, not black.
  const std::string centre = writeFile("top_centre.exr", "");
  const Result probe = run("render " + scene + " --backend cpu --size 1x1 -o " + centre);
  ASSERT_EQ(probe.code, 0) << probe.err;
  // The top of the sphere faces the sky of radiance 1: albedo 0.8 leaves about 0.8.
  EXPECT_GT(prtlight::io::loadImage(centre).rgb[0], 0.5f) << "the top-down view is black";
  const std::string explicitUp = writeFile("top_down_up.json", R"({"meshes": [{"sphere": {}}],
    "camera": {"position": [0, 5, 0], "target": [0, 0, 0], "up": [0, 2, 0]}})");
  expectRefusal("render " + explicitUp + " --backend cpu --size 8x8 -o " + preciousFile("top.png"),
                "camera.up: is zero or along the view direction");
}

// Defect 6: coefficient JSON dropped unknown keys ("Sun", "conventon").
TEST(CliReliabilitySecondPass, CoefficientJsonRefusesUnknownKeys) {
  const std::string rows = R"("coeffs": [[1, 1, 1], [0, 0, 0], [0.5, 0.5, 0.5], [0, 0, 0]])";
  const std::string sun = writeFile(
      "Sun.json",
      R"({"order": 2, )" + rows +
          R"(, "Sun": {"dir": [0, 1, 0], "half_angle": 0.1, "radiance": [100, 100, 100]}})");
  const std::string conv = writeFile(
      "conventon.json", R"({"order": 2, "conventon": "no-condon-shortley", )" + rows + "}");
  const std::string inLight = writeFile(
      "sun_key.json",
      R"({"order": 2, )" + rows +
          R"(, "sun": {"dir": [0, 1, 0], "half_angle": 0.1, "radiance": [100, 100, 100], "radience": [1, 1, 1]}})");
  const std::string json = preciousFile("keys.json");
  expectRefusal("eval " + sun + " --dir 0,1,0 --irradiance -o " + json, "unknown key \"Sun\"",
                json);
  expectRefusal("export " + conv + " --format threejs -o " + json, "unknown key \"conventon\"",
                json);
  expectRefusal("rotate " + inLight + " --matrix 1,0,0,0,1,0,0,0,1 -o " + json,
                "sun: unknown key \"radience\"", json);
  const std::string dup =
      writeFile("dup_coeffs.json", R"({"order": 2, )" + rows + ", " + rows + "}");
  expectRefusal("eval " + dup + " --dir 0,1,0 -o " + json, "duplicate key \"coeffs\"", json);
}

// Defect 7: a scene key given twice kept the last.
TEST(CliReliabilitySecondPass, DuplicateKeysAreRefusedAtEveryDepth) {
  const std::string out = preciousFile("dup.vol");
  for (
      const auto& [text, key] :
      {std::pair<std::string, std::string>{
           R"({"meshes": [{"sphere": {}}], "meshes": [], "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]}})",
           "duplicate key \"meshes\": give each key once"},
       {R"({"meshes": [{"sphere": {"radius": 0.5, "radius": 1}}], "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]}})",
        "duplicate key \"radius\" in meshes[0].sphere"},
       {R"({"meshes": [{"sphere": {}}], "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2], "dims": [3, 3, 3]}})",
        "duplicate key \"dims\" in volume"}}) {
    expectRefusal("bake " + writeFile("dup_scene.json", text) + " --face 4 -o " + out, key, out);
  }
}

// Defect 8: large coefficients made Filament's nine lines into seven, truncated.
TEST(CliReliabilitySecondPass, FilamentExportOfLargeCoefficientsKeepsItsNineLines) {
  const std::string big = writeFile(
      "big.json",
      R"({"order": 2, "coeffs": [[3e38, 3e38, 3e38], [-3e38, 3e38, 1], [3e38, -3e38, 0], [3e38, 3e38, 3e38]]})");
  const Result r = run("export " + big + " --format filament");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    EXPECT_EQ(line.front(), '(') << line;
    EXPECT_NE(line.find("); // L"), std::string::npos) << line;
    // Each number reads back as a finite float.
    const std::string numbers = line.substr(1, line.find(')') - 1);
    std::istringstream parts(numbers);
    for (std::string part; std::getline(parts, part, ',');)
      EXPECT_LE(std::abs(std::stod(part)), double(std::numeric_limits<float>::max())) << line;
  }
  EXPECT_EQ(count, 9) << r.out;
  // Past float range, Filament would read inf: refused.
  const std::string huge = writeFile("huge.json", R"({"order": 1, "coeffs": [[1e300, 0, 0]]})");
  expectRefusal("export " + huge + " --format filament", "outside float range");
}

// Defect 9: a dangling symlink at OUT.lock created its target; a file of the user's named
// OUT.lock was deleted.
TEST(CliReliabilitySecondPass, LockFilesNeverFollowLinksOrRemoveOthersFiles) {
  const std::string scene = sphereSceneWithVolume(
      "lock_scene.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  const std::string out = preciousFile("lock_links.vol");
  const fs::path lock = out + ".lock",
                 target = scratchDir() / (std::to_string(getpid()) + "-lock-target");
  fs::remove(lock);
  fs::remove(target);
  fs::create_symlink(target, lock);
  expectRefusal("bake " + scene + " --face 4 -o " + out,
                "is a symbolic link, which prtlight never follows", out);
  EXPECT_FALSE(fs::exists(target)) << "the lock's symlink was followed and its target created";
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(lock)));
  fs::remove(lock);

  const std::string users = "the user's own notes\n";
  std::ofstream(lock) << users;
  const Result r = run("bake " + scene + " --face 4 -o " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(lock)) << "a file prtlight did not create was deleted";
  EXPECT_EQ(slurp(lock), users);
  fs::remove(lock);
  // Its own lock file goes with the command.
  EXPECT_EQ(run("bake " + scene + " --face 4 -o " + out).code, 0);
  EXPECT_FALSE(fs::exists(lock));
}

// Defect 10: SIGINT, SIGTERM or SIGHUP during a volume write left a hidden partial temporary.
TEST(CliReliabilitySecondPass, SignalsDuringAWriteRemoveTheTemporary) {
  const std::string scene = sphereSceneWithVolume(
      "signal_scene.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [3, 3, 3]})");
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
    const std::string out = preciousFile("signalled.vol");
    const std::string name = fs::path(out).filename().string();
    const Result r = run("bake " + scene + " --face 4 -o " + out,
                         "PRTLIGHT_FAULT_SIGNAL_DURING_WRITE=" + std::to_string(signal));
    // The shell reports a child ended by a signal as 128 + signal, or system() sees the signal.
    EXPECT_TRUE(r.code == 128 || r.code == 128 + signal)
        << "not ended by signal " << signal << " (" << r.code << "): " << r.err;
    EXPECT_TRUE(slurp(out) == kPrecious) << "signal " << signal << " cost the old output";
    EXPECT_TRUE(filesStartingWith(scratchDir(), "." + name).empty())
        << "temporary left by signal " << signal;
    EXPECT_FALSE(fs::exists(out + ".lock")) << "lock file left by signal " << signal;
  }
}

// Defect 11: `render --error-output e.exr -o out.xyz` replaced e.exr, then failed.
TEST(CliReliabilitySecondPass, RenderWritesAllItsOutputsOrNone) {
  const std::string scene = sceneWithMesh("all_or_none.json", R"({"sphere": {"radius": 0.5}})");
  const std::string error = preciousFile("all_or_none_error.exr"),
                    image = preciousFile("all_or_none.exr");
  expectRefusal("render " + scene + " --backend reference --spp 1 --size 4x4 --error-output " +
                    error + " -o " + scratchDir().string() + "/out.xyz",
                "-o: cannot write", error);
  expectRefusal("render " + scene + " --backend reference --spp 1 --size 4x4 --error-output " +
                    error + " -o /missing/folder/x.exr",
                "no such folder", error);
  expectRefusal("render " + scene +
                    " --backend reference --spp 1 --size 4x4 --error-output /missing/e.exr -o " +
                    image,
                "--error-output: cannot write", image);
  expectRefusal("render " + scene + " --backend cpu --size 4x4 --error-output " + error + " -o " +
                    image,
                "--error-output is for --backend reference", image);
  const Result both =
      run("render " + scene + " --backend reference --spp 1 --size 4x4 --error-output " + error +
          " -o " + image);
  ASSERT_EQ(both.code, 0) << both.err;
  EXPECT_FALSE(slurp(error) == kPrecious);
  EXPECT_FALSE(slurp(image) == kPrecious);
}

// Defect 12: an output that is one of the command's inputs.
TEST(CliReliabilitySecondPass, AnOutputThatIsAnInputIsRefused) {
  const std::string scene = sphereSceneWithVolume(
      "self.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  const std::string sceneText = slurp(scene);
  expectRefusal("bake " + scene + " --face 4 -o " + scene, "is the command's input");
  EXPECT_EQ(slurp(scene), sceneText);
  const std::string transfer = writeFile("self_t.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 -o " + transfer).code, 0);
  const std::string transferBytes = slurp(transfer);
  const std::string sky = writeFile("self_sky.json", kPlainSky);
  expectRefusal("relight " + transfer + " --sky " + sky + " -o " + transfer,
                "is the command's input");
  // Through a link: the same file.
  const fs::path link = scratchDir() / (std::to_string(getpid()) + "-self-link.vol");
  fs::remove(link);
  fs::create_symlink(transfer, link);
  expectRefusal("relight " + transfer + " --sky " + sky + " -o " + link.string(),
                "is the command's input");
  EXPECT_TRUE(slurp(transfer) == transferBytes);
  const std::string skyText = slurp(sky);
  expectRefusal("relight " + transfer + " --sky " + sky + " -o " + sky, "is the command's input");
  EXPECT_EQ(slurp(sky), skyText);
}

// Defect 13: relight wrote to an output a bake held.
TEST(CliReliabilitySecondPass, RelightTakesTheOutputLock) {
  const std::string scene = sphereSceneWithVolume(
      "relight_lock.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  const std::string transfer = writeFile("relight_lock_t.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 -o " + transfer).code, 0);
  const std::string sky = writeFile("relight_lock_sky.json", kPlainSky);
  const std::string out = preciousFile("relight_locked.vol");
  const int fd = ::open((out + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  expectRefusal("relight " + transfer + " --sky " + sky + " -o " + out,
                "is being written by another prtlight command", out);
  ::close(fd);
  fs::remove(out + ".lock");
}

// Defect 14: a bad -o was found only after the work.
TEST(CliReliabilitySecondPass, OutputsAreCheckedBeforeTheWork) {
  const std::string scene = sphereSceneWithVolume(
      "late.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  const std::string folder = (scratchDir() / (std::to_string(getpid()) + "-out-folder")).string();
  fs::create_directories(folder);
  const std::string pngFolder = folder + ".png";
  fs::create_directories(pngFolder);
  // Checkpoints would be written beside the output if the bake started: none may appear.
  expectRefusal("bake " + scene + " --face 4 --checkpoints 3 -o " + folder, "-o: cannot write");
  EXPECT_TRUE(
      filesStartingWith(scratchDir(), fs::path(folder).filename().string() + ".part").empty());
  expectRefusal("bake " + scene + " --face 4 -o /missing/folder/x.vol", "no such folder");
  // Hours of reference rendering at --spp 1000000 if the check came last: the refusal is at once.
  expectRefusal("render " + scene + " --backend reference --spp 1000000 --size 256x256 -o " +
                    scratchDir().string() + "/out.xyz",
                "use .exr, .hdr, .tif, .png or .jpg");
  expectRefusal("render " + scene +
                    " --backend reference --spp 1000000 --size 256x256 -o /missing/dir/x.exr",
                "no such folder");
  expectRefusal("irradiance-map " + kForest + " --order 3 --size 8x4 -o " + pngFolder,
                "it is a folder");
}

// Defect 15: a flat box with several probes on the flat axis failed only at the end.
TEST(CliReliabilitySecondPass, AFlatBoxWithSeveralProbesAcrossItIsRefusedAtParse) {
  const std::string out = preciousFile("flat.vol");
  expectRefusal(
      "bake " +
          sphereSceneWithVolume("flat.json",
                                R"({"min": [-2, 0, -2], "max": [2, 0, 2], "dims": [3, 2, 3]})") +
          " --face 4 --gradients neighbours -o " + out,
      "volume.max: y equals volume.min's with 2 probes on that axis", out);
  // One probe on the flat axis is a plane of probes: fine.
  const Result plane =
      run("bake " +
          sphereSceneWithVolume("plane.json",
                                R"({"min": [-2, 1, -2], "max": [2, 1, 2], "dims": [3, 1, 3]})") +
          " --face 4 --gradients neighbours -o " + writeFile("plane.vol", ""));
  EXPECT_EQ(plane.code, 0) << plane.err;
}

// Defect 16: --exposure had neither the scene's range nor its words.
TEST(CliReliabilitySecondPass, ExposureHasOneRangeEverywhere) {
  const std::string scene = sceneWithMesh("exposure.json", R"({"sphere": {"radius": 0.5}})");
  for (const char* bad : {"1e9", "nan", "-65", "inf"}) {
    const std::string image = preciousFile("exposure.png");
    expectRefusal("render " + scene + " --backend cpu --size 4x4 --exposure " + bad + " -o " +
                      image,
                  "--exposure must be within -64..64 stops", image);
  }
  expectRefusal("render " +
                    writeFile("exposure_scene.json",
                              R"({"meshes": [{"sphere": {}}], "camera": {"exposure": 65}})") +
                    " --backend cpu --size 4x4 -o " + preciousFile("exposure_scene.png"),
                "must be within -64..64 stops");
  EXPECT_EQ(run("render " + scene + " --backend cpu --size 4x4 --exposure 64 -o " +
                writeFile("exposure_ok.png", ""))
                .code,
            0);
}

// Defect 17: legal output names of 241-255 bytes failed on their temporary's name.
TEST(CliReliabilitySecondPass, LongOutputNamesWorkWithTheirTemporariesAndPieces) {
  const std::string scene = sphereSceneWithVolume(
      "long.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 3]})");
  const std::string stem = std::to_string(getpid()) + "-";
  for (std::size_t length : {241u, 250u, 255u}) {
    const std::string out =
        (scratchDir() / (stem + std::string(length - stem.size() - 4, 'n') + ".vol")).string();
    ASSERT_EQ(fs::path(out).filename().string().size(), length);
    const Result r = run("bake " + scene + " --face 4 --checkpoints 3 -o " + out);
    EXPECT_EQ(r.code, 0) << length << ": " << r.err;
    EXPECT_EQ(run("info " + out).code, 0);
    const Result json = run("light directional --dir 0,1,0 --order 2 -o " + out + "x");
    EXPECT_EQ(json.code, length == 255u ? 1 : 0)
        << json.err;         // 256 bytes: the name itself is too long
    std::error_code ignored; // out + "x" may be one byte too long to name
    fs::remove(out, ignored);
    fs::remove(out + "x", ignored);
  }
  EXPECT_TRUE(filesStartingWith(scratchDir(), "." + stem + "nnn").empty());
  EXPECT_TRUE(filesStartingWith(scratchDir(), stem + "nnn").empty()) << "pieces or locks left";
}

// Defect 18: --seed wrapped -1 and 2^64 around.
TEST(CliReliabilitySecondPass, SeedsThatDoNotFitAreRefused) {
  const std::string scene = sceneWithMesh("seed.json", R"({"sphere": {"radius": 0.5}})");
  for (const char* bad : {"-1", "18446744073709551616", "99999999999999999999999", "1.5", "+3", ""})
    expectRefusal("render " + scene + " --backend reference --spp 1 --size 4x4 --seed '" + bad +
                      "' -o " + preciousFile("seed.exr"),
                  "--seed must be an integer within 0..18446744073709551615");
  const Result max = run("render " + scene +
                         " --backend reference --spp 1 --size 4x4 --seed 18446744073709551615 -o " +
                         writeFile("seed_max.exr", ""));
  EXPECT_EQ(max.code, 0) << max.err;
  expectRefusal("render " + scene + " --backend cpu --size 4x4 --seed 7 -o " +
                    preciousFile("seed_cpu.png"),
                "--seed is for --backend reference");
}

// Defect 19: `eval --dirs` echoed bad lines raw and read past a NUL.
TEST(CliReliabilitySecondPass, BadDirectionLinesAreQuotedCutAndNulsRefused) {
  const std::string coeffs = writeFile("dirs_coeffs.json", kPlainSky);
  const std::string escape = writeFile("dirs_escape.txt", "0,1,0\n\033]0;pwned\007,1,0\n");
  const Result r = run("eval " + coeffs + " --dirs " + escape);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.find('\033'), std::string::npos) << "an escape byte reached the terminal";
  EXPECT_NE(r.err.find("\\x1b]0;pwned\\x07"), std::string::npos) << r.err;
  const std::string longLine = writeFile("dirs_long.txt", std::string(2'000'000, '7') + ",1,0\n");
  const Result l = run("eval " + coeffs + " --dirs " + longLine);
  EXPECT_EQ(l.code, 1);
  EXPECT_LT(l.err.size(), 400u) << "the whole line was echoed";
  EXPECT_NE(l.err.find("(cut; 2000004 bytes)"), std::string::npos) << l.err.substr(0, 400);
  const std::string nul = writeFile("dirs_nul.txt", std::string("0,1,0\n5\0xyz,1,0\n", 16));
  expectRefusal("eval " + coeffs + " --dirs " + nul, "line 2 holds a NUL byte");
}

// Defect 20: three.js export printed -0.0.
TEST(CliReliabilitySecondPass, NoExportPrintsNegativeZero) {
  const std::string coeffs = writeFile(
      "negzero.json",
      R"({"order": 2, "coeffs": [[1, -0.0, 0], [-0.0, -0.0, -0.0], [0.5, 0.5, 0.5], [-0.0, 0, 0]]})");
  for (const char* format :
       {"threejs", "json", "flat-interleaved", "flat-planar", "unity", "filament"}) {
    const Result r = run("export " + coeffs + " --format " + format);
    ASSERT_EQ(r.code, 0) << format << ": " << r.err;
    EXPECT_EQ(r.out.find("-0.0"), std::string::npos) << format << ": " << r.out;
    EXPECT_EQ(r.out.find("-0,"), std::string::npos) << format << ": " << r.out;
    EXPECT_EQ(r.out.find("-0]"), std::string::npos) << format << ": " << r.out;
  }
  // A rotation that leaves signed zeros behind, then the three.js export with its lights.
  const std::string sun = writeFile(
      "negzero_sun.json",
      R"({"order": 2, "coeffs": [[1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]], "sun": {"dir": [0, 1, -0.0], "half_angle": 0.1, "radiance": [10, 0, 0]}})");
  const Result lights = run("export " + sun + " --format threejs --lights directional");
  ASSERT_EQ(lights.code, 0) << lights.err;
  EXPECT_EQ(lights.out.find("-0.0"), std::string::npos) << lights.out;
}

// Defect 21: probes on faces, edges and vertices of the geometry failed the analytic-gradient bake
// with bounces. The family: a block inside a room, grids placed so that probes fall on the
// block's faces, edges and corners and on the room's floor.
TEST(CliReliabilitySecondPass, ProbesOnSurfacesEdgesAndVerticesBakeFiniteGradients) {
  const std::string room = writeFile("room.obj", boxObj({-2, 0, -2}, {2, 2.5, 2}));
  const std::string block = writeFile("block.obj", boxObj({0, 0, -1.5}, {1, 1, -0.5}));
  const char* grids[] = {
      R"({"min": [-1, 0.05, -1], "max": [1, 1, 1], "dims": [3, 3, 3]})",  // x = 0 face of the block
      R"({"min": [0, 0, -1.5], "max": [1, 1, -0.5], "dims": [2, 2, 2]})", // every corner of it
      R"({"min": [-1, 1, -1.5], "max": [1, 1, 0.5], "dims": [3, 1, 3]})", // its top face and edges
      R"({"min": [-1.9, 0, -1.9], "max": [1.9, 2.4, 1.9], "dims": [3, 3, 3]})", // on the room's
                                                                                // floor
  };
  for (const char* grid : grids) {
    const std::string scene = writeFile("on_surface.json", R"({"meshes": [{"obj": ")" + room +
                                                               R"("}, {"obj": ")" + block + R"("}],
      "spherical_lights": [{"position": [-1, 2, 1], "radius": 0.1, "radiance": [40, 40, 40]}],
      "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0.2, 0.2, 0.2]}}],
      "volume": )" + std::string(grid) + "}");
    for (const char* limiter : {"mc", "none"}) {
      const std::string out = writeFile("on_surface.vol", "");
      const Result r =
          run("bake " + scene + " --face 8 --bounces 1 --gradients analytic --gradient-limiter " +
              limiter + " -o " + out);
      EXPECT_EQ(r.code, 0) << grid << " " << limiter << ": " << r.err;
      // Every probe's lookup with gradients is finite (info and probe read the file).
      const Result p = run("probe " + out + " --at 0,0.5,-1 --lookup gradient");
      EXPECT_EQ(p.code, 0) << grid << ": " << p.err;
    }
  }
}

// Smaller items of issue 36.
TEST(CliReliabilitySecondPass, SmallerItems) {
  const std::string out = preciousFile("small.vol");
  expectRefusal("bake " + sceneWithMesh("segments.json", R"({"sphere": {"segments": 4.9}})") +
                    " --face 4 -o " + out,
                "meshes[0].sphere.segments: must be an integer within 4..4096", out);
  // Light in a scene file is never negative, whichever kind gives it.
  for (
      const auto& [entry, field] :
      {std::pair<std::string, std::string>{
           R"("spherical_lights": [{"position": [0, 2, 0], "radius": 0.1, "radiance": [1, -1, 1]}])",
           "spherical_lights[0].radiance: must be >= 0"},
       {R"("environment": [{"directional": {"dir": [0, 1, 0], "color": [-1, 0, 0]}}])",
        "environment[0].directional.color: must be >= 0"},
       {R"("environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0, -0.1, 0]}}])",
        "environment[0].hemisphere.ground: must be >= 0"},
       {R"("environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [0, 0, 0]}, "intensity": -2}])",
        "environment[0].intensity: must be >= 0"}}) {
    expectRefusal(
        "bake " +
            writeFile(
                "negative.json",
                R"({"meshes": [{"sphere": {}}], )" + entry +
                    R"(, "volume": {"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]}})") +
            " --face 4 -o " + out,
        field, out);
  }
  // --axis has a direction whatever its scale.
  const std::string scene = sphereSceneWithVolume(
      "axis.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  const std::string transfer = writeFile("axis_t.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 --transfer 2 -o " + transfer).code, 0);
  const std::string sky = writeFile(
      "axis_sky.json",
      R"({"order": 2, "coeffs": [[1, 1, 1], [0.3, 0, 0], [0.5, 0.5, 0.5], [0.2, 0, 0]]})");
  std::string reference;
  for (const char* axis : {"0,0,1", "0,0,1e300", "0,0,1e-200"}) {
    const std::string relit = writeFile("axis_r.vol", "");
    const Result r =
        run("relight " + transfer + " --sky " + sky + " --turn 30 --axis " + axis + " -o " + relit);
    ASSERT_EQ(r.code, 0) << axis << ": " << r.err;
    if (reference.empty())
      reference = slurp(relit);
    else
      EXPECT_TRUE(slurp(relit) == reference) << "--axis " << axis << " turned differently";
  }
  expectRefusal("relight " + transfer + " --sky " + sky + " --turn 30 --axis 0,0,0 -o " +
                    preciousFile("axis0.vol"),
                "--axis must not be zero");
  // A volume from another scene is drawn, with a warning naming both hashes.
  const std::string vol = writeFile("hash.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 4 -o " + vol).code, 0);
  const std::string other = sphereSceneWithVolume(
      "hash_other.json", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [2, 2, 2]})");
  std::string text = slurp(other);
  text.replace(text.find("0.5"), 3, "0.7");
  std::ofstream(other) << text;
  const Result same = run("render " + scene + " --backend cpu --size 4x4 --volume " + vol + " -o " +
                          writeFile("hash_same.exr", ""));
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(same.err.find("warning"), std::string::npos) << same.err;
  const Result differs = run("render " + other + " --backend cpu --size 4x4 --volume " + vol +
                             " -o " + writeFile("hash_other.exr", ""));
  EXPECT_EQ(differs.code, 0) << differs.err;
  EXPECT_NE(differs.err.find("was baked from another scene"), std::string::npos) << differs.err;
}

// The window the docs give (docs/conventions.md): Hanning h_l = (1 + cos(pi l / w)) / 2 with w the
// order by default, read off `project`'s output against the unwindowed projection.
TEST(CliReliabilitySecondPass, ProjectWindowMatchesTheDocumentedFactors) {
  const int order = 4;
  const Result plain = run("project " + kForest + " --order " + std::to_string(order));
  const Result hann =
      run("project " + kForest + " --order " + std::to_string(order) + " --window hanning");
  const Result lanczos = run("project " + kForest + " --order " + std::to_string(order) +
                             " --window lanczos --cutoff 3");
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(hann.code, 0) << hann.err;
  ASSERT_EQ(lanczos.code, 0) << lanczos.err;
  const json p = json::parse(plain.out)["coeffs"], h = json::parse(hann.out)["coeffs"],
             z = json::parse(lanczos.out)["coeffs"];
  const double pi = 3.141592653589793;
  for (int l = 0; l < order; ++l)
    for (int i = l * l; i < (l + 1) * (l + 1); ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double c = p[i][ch].get<double>();
        const double hl = (1.0 + std::cos(pi * l / order)) / 2.0;
        const double x = pi * l / 3.0, sinc = l == 0 ? 1.0 : (l < 3 ? std::sin(x) / x : 0.0);
        EXPECT_NEAR(h[i][ch].get<double>(), hl * c, 1e-12 * std::abs(c) + 1e-300) << "l " << l;
        EXPECT_NEAR(z[i][ch].get<double>(), sinc * c, 1e-12 * std::abs(c) + 1e-300) << "l " << l;
      }
}
