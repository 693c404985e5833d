// The defects of issue 14, each as a user meets it: one clean error line and a non-zero exit (or
// the right result), and an output file that was there before is byte-identical afterwards.
#include <prtlight/testing/tolerance.hpp>

#include <cerrno>
#include <filesystem>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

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
  const Result free = run("bake " + scene + " --face 8 --checkpoints 2 -o " + out);
  EXPECT_EQ(free.code, 0) << free.err;
  EXPECT_FALSE(fs::exists(lockPath)) << "the lock file outlived the bake";
}
