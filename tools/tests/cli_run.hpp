#pragma once
// Running the CLI as a user would, for the CLI test files: a command line in, exit status, stdout
// and stderr out.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>

namespace prtlight::cli_test {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

inline fs::path scratchDir() {
  return prtlight::testing::scratchFolder();
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// env: shell words before the command ("ulimit -f 2;"); stdinPath: what the command reads.
inline Result run(const std::string& args, const std::string& env = "",
                  const std::string& stdinPath = "/dev/null") {
  // Unique per process and call: ctest runs test cases in parallel processes.
  static int counter = 0;
  const std::string tag = std::to_string(getpid()) + "-" + std::to_string(counter++);
  const fs::path out = scratchDir() / ("stdout-" + tag), err = scratchDir() / ("stderr-" + tag);
  const std::string cmd = env + (env.empty() ? "" : " ") + std::string(PRTLIGHT_CLI) + " " + args +
                          " >" + out.string() + " 2>" + err.string() + " <" + stdinPath;
  const int status = std::system(cmd.c_str());
  Result r{WIFEXITED(status) ? WEXITSTATUS(status) : 128, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

inline std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = scratchDir() / (std::to_string(getpid()) + "-" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// A glTF buffer URI holding `size` bytes (base64, RFC 4648), for glTF files written by a test.
inline std::string dataUri(const void* data, std::size_t size) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out = "data:application/octet-stream;base64,";
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned b0 = bytes[i], b1 = i + 1 < size ? bytes[i + 1] : 0,
                   b2 = i + 2 < size ? bytes[i + 2] : 0;
    const unsigned v = b0 << 16 | b1 << 8 | b2;
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < size ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < size ? digits[v & 63] : '=';
  }
  return out;
}

inline const std::string kForest = "/usr/share/blender/datafiles/studiolights/world/forest.exr";

inline void expectCleanFailure(const std::string& args) {
  const Result r = run(args);
  EXPECT_NE(r.code, 0) << args;
  EXPECT_NE(r.code, 128) << "crashed: " << args;
  EXPECT_TRUE(r.out.empty()) << args << " printed: " << r.out;
  ASSERT_FALSE(r.err.empty()) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << " stderr: " << r.err;
}

// `prtlight render SCENE` at 4 x 4 on the CPU, for the checks that a file is read or refused.
inline Result renderTiny(const std::string& scene) {
  return run("render " + scene + " --backend cpu --size 4x4 -o " +
             writeFile(fs::path(scene).stem().string() + ".exr", ""));
}

// The same for a scene of one mesh file: `key` "obj" or "gltf".
inline Result renderMeshFile(const std::string& key, const std::string& path) {
  return renderTiny(writeFile(fs::path(path).stem().string() + ".json",
                              R"({"meshes": [{")" + key + R"(": ")" + path + R"("}]})"));
}

} // namespace prtlight::cli_test
