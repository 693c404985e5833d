// The CLI contract of issue #2, run as a user would: one JSON object on stdout, or one line on
// stderr and a non-zero exit.
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/testing/tolerance.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

using namespace prtlight::cli_test;

TEST(Cli, LightDirectionalPrintsContractJson) {
  const Result r = run("light directional --dir -1,0,0 --order 3 --color 1,2,3");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["order"], 3);
  EXPECT_EQ(j["convention"], "condon-shortley");
  ASSERT_EQ(j["coeffs"].size(), 9u);
  // y_1^1 = -0.488603 x at x = -1, times colour.
  PRTLIGHT_EXPECT_NEAR_BOUND(j["coeffs"][3][1].get<double>(), 2 * 0.4886025119029199, 1e-15,
                             prtlight::test::bounds::kDoubleRounding);
}

TEST(Cli, DiscAndSphere) {
  const Result d = run("light disc --dir 0,0,2 --half-angle 0.5 --order 5");
  ASSERT_EQ(d.code, 0) << d.err;
  const auto z = prtlight::discZonal(5, 0.5);
  const json jd = json::parse(d.out);
  PRTLIGHT_EXPECT_NEAR_BOUND(jd["coeffs"][prtlight::shIndex(4, 0)][0].get<double>(), z[4], 1e-14,
                             prtlight::test::bounds::kDoubleRounding);
  const Result s = run("light sphere --center 0,0,2 --radius 1 --at 0,0,0 --order 4 --color 2,2,2");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto zs = prtlight::discZonal(4, std::asin(0.5));
  PRTLIGHT_EXPECT_NEAR_BOUND(json::parse(s.out)["coeffs"][0][2].get<double>(), 2 * zs[0], 1e-14,
                             prtlight::test::bounds::kDoubleRounding);
}

TEST(Cli, RotateIsActiveAndEvalWorks) {
  const std::string light =
      writeFile("dir.json", run("light directional --dir 1,0,0 --order 4").out);
  // 90 degrees about z: +X goes to +Y.
  const Result r = run("rotate " + light + " --matrix 0,-1,0,1,0,0,0,0,1");
  ASSERT_EQ(r.code, 0) << r.err;
  const Result expected = run("light directional --dir 0,1,0 --order 4");
  const json a = json::parse(r.out), b = json::parse(expected.out);
  for (int i = 0; i < 16; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(a["coeffs"][i][0].get<double>(), b["coeffs"][i][0].get<double>(),
                               1e-12, prtlight::test::bounds::kDoubleRounding);
  const Result neg = run("rotate " + light + " --matrix -1,0,0,0,-1,0,0,0,1");
  EXPECT_EQ(neg.code, 0) << neg.err;
  const Result e = run("eval " + light + " --dir 1,0,0 --irradiance");
  ASSERT_EQ(e.code, 0) << e.err;
  // Order-4 irradiance of a unit directional light straight on: sum_l A_l (2l+1)/(4pi).
  double expectE = 0;
  for (int l = 0; l < 4; ++l)
    expectE += prtlight::clampedCosineFactor(l) * (2 * l + 1) / (4 * std::numbers::pi);
  PRTLIGHT_EXPECT_NEAR_BOUND(json::parse(e.out)["irradiance"][0].get<double>(), expectE, 1e-12,
                             prtlight::test::bounds::kDoubleRounding);
}

TEST(Cli, ProjectRealMapAndIrradianceMap) {
  const Result p = run("project " + kForest + " --order 3 --window hanning");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(json::parse(p.out)["coeffs"].size(), 9u);
  const std::string exr = (scratchDir() / (std::to_string(getpid()) + "-irr.exr")).string();
  const Result m = run("irradiance-map " + kForest + " --order 3 --size 64x32 -o " + exr);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(m.out.empty());
  EXPECT_GT(fs::file_size(exr), 0u);
  const Result t = run("export " + writeFile("p.json", p.out) + " --format threejs");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(json::parse(t.out)["sh"].size(), 27u);
}

TEST(Cli, HelpForEverySubcommand) {
  for (const char* sub : {"", "light", "light directional", "light disc", "light sphere", "project",
                          "rotate", "eval", "irradiance-map", "export", "render"}) {
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST(Cli, BadInputGivesOneLineAndNonZeroExit) {
  const std::string light =
      writeFile("ok.json", run("light directional --dir 0,0,1 --order 2").out);
  const std::string empty = writeFile("empty.json", "");
  const std::string corrupt = writeFile("corrupt.json", "{\"order\": 2, \"coeffs\": [[1,2,3]");
  const std::string junkExr = writeFile("junk.exr", "not an exr at all");
  expectCleanFailure("");
  expectCleanFailure("frobnicate");
  expectCleanFailure("light directional --dir 1,0 --order 3");
  expectCleanFailure("light directional --dir a,b,c --order 3");
  expectCleanFailure("light directional --dir 0,0,0 --order 3");
  expectCleanFailure("light directional --dir nan,0,1 --order 3");
  expectCleanFailure("light directional --dir 0,0,1 --order 0");
  expectCleanFailure("light directional --dir 0,0,1 --order 100000");
  expectCleanFailure("light directional --dir 0,0,1 --order three");
  expectCleanFailure("light directional --dir 0,0,1 --order 3 --color 1,1");
  expectCleanFailure("light disc --dir 0,0,1 --half-angle -0.1 --order 3");
  expectCleanFailure("light disc --dir 0,0,1 --half-angle nan --order 3");
  expectCleanFailure("light sphere --center 0,0,0 --radius -1 --at 1,0,0 --order 3");
  expectCleanFailure("rotate " + light + " --matrix 1,0,0,0,1,0,0,0");
  expectCleanFailure("rotate " + light + " --matrix 2,0,0,0,2,0,0,0,2");
  expectCleanFailure("rotate " + light + " --matrix -1,0,0,0,1,0,0,0,1");
  expectCleanFailure("rotate /nonexistent.json --matrix 1,0,0,0,1,0,0,0,1");
  expectCleanFailure("eval " + empty + " --dir 0,0,1");
  expectCleanFailure("eval " + corrupt + " --dir 0,0,1");
  expectCleanFailure("eval " + light + " --dir 0,0,0");
  expectCleanFailure("project /nonexistent.exr --order 3");
  expectCleanFailure("project " + junkExr + " --order 3");
  expectCleanFailure("project " + kForest + " --order 3 --window gauss");
  expectCleanFailure("irradiance-map " + kForest + " --order 3 --size 0x10 -o /tmp/x.exr");
  expectCleanFailure("irradiance-map " + kForest + " --order 3 --size 10 -o /tmp/x.exr");
  expectCleanFailure("export " + light + " --format yaml");
}

TEST(Cli, NonFiniteTexelsAreRejectedUnlessSkipped) {
  prtlight::Image img(16, 8);
  for (float& v : img.rgb) v = 1.0f;
  img.pixel(2, 3)[0] = NAN;
  img.pixel(5, 1)[2] = INFINITY;
  img.pixel(9, 7)[1] = -INFINITY;
  const std::string path = (scratchDir() / (std::to_string(getpid()) + "-nan.exr")).string();
  prtlight::io::saveImage(path, img);
  const Result r = run("project " + path + " --order 2");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("3 non-finite"), std::string::npos) << r.err;
  const Result s = run("project " + path + " --order 2 --skip-nonfinite");
  EXPECT_EQ(s.code, 0) << s.err;
}

TEST(Cli, FailedWriteKeepsExistingOutput) {
  const std::string target = writeFile("keep.json", "precious");
  // A failing command never truncates the file that -o names.
  const Result r = run("light directional --dir 0,0,0 --order 3 -o " + target);
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(slurp(target), "precious");
}

TEST(Cli, VolumeBakeMergeProbeInfo) {
  const std::string scene = writeFile("vol_scene.json", R"({
    "spherical_lights": [{"position": [0, 2, 0], "radius": 0.3, "radiance": [5, 5, 5]}],
    "volume": {"min": [-1, -1, -1], "max": [1, 1, 1], "dims": [3, 3, 3], "order": 2}})");
  const std::string full = (scratchDir() / (std::to_string(getpid()) + "-full.vol")).string();
  ASSERT_EQ(run("bake " + scene + " --face 4 --gradients neighbours -o " + full).code, 0);
  std::string shards;
  for (int k = 0; k < 2; ++k) {
    const std::string s =
        (scratchDir() / (std::to_string(getpid()) + "-s" + std::to_string(k) + ".vol")).string();
    ASSERT_EQ(run("bake " + scene + " --face 4 --gradients neighbours --shard " +
                  std::to_string(k) + "/2 -o " + s)
                  .code,
              0);
    shards += " " + s;
  }
  const std::string merged = (scratchDir() / (std::to_string(getpid()) + "-merged.vol")).string();
  ASSERT_EQ(run("merge" + shards + " -o " + merged).code, 0);
  EXPECT_TRUE(slurp(full) == slurp(merged)) << "volume files differ";
  const Result info = run("info " + full);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(json::parse(info.out)["probes"], 27);
  const json bakeRecord = json::parse(info.out)["bake"];
  EXPECT_EQ(bakeRecord["face_size"], 4);
  EXPECT_EQ(bakeRecord["quadrature"], "4 jittered rays per texel");
  EXPECT_EQ(bakeRecord["bounces"], 0);
  EXPECT_EQ(bakeRecord["gradients"], "neighbours");
  // Shards of another scene on the same grid, or with other settings, are refused by merge.
  const std::string other = writeFile("vol_scene_b.json", R"({
    "spherical_lights": [{"position": [0, 2, 0], "radius": 0.3, "radiance": [6, 5, 5]}],
    "volume": {"min": [-1, -1, -1], "max": [1, 1, 1], "dims": [3, 3, 3], "order": 2}})");
  const std::string foreign = (scratchDir() / (std::to_string(getpid()) + "-f1.vol")).string();
  ASSERT_EQ(
      run("bake " + other + " --face 4 --gradients neighbours --shard 1/2 -o " + foreign).code, 0);
  expectCleanFailure("merge" + shards.substr(0, shards.find(' ', 1)) + " " + foreign +
                     " -o /tmp/x.vol");
  ASSERT_EQ(run("bake " + scene + " --face 8 --shard 1/2 -o " + foreign).code, 0);
  expectCleanFailure("merge" + shards.substr(0, shards.find(' ', 1)) + " " + foreign +
                     " -o /tmp/x.vol");
  const Result probe = run("probe " + full + " --at 0,0.5,0 --lookup gradient");
  ASSERT_EQ(probe.code, 0) << probe.err;
  EXPECT_EQ(json::parse(probe.out)["coeffs"].size(), 4u);
  expectCleanFailure("bake " + scene + " --shard 2/2 -o /tmp/x.vol");
  expectCleanFailure("bake " + scene + " --shard 1 -o /tmp/x.vol");
  expectCleanFailure("probe " + writeFile("junk.vol", std::string(200, 'j')) + " --at 0,0,0");
  expectCleanFailure("probe " + full + " --at 0,0 --lookup gradient");
  expectCleanFailure("probe " + full + " --at 0,0,0 --normal 0,0,0");
  EXPECT_EQ(run("probe " + full + " --at 0,0.5,0 --normal 0,1,0").code, 0);
  expectCleanFailure("merge" + shards.substr(0, shards.find(' ', 1)) + " -o /tmp/x.vol");

  // Interrupted checkpointed bake (SIGKILL after 2 of 5 pieces, injected): no volume file, two
  // valid pieces; a rerun resumes from them and gives the bytes of the uninterrupted bake.
  const std::string resumed = (scratchDir() / (std::to_string(getpid()) + "-resumed.vol")).string();
  const Result killed =
      run("bake " + scene + " --face 4 --gradients neighbours --checkpoints 5 -o " + resumed,
          "PRTLIGHT_FAULT_KILL_AFTER_PIECES=2");
  EXPECT_NE(killed.code, 0);
  EXPECT_FALSE(fs::exists(resumed));
  EXPECT_TRUE(fs::exists(resumed + ".part1-of-5"));
  EXPECT_FALSE(fs::exists(resumed + ".part2-of-5"));
  std::ofstream(resumed + ".part1-of-5", std::ios::binary | std::ios::app) << "x"; // corrupt one
  const Result again =
      run("bake " + scene + " --face 4 --gradients neighbours --checkpoints 5 -o " + resumed);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("1 of 5 checkpoints were already baked"), std::string::npos)
      << again.err;
  EXPECT_NE(again.err.find("re-baking checkpoint"), std::string::npos) << again.err;
  EXPECT_TRUE(slurp(resumed) == slurp(full)) << "volume files differ";
  for (int k = 0; k < 5; ++k)
    EXPECT_FALSE(fs::exists(resumed + ".part" + std::to_string(k) + "-of-5"));
  // Pieces left by an interrupted bake of another scene are re-baked, never mixed in.
  const Result otherKilled =
      run("bake " + other + " --face 4 --gradients neighbours --checkpoints 5 -o " + resumed,
          "PRTLIGHT_FAULT_KILL_AFTER_PIECES=2");
  EXPECT_NE(otherKilled.code, 0);
  const Result mixed =
      run("bake " + scene + " --face 4 --gradients neighbours --checkpoints 5 -o " + resumed);
  ASSERT_EQ(mixed.code, 0) << mixed.err;
  EXPECT_EQ(mixed.err.find("already baked"), std::string::npos) << mixed.err;
  EXPECT_TRUE(slurp(resumed) == slurp(full)) << "volume files differ";

  // Analytic gradients: shards keep them, and merging gives the one-piece bake's bytes.
  const std::string analytic = (scratchDir() / (std::to_string(getpid()) + "-an.vol")).string();
  ASSERT_EQ(run("bake " + scene + " --face 4 --gradients analytic -o " + analytic).code, 0);
  std::string anShards;
  for (int k = 0; k < 3; ++k) {
    const std::string sh =
        (scratchDir() / (std::to_string(getpid()) + "-an" + std::to_string(k) + ".vol")).string();
    ASSERT_EQ(run("bake " + scene + " --face 4 --gradients analytic --shard " + std::to_string(k) +
                  "/3 -o " + sh)
                  .code,
              0);
    anShards += " " + sh;
  }
  const std::string anMerged = (scratchDir() / (std::to_string(getpid()) + "-anm.vol")).string();
  ASSERT_EQ(run("merge" + anShards + " -o " + anMerged).code, 0);
  EXPECT_TRUE(slurp(analytic) == slurp(anMerged)) << "volume files differ";
  EXPECT_NE(slurp(analytic), slurp(full)); // different gradients than the neighbour differences
  expectCleanFailure("bake " + scene + " --gradients magic -o /tmp/x.vol");
}

TEST(Cli, StreamedProjectionPrintsTheSameJson) {
  const std::string map = "/usr/share/blender/datafiles/studiolights/world/city.exr";
  const Result loaded = run("project " + map + " --order 4");
  const Result streamed = run("project " + map + " --order 4 --stream");
  ASSERT_EQ(loaded.code, 0) << loaded.err;
  ASSERT_EQ(streamed.code, 0) << streamed.err;
  EXPECT_EQ(loaded.out, streamed.out);
  expectCleanFailure("project " + writeFile("tall.exr", "not an image") + " --stream");
  expectCleanFailure("project a.exr,b.exr,c.exr,d.exr,e.exr,f.exr --order 3 --stream"); // a cube
}

// A room made of one closed box, written as a solid (faces out), with a light inside: "auto"
// makes it a room (it encloses the probe grid and the light), so every probe is valid; "keep"
// leaves the faces out, every probe sees back faces, and bake warns naming the mesh.
TEST(Cli, OneBoxRoomBakesWithEveryProbeValid) {
  std::string obj = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\n"
                    "v -1 1 1\n";
  for (const char* f : {"1 3 2", "1 4 3", "5 6 7", "5 7 8", "1 2 6", "1 6 5", "4 8 7", "4 7 3",
                        "1 5 8", "1 8 4", "2 3 7", "2 7 6"})
    obj += std::string("f ") + f + "\n";
  const std::string objPath = writeFile("room.obj", obj);
  auto sceneWith = [&](const std::string& faces) {
    return writeFile("room_" + faces + ".json", R"({
      "meshes": [{"obj": ")" + objPath + R"(", "faces": ")" +
                                                    faces + R"("}],
      "spherical_lights": [{"position": [0, 0.5, 0], "radius": 0.1, "radiance": [20, 20, 20]}],
      "volume": {"min": [-0.8, -0.8, -0.8], "max": [0.8, 0.8, 0.8], "dims": [3, 3, 3]}})");
  };
  for (const std::string faces : {"auto", "flip", "keep"}) {
    const std::string out = (scratchDir() / (std::to_string(getpid()) + "-room.vol")).string();
    const Result r = run("bake " + sceneWith(faces) + " --face 8 --bounces 1 -o " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    const Result probe = run("probe " + out + " --at 0,0,0");
    ASSERT_EQ(probe.code, 0) << probe.err;
    const double dc = json::parse(probe.out)["coeffs"][0][0].get<double>();
    if (faces == "keep") { // the file's winding faces out: probes are "inside a solid"
      EXPECT_NE(r.err.find("27 of 27 probes are invalid"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("meshes[0] (" + objPath + ")"), std::string::npos) << r.err;
      EXPECT_EQ(dc, 0.0);
    } else {
      EXPECT_EQ(r.err.find("warning"), std::string::npos) << faces << ": " << r.err;
      EXPECT_GT(dc, 0.0) << faces;
    }
    if (faces == "auto") { // the room drawn lit only through its volume
      const std::string image = (scratchDir() / (std::to_string(getpid()) + "-room.exr")).string();
      const Result rendered = run("render " + sceneWith(faces) +
                                  " --backend cpu --size 16x16 --volume " + out + " -o " + image);
      ASSERT_EQ(rendered.code, 0) << rendered.err;
      const prtlight::Image img = prtlight::io::loadImage(image);
      double sum = 0;
      for (float v : img.rgb) sum += v;
      EXPECT_GT(sum, 0.0);
      expectCleanFailure("render " + sceneWith(faces) + " --backend reference --volume " + out +
                         " -o " + image);
      expectCleanFailure("render " + sceneWith(faces) +
                         " --backend cpu --volume /nonexistent.vol"
                         " -o " +
                         image);
    }
  }
  expectCleanFailure("bake " + sceneWith("inside-out") + " -o /tmp/x.vol");
}

// --extract-sun keeps its one "sun"; --extract-lights N lists up to N refit discs, none negative.
TEST(Cli, ExtractSunAndLights) {
  const std::string studio = "/usr/share/blender/datafiles/studiolights/world/studio.exr";
  const Result one = run("project " + studio + " --order 3 --extract-sun");
  ASSERT_EQ(one.code, 0) << one.err;
  const json sun = json::parse(one.out);
  ASSERT_TRUE(sun.contains("sun"));
  EXPECT_EQ(sun["coeffs"].size(), 9u);
  const Result four = run("project " + studio + " --order 3 --extract-lights 4");
  ASSERT_EQ(four.code, 0) << four.err;
  const json lights = json::parse(four.out)["lights"];
  ASSERT_GE(lights.size(), 2u);
  ASSERT_LE(lights.size(), 4u);
  for (const auto& l : lights)
    for (int c = 0; c < 3; ++c) EXPECT_GE(l["radiance"][c].get<double>(), 0.0);
  expectCleanFailure("project " + studio + " --order 3 --extract-lights 17");
  expectCleanFailure("project " + kForest + "," + kForest + " --order 3 --extract-lights 2");
}

// An extracted sun travels with the coefficients: eval adds it (facing it, by exactly the cap's
// pi L sin^2(tau)), rotate turns it with them, json export keeps it, and the formats that cannot
// hold it refuse unless told to fold it in (or, for three.js, to write DirectionalLights).
TEST(Cli, ExtractedSunIsCarriedDownstream) {
  const std::string sunset = "/usr/share/blender/datafiles/studiolights/world/sunset.exr";
  const std::string withSun = (scratchDir() / (std::to_string(getpid()) + "-sun.json")).string();
  ASSERT_EQ(run("project " + sunset + " --order 3 --extract-sun -o " + withSun).code, 0);
  const json file = json::parse(slurp(withSun));
  const json& sun = file["sun"];
  const glm::dvec3 d(sun["dir"][0].get<double>(), sun["dir"][1].get<double>(),
                     sun["dir"][2].get<double>());
  const double tau = sun["half_angle"].get<double>(), L = sun["radiance"][0].get<double>();
  json bare = file;
  bare.erase("sun");
  const std::string noSun = writeFile("nosun.json", bare.dump());
  auto irradiance = [&](const std::string& coeffs, const glm::dvec3& n) {
    const Result r = run("eval " + coeffs + " --irradiance --dir " + std::to_string(n.x) + "," +
                         std::to_string(n.y) + "," + std::to_string(n.z));
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out)["irradiance"][0].get<double>();
  };
  const double e1 = irradiance(withSun, d), e0 = irradiance(noSun, d);
  const double cap = std::numbers::pi * L * std::pow(std::sin(tau), 2);
  PRTLIGHT_EXPECT_NEAR_BOUND(e1 - e0, cap, 1e-9 * cap, prtlight::test::bounds::kDoubleRounding);
  EXPECT_GT(e1, 1.05 * e0); // the sun matters here: dropping it was > 5 % low
  // Rotated by 90 degrees about +y: (x, y, z) -> (z, y, -x); facing the turned sun, the same E.
  const std::string turned = (scratchDir() / (std::to_string(getpid()) + "-turned.json")).string();
  ASSERT_EQ(run("rotate " + withSun + " --matrix 0,0,1,0,1,0,-1,0,0 -o " + turned).code, 0);
  const json t = json::parse(slurp(turned));
  ASSERT_TRUE(t.contains("sun"));
  PRTLIGHT_EXPECT_NEAR_BOUND(t["sun"]["dir"][0].get<double>(), d.z, 1e-9,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(t["sun"]["dir"][2].get<double>(), -d.x, 1e-9,
                             prtlight::test::bounds::kDoubleRounding);
  PRTLIGHT_EXPECT_NEAR_BOUND(irradiance(turned, glm::dvec3(d.z, d.y, -d.x)), e1, 1e-9 * e1,
                             prtlight::test::bounds::kDoubleRounding);
  // Export.
  const Result asJson = run("export " + withSun + " --format json");
  ASSERT_EQ(asJson.code, 0) << asJson.err;
  EXPECT_TRUE(json::parse(asJson.out).contains("sun"));
  expectCleanFailure("export " + withSun + " --format flat-interleaved");
  expectCleanFailure("export " + withSun + " --format threejs");
  expectCleanFailure("export " + withSun + " --format json --lights directional");
  const Result folded = run("export " + withSun + " --format flat-interleaved --lights fold");
  ASSERT_EQ(folded.code, 0) << folded.err;
  const Result three = run("export " + withSun + " --format threejs --lights directional");
  ASSERT_EQ(three.code, 0) << three.err;
  const json dl = json::parse(three.out)["directionalLights"];
  ASSERT_EQ(dl.size(), 1u);
  PRTLIGHT_EXPECT_NEAR_BOUND(dl[0]["intensity"].get<double>(), cap, 1e-6 * cap,
                             prtlight::test::bounds::kFloatRounding);
}

// What a newcomer meets first (issue 15, "CLI"): a version, errors that name the command and
// point at its own help, typed-in range ends, stdin, many directions at once, clean numbers.
TEST(Cli, NewcomerFacingBehaviour) {
  const Result version = run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out.rfind("prtlight ", 0), 0u) << version.out;
  const Result bogus = run("bogus");
  EXPECT_EQ(bogus.code, 2);
  EXPECT_NE(bogus.err.find("unknown command \"bogus\""), std::string::npos) << bogus.err;
  const Result bare = run("light");
  EXPECT_EQ(bare.code, 2);
  EXPECT_NE(bare.err.find("(see prtlight light --help)"), std::string::npos) << bare.err;
  const Result badOption = run("light disc --dir 0,1,0 --order 2 --half-angle x");
  EXPECT_NE(badOption.err.find("(see prtlight light disc --help)"), std::string::npos)
      << badOption.err;
  // pi to 12 digits is the end of the range, clamped; beyond the slack it stays an error.
  const Result pi = run("light disc --dir 0,1,0 --order 2 --half-angle 3.14159265359");
  ASSERT_EQ(pi.code, 0) << pi.err;
  PRTLIGHT_EXPECT_NEAR_BOUND(
      json::parse(pi.out)["coeffs"][0][0].get<double>(), 2.0 * std::sqrt(std::numbers::pi), 1e-12,
      prtlight::test::bounds::kDoubleRounding); // the whole sphere: 4 pi y_00
  expectCleanFailure("light disc --dir 0,1,0 --order 2 --half-angle 3.1416");
  // No -0.0 (x and z of a light straight up are zero), and "-" reads stdin.
  const Result up = run("light directional --dir 0,1,0 --order 2");
  EXPECT_EQ(up.out.find("-0.0"), std::string::npos) << up.out;
  const std::string coeffs = writeFile("up.json", up.out);
  const Result piped = run("eval - --dir 0,1,0 --irradiance", "", coeffs);
  ASSERT_EQ(piped.code, 0) << piped.err;
  const Result direct = run("eval " + coeffs + " --dir 0,1,0 --irradiance");
  EXPECT_EQ(piped.out, direct.out);
  // eval --dirs: one answer per line of the file, the same as one --dir at a time.
  const std::string dirs = writeFile("dirs.txt", "0 1 0\n# a comment\n\n1,0,0\n0 0 -1\n");
  const Result many = run("eval " + coeffs + " --dirs " + dirs + " --irradiance");
  ASSERT_EQ(many.code, 0) << many.err;
  const json m = json::parse(many.out);
  ASSERT_EQ(m["irradiance"].size(), 3u);
  EXPECT_EQ(m["irradiance"][0], json::parse(direct.out)["irradiance"]);
  expectCleanFailure("eval " + coeffs + " --dirs " + writeFile("bad_dirs.txt", "0 1\n"));
  // three.js has one convention: asking for another is an error, not ignored.
  expectCleanFailure("export " + coeffs + " --format threejs --convention no-condon-shortley");
}

// probe: floats printed as floats, and a point outside the box is clamped with a warning.
TEST(Cli, ProbePrintsFloatsAndWarnsWhenClamped) {
  const std::string scene =
      writeFile("probe_scene.json", R"({"meshes": [{"sphere": {"radius": 0.3}}],
    "environment": [{"hemisphere": {"sky": [1, 0.9, 0.8], "ground": [0.2, 0.2, 0.2]}}],
    "volume": {"min": [-1, -1, -1], "max": [1, 1, 1], "dims": [2, 2, 2]}})");
  const std::string vol = writeFile("probe.vol", "");
  ASSERT_EQ(run("bake " + scene + " --face 8 -o " + vol).code, 0);
  const Result inside = run("probe " + vol + " --at 0.9,0.9,0.9");
  ASSERT_EQ(inside.code, 0) << inside.err;
  EXPECT_TRUE(inside.err.empty()) << inside.err;
  // Every number as printed (not as a JSON library would print it again) reads back to the same
  // float with at most 9 significant digits.
  const std::string printed = inside.out.substr(inside.out.find("\"coeffs\""));
  std::vector<std::string> numbers;
  for (std::size_t at = 0; (at = printed.find_first_of("-0123456789", at)) != std::string::npos;) {
    const std::size_t end = printed.find_first_of(",]", at);
    numbers.push_back(printed.substr(at, end - at));
    at = end;
  }
  ASSERT_EQ(numbers.size(), 27u) << inside.out;
  for (const std::string& text : numbers) {
    const json v = json::parse(text);
    std::string mantissa = text.substr(0, text.find_first_of("eE"));
    mantissa.erase(std::remove_if(mantissa.begin(), mantissa.end(),
                                  [](char c) { return !std::isdigit((unsigned char)c); }),
                   mantissa.end());
    mantissa.erase(0, mantissa.find_first_not_of('0')); // leading zeros are not significant
    PRTLIGHT_EXPECT_LE(mantissa.size(), 9u) << text;
    // What was printed is the shortest decimal of the float it came from, not the float widened.
    char shortest[32];
    const auto end = std::to_chars(shortest, shortest + sizeof shortest, v.get<float>()).ptr;
    EXPECT_EQ(std::strtod(std::string(shortest, end).c_str(), nullptr), v.get<double>()) << text;
  }
  const Result outside = run("probe " + vol + " --at 5,0,0");
  ASSERT_EQ(outside.code, 0) << outside.err;
  EXPECT_NE(outside.err.find("outside the volume's box"), std::string::npos) << outside.err;
}

// --format filament against Filament's own definition, written out here: its shader evaluates
// Irradiance_SphericalHarmonics(n) = sum k_i p_i(n), p = (1, y, z, x, yx, yz, 3z^2 - 1, zx,
// x^2 - y^2), and takes that as the Lambertian diffuse, E(n)/pi. So the nine exported triples in
// that bare polynomial must give prtlight's irradiance over pi.
// Unity's definition, written out here: SphericalHarmonicsL2 holds what the shader sums.
// unity_SHAr/g/b = (sh[c,3], sh[c,1], sh[c,2], sh[c,0] - sh[c,6]), unity_SHBr/g/b = (sh[c,4],
// sh[c,5], 3 sh[c,6], sh[c,7]), unity_SHC = (sh[0,8], sh[1,8], sh[2,8]); ShadeSH9(n) =
// SHA . (n, 1) + SHB . (n.x n.y, n.y n.z, n.z n.z, n.z n.x) + SHC (n.x^2 - n.y^2), the Lambertian
// E / pi, in Unity's left-handed frame (z negated from prtlight's right-handed one).
TEST(Cli, UnityExportIsWhatUnitysShaderEvaluates) {
  const std::string coeffs =
      writeFile("forest3u.json", run("project " + kForest + " --order 3").out);
  const Result u = run("export " + coeffs + " --format unity");
  ASSERT_EQ(u.code, 0) << u.err;
  const json j = json::parse(u.out);
  EXPECT_EQ(j["type"], "SphericalHarmonicsL2");
  const json& sh = j["sh"];
  ASSERT_EQ(sh.size(), 3u);
  for (const glm::dvec3 n :
       {glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1),
        glm::normalize(glm::dvec3(1, 2, 3)), glm::normalize(glm::dvec3(-2, 0.5, 1))}) {
    const glm::dvec3 nu(n.x, n.y, -n.z);
    glm::dvec3 shade(0.0);
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(sh[std::size_t(c)].size(), 9u);
      auto at = [&](int i) { return sh[std::size_t(c)][std::size_t(i)].get<double>(); };
      const double a[4] = {at(3), at(1), at(2), at(0) - at(6)};
      const double b[4] = {at(4), at(5), 3.0 * at(6), at(7)};
      shade[c] = a[0] * nu.x + a[1] * nu.y + a[2] * nu.z + a[3] + b[0] * nu.x * nu.y +
                 b[1] * nu.y * nu.z + b[2] * nu.z * nu.z + b[3] * nu.z * nu.x +
                 at(8) * (nu.x * nu.x - nu.y * nu.y);
    }
    char dir[96];
    std::snprintf(dir, sizeof dir, "%.17g,%.17g,%.17g", n.x, n.y, n.z);
    const Result e = run("eval " + coeffs + " --dir " + dir + " --irradiance");
    ASSERT_EQ(e.code, 0) << e.err;
    const auto irr = json::parse(e.out)["irradiance"];
    for (int c = 0; c < 3; ++c)
      PRTLIGHT_EXPECT_NEAR_BOUND(shade[c], irr[c].get<double>() / std::numbers::pi,
                                 1e-12 * std::max(1.0, std::abs(shade[c])),
                                 prtlight::test::bounds::kDoubleRounding)
          << c;
  }
  expectCleanFailure("export " + coeffs + " --format unity --convention condon-shortley");
  // A file with an extracted sun cannot go into SphericalHarmonicsL2 unless folded.
  const std::string sunny = writeFile(
      "sunset_sun.json", run("project /usr/share/blender/datafiles/studiolights/world/sunset.exr "
                             "--order 3 --extract-sun")
                             .out);
  expectCleanFailure("export " + sunny + " --format unity");
  EXPECT_EQ(run("export " + sunny + " --format unity --lights fold").code, 0);
}

namespace {

// Filament's Irradiance_SphericalHarmonics(n): the bare polynomial sum k_i p_i(n) over the nine
// sh.txt triples (E(n) / pi).
glm::dvec3 filamentShader(const std::vector<glm::dvec3>& k, const glm::dvec3& n) {
  const double p[9] = {1.0,
                       n.y,
                       n.z,
                       n.x,
                       n.y * n.x,
                       n.y * n.z,
                       3.0 * n.z * n.z - 1.0,
                       n.z * n.x,
                       n.x * n.x - n.y * n.y};
  glm::dvec3 sum(0.0);
  for (int i = 0; i < 9; ++i) sum += k[std::size_t(i)] * p[i];
  return sum;
}

} // namespace

TEST(Cli, FilamentExportIsWhatFilamentsShaderEvaluates) {
  const std::string coeffs =
      writeFile("forest3.json", run("project " + kForest + " --order 3").out);
  const Result f = run("export " + coeffs + " --format filament");
  ASSERT_EQ(f.code, 0) << f.err;
  std::vector<glm::dvec3> k;
  std::istringstream lines(f.out);
  for (std::string line; std::getline(lines, line);) {
    glm::dvec3 v;
    ASSERT_EQ(std::sscanf(line.c_str(), "(%lf, %lf, %lf);", &v.x, &v.y, &v.z), 3) << line;
    EXPECT_NE(line.find(", irradiance, pre-scaled base"), std::string::npos) << line;
    k.push_back(v);
  }
  ASSERT_EQ(k.size(), 9u);
  for (const glm::dvec3 n :
       {glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0),
        glm::normalize(glm::dvec3(1, 2, 3)), glm::normalize(glm::dvec3(-2, 0.5, 1))}) {
    const glm::dvec3 filament = filamentShader(k, n);
    const Result e = run("eval " + coeffs + " --dir " + std::to_string(n.x) + "," +
                         std::to_string(n.y) + "," + std::to_string(n.z) + " --irradiance");
    ASSERT_EQ(e.code, 0) << e.err;
    const auto irr = json::parse(e.out)["irradiance"];
    for (int c = 0; c < 3; ++c) // --dir prints 6 decimals: the direction itself is that close
      PRTLIGHT_EXPECT_NEAR_BOUND(filament[c], irr[c].get<double>() / std::numbers::pi, 1e-5,
                                 "the test passes --dir through std::to_string: 6 decimals")
          << c;
  }
  expectCleanFailure("export " + coeffs + " --format filament --convention condon-shortley");
}

// A probe under a skylight sees the sky through it at the scene file's projection order (8), not
// at the shading order: a disc sun straight above a 0.8 m opening, 0.5 m below it, is wholly in
// view, so with black walls (no bounce) the probe's SH is the disc's own closed form. Through bands
// l < 3 alone the sun would be a lobe some 60 degrees wide, most of it behind the ceiling (33 %
// off in the nine coefficients; 3 % at order 8, whose lobe still spreads a little past the edge).
TEST(CliBakeSky, ProbesSeeTheSkyThroughAnOpeningAtTheProjectionOrder) {
  std::string obj;
  int vertices = 0;
  auto quad = [&](glm::dvec3 p, glm::dvec3 u, glm::dvec3 v) { // faces u x v
    for (const glm::dvec3 q : {p, p + u, p + u + v, p + v})
      obj +=
          "v " + std::to_string(q.x) + " " + std::to_string(q.y) + " " + std::to_string(q.z) + "\n";
    const int a = vertices + 1;
    obj += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + 2) +
           "\nf " + std::to_string(a) + " " + std::to_string(a + 2) + " " + std::to_string(a + 3) +
           "\n";
    vertices += 4;
  };
  const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  quad({-2, 0, -2}, 4.0 * z, 4.0 * x); // floor, facing up
  quad({-2, 0, -2}, 2.5 * y, 4.0 * z); // the walls, facing in
  quad({2, 0, -2}, 4.0 * z, 2.5 * y);
  quad({-2, 0, -2}, 4.0 * x, 2.5 * y);
  quad({-2, 0, 2}, 2.5 * y, 4.0 * x);
  quad({-2, 2.5, -2}, 1.6 * x, 4.0 * z); // the ceiling, facing down, around x, z in [-0.4, 0.4]
  quad({0.4, 2.5, -2}, 1.6 * x, 4.0 * z);
  quad({-0.4, 2.5, -2}, 0.8 * x, 1.6 * z);
  quad({-0.4, 2.5, 0.4}, 0.8 * x, 1.6 * z);
  const std::string room = writeFile("skylight_room.obj", obj);
  const std::string scene = writeFile("skylight_disc.json", R"({"meshes": [{"obj": ")" + room +
                                                                R"(", "faces": "keep"}],
      "environment": [{"disc": {"dir": [0, 1, 0], "half_angle": 0.2, "color": [50, 50, 50]}}],
      "volume": {"min": [-0.5, 1.5, -0.5], "max": [0.5, 2.0, 0.5], "dims": [3, 2, 3]}})");
  const std::string volume = writeFile("skylight_disc.vol", "");
  const Result b = run("bake " + scene + " --face 32 --bounces 0 -o " + volume);
  ASSERT_EQ(b.code, 0) << b.err;
  const json got = json::parse(run("probe " + volume + " --at 0,2,0").out)["coeffs"];
  const json want = json::parse(
      run("light disc --dir 0,1,0 --half-angle 0.2 --order 3 --color 50,50,50").out)["coeffs"];
  double num = 0, den = 0;
  for (std::size_t i = 0; i < 9; ++i) {
    num += std::pow(got[i][0].get<double>() - want[i][0].get<double>(), 2);
    den += std::pow(want[i][0].get<double>(), 2);
  }
  PRTLIGHT_EXPECT_LE_BOUND(std::sqrt(num / den), 0.08,
                           "an order-8 sky's lobe reaches a little past the opening's edge");
}

// cmgen's placement of a lat-long map, written out from its source (libs/ibl/src/CubemapUtils.cpp,
// equirectangularToCubemap, then cmgen's default mirroring, CubemapUtils::mirrorCubemap): the cube
// texel facing N shows pixel (floor xf, floor yf) of the map, with s = (-N.x, N.y, N.z),
// xf = (atan2(s.x, s.z) / pi + 1) / 2 (W - 1) and yf = (1 - asin(s.y) 2 / pi) / 2 (H - 1). So a map
// resampled here through that lookup into prtlight's own lat-long layout is the sky cmgen shows;
// its plain export must equal the original's export with --placement cmgen.
TEST(CliCmgen, PlacementIsWhereCmgenPutsTheMap) {
  const int w = 256, h = 128;
  const double pi = std::numbers::pi;
  // Smooth, asymmetric in every axis: a blob, a ramp across u, a tint that changes with v.
  auto texel = [&](int i, int j) {
    const double u = (i + 0.5) / w, v = (j + 0.5) / h;
    const double blob = 3.0 * std::exp(-((u - 0.7) * (u - 0.7) + (v - 0.3) * (v - 0.3)) / 0.01);
    return glm::vec3(float(0.2 + blob + 0.5 * u), float(0.3 + 0.5 * blob * v), float(0.1 + v));
  };
  auto put = [](prtlight::Image& img, int i, int j, const glm::vec3& c) {
    float* p = img.pixel(i, j);
    p[0] = c.x, p[1] = c.y, p[2] = c.z;
  };
  prtlight::Image map(w, h), cmgen(w, h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) put(map, i, j, texel(i, j));
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      // prtlight's direction of pixel (i, j) (docs/conventions.md), looked up as cmgen does.
      const double theta = pi * (j + 0.5) / h, phi = 2 * pi * ((i + 0.5) / w - 0.5);
      const glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta),
                         std::sin(theta) * std::sin(phi));
      const glm::dvec3 s(-d.x, d.y, d.z);
      const double xf = (std::atan2(s.x, s.z) / pi + 1.0) * 0.5 * (w - 1);
      const double yf = (1.0 - std::asin(s.y) * 2.0 / pi) * 0.5 * (h - 1);
      put(cmgen, i, j, texel(int(xf), int(yf)));
    }
  const std::string original = (scratchDir() / "cmgen_original.exr").string(),
                    shown = (scratchDir() / "cmgen_shown.exr").string();
  prtlight::io::saveImage(original, map);
  prtlight::io::saveImage(shown, cmgen);
  auto irradiances = [&](const std::string& exportArgs, const std::string& image) {
    const std::string coeffs =
        writeFile("cmgen_" + std::to_string(std::hash<std::string>{}(exportArgs + image)) + ".json",
                  run("project " + image + " --order 3").out);
    const Result f = run("export " + coeffs + " --format filament" + exportArgs);
    EXPECT_EQ(f.code, 0) << f.err;
    std::vector<glm::dvec3> k;
    std::istringstream lines(f.out);
    for (std::string line; std::getline(lines, line);) {
      glm::dvec3 v;
      if (std::sscanf(line.c_str(), "(%lf, %lf, %lf);", &v.x, &v.y, &v.z) == 3) k.push_back(v);
    }
    EXPECT_EQ(k.size(), 9u);
    k.resize(9);
    std::vector<double> e; // Filament's polynomial, luminance-free: every channel
    for (int q = 0; q < 64; ++q) {
      const double z = 1 - (2 * q + 1) / 64.0, r = std::sqrt(1 - z * z), a = 2.399963229728653 * q;
      const glm::dvec3 n(r * std::cos(a), z, r * std::sin(a));
      const glm::dvec3 sum = filamentShader(k, n);
      e.insert(e.end(), {sum.x, sum.y, sum.z});
    }
    return e;
  };
  const std::vector<double> truth = irradiances("", shown);
  const std::vector<double> placed = irradiances(" --placement cmgen", original);
  const std::vector<double> plain = irradiances("", original);
  double peak = 0, placedGap = 0, plainGap = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    peak = std::max(peak, std::abs(truth[i]));
    placedGap = std::max(placedGap, std::abs(placed[i] - truth[i]));
    plainGap = std::max(plainGap, std::abs(plain[i] - truth[i]));
  }
  // cmgen spreads W columns over W - 1 and truncates to a pixel: about a pixel's shift remains.
  PRTLIGHT_EXPECT_LE_BOUND(placedGap / peak, 1e-2, "cmgen's (W - 1) column mapping and truncation");
  EXPECT_GT(plainGap / peak, 0.1) << "the map must be asymmetric enough to show the turn";
  expectCleanFailure("export " +
                     writeFile("cmgen_any.json", run("project " + original + " --order 3").out) +
                     " --format threejs --placement cmgen");
}

namespace {

const char* kBackgroundScene = R"({
    "camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov_y_degrees": 40, "exposure": 1},
    "meshes": [{"sphere": {"center": [0, 0, 0], "radius": 0.5, "segments": 32}}],
    "environment": [{"hemisphere": {"up": [0, 1, 0], "sky": [0.6, 0.8, 1.0],
                                    "ground": [0.3, 0.2, 0.1]}}]})";

// --background environment through one backend: the corners look past the sphere, above the
// horizon at the top and below it at the bottom; the sphere's pixels stay as they were.
void expectEnvironmentBackground(const std::string& scene, const std::string& backend) {
  const std::string black =
      (scratchDir() / (std::to_string(getpid()) + "-black-" + backend + ".exr")).string();
  const std::string sky =
      (scratchDir() / (std::to_string(getpid()) + "-sky-" + backend + ".exr")).string();
  const std::string common = "render " + scene + " --backend " + backend + " --size 32x32 --spp 4";
  ASSERT_EQ(run(common + " -o " + black).code, 0) << backend;
  const Result r = run(common + " --background environment -o " + sky);
  ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
  const prtlight::Image a = prtlight::io::loadImage(black), b = prtlight::io::loadImage(sky);
  const float skyColour[3] = {0.6f, 0.8f, 1.0f}, groundColour[3] = {0.3f, 0.2f, 0.1f};
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(a.pixel(0, 0)[c], 0.0f) << backend;
    EXPECT_FLOAT_EQ(b.pixel(0, 0)[c], skyColour[c]) << backend;
    EXPECT_FLOAT_EQ(b.pixel(31, 31)[c], groundColour[c]) << backend;
    EXPECT_EQ(a.pixel(16, 16)[c], b.pixel(16, 16)[c]) << backend << ": the sphere is kept";
  }
}

} // namespace

// Uncovered pixels show the environment along the camera ray (--background or the scene's
// "background"), and 8-bit outputs take the scene's camera.exposure unless --exposure is given.
TEST(Cli, BackgroundAndExposureComeFromTheSceneOrTheFlags) {
  const std::string scene = writeFile("background.json", kBackgroundScene);
  for (const std::string backend : {"cpu", "reference"})
    expectEnvironmentBackground(scene, backend);
  // 8-bit: the scene's exposure (1 stop) equals --exposure 1 and differs from --exposure 0.
  auto png = [](const std::string& name) {
    return (scratchDir() / (std::to_string(getpid()) + "-" + name + ".png")).string();
  };
  const std::string fromScene = png("exposure-scene"), one = png("exposure-1"),
                    zero = png("exposure-0");
  const std::string cpu = "render " + scene + " --backend cpu --size 16x16 -o ";
  ASSERT_EQ(run(cpu + fromScene).code, 0);
  ASSERT_EQ(run(cpu + one + " --exposure 1").code, 0);
  ASSERT_EQ(run(cpu + zero + " --exposure 0").code, 0);
  EXPECT_EQ(slurp(fromScene), slurp(one));
  EXPECT_NE(slurp(fromScene), slurp(zero));
  expectCleanFailure(cpu + zero + " --background grey");
  const std::string bad = writeFile("bad_background.json", R"({"background": "grey"})");
  expectCleanFailure("render " + bad + " --backend cpu -o " + zero);
}

// The same background through OSMesa (named Gl*: the TSan pass leaves Mesa's threads out).
TEST(Cli, GlBackendDrawsTheSameBackground) {
  expectEnvironmentBackground(writeFile("background_gl.json", kBackgroundScene), "osmesa");
}

// Relighting from the CLI: a transfer bake relit under the scene's own sky gives the volume that
// `bake` gives, turned skies included; transfer and radiance volumes are never confused.
TEST(Cli, TransferBakeRelitEqualsARebake) {
  const std::string sky = (scratchDir() / "relight-sky.json").string();
  ASSERT_EQ(run("light directional --dir 0.4,1,0.3 --order 3 --color 3,2.5,2 -o " + sky).code, 0);
  auto scene = [&](double degrees) {
    return writeFile("relight-scene-" + std::to_string(int(degrees)) + ".json",
                     R"({
    "materials": [{"name": "clay", "albedo": [0.7, 0.5, 0.3]}],
    "meshes": [{"sphere": {"center": [0, -1.2, 0], "radius": 0.8, "segments": 24},
                "material": "clay"}],
    "spherical_lights": [{"position": [0.5, 1, 0], "radius": 0.2, "radiance": [5, 5, 5]}],
    "environment": [{"coeffs": ")" +
                         sky + R"(", "rotation": {"axis": [0, 1, 0], "degrees": )" +
                         std::to_string(degrees) + R"(}}],
    "volume": {"min": [-1, -0.2, -1], "max": [1, 1, 1], "dims": [3, 2, 3], "order": 2}})");
  };
  const std::string settings = " --face 8 --bounces 1 --gradients analytic";
  const std::string transfer = (scratchDir() / "relight-transfer.vol").string();
  const Result baked = run("bake " + scene(0) + settings + " --transfer 3 -o " + transfer);
  ASSERT_EQ(baked.code, 0) << baked.err;
  const Result info = run("info " + transfer);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(json::parse(info.out)["kind"], "transfer");
  EXPECT_EQ(json::parse(info.out)["sky_order"], 3);
  for (double degrees : {0.0, 90.0}) {
    const std::string rebaked = (scratchDir() / "relight-rebaked.vol").string(),
                      relit = (scratchDir() / "relight-relit.vol").string();
    ASSERT_EQ(run("bake " + scene(degrees) + settings + " -o " + rebaked).code, 0);
    const Result r = run("relight " + transfer + " --sky " + sky + " --turn " +
                         std::to_string(degrees) + " -o " + relit);
    ASSERT_EQ(r.code, 0) << r.err;
    const prtlight::RadianceVolume a = prtlight::io::readVolume(relit),
                                   b = prtlight::io::readVolume(rebaked);
    ASSERT_EQ(a.coeffs.size(), b.coeffs.size());
    ASSERT_EQ(a.gradients.size(), b.gradients.size());
    double diff = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < a.coeffs.size(); ++i) {
      diff = std::max(diff, std::abs(double(a.coeffs[i]) - b.coeffs[i]));
      scale = std::max(scale, std::abs(double(b.coeffs[i])));
    }
    for (std::size_t i = 0; i < a.gradients.size(); ++i)
      diff = std::max(diff, std::abs(double(a.gradients[i]) - b.gradients[i]));
    PRTLIGHT_EXPECT_LE_BOUND(diff / scale, 1e-5, "issue 18's figure") << degrees << " degrees";
    EXPECT_EQ(a.valid, b.valid);
  }
  expectCleanFailure("probe " + transfer + " --at 0,0,0");
  expectCleanFailure("relight " + (scratchDir() / "relight-rebaked.vol").string() + " --sky " +
                     sky + " -o /tmp/x.vol");
  expectCleanFailure("relight " + transfer + " --sky " + sky + " --turn nan -o /tmp/x.vol");
  expectCleanFailure("relight " + transfer + " --sky " + sky + " --axis 0,0,0 -o /tmp/x.vol");
  expectCleanFailure("relight " + transfer + " -o /tmp/x.vol");
  expectCleanFailure("bake " + scene(0) + " --transfer 0 -o /tmp/x.vol");
  // Shards merge into the one-piece bake's bytes, and an interrupted checkpointed bake resumes to
  // them too; radiance and transfer shards do not mix.
  std::string shards;
  for (int k = 0; k < 2; ++k) {
    const std::string shard = (scratchDir() / ("transfer-shard" + std::to_string(k))).string();
    ASSERT_EQ(run("bake " + scene(0) + settings + " --transfer 3 --shard " + std::to_string(k) +
                  "/2 -o " + shard)
                  .code,
              0);
    shards += " " + shard;
  }
  const std::string merged = (scratchDir() / "transfer-merged.vol").string();
  const Result m = run("merge" + shards + " -o " + merged);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(slurp(merged) == slurp(transfer)) << "merged transfer shards differ";
  const std::string radianceShard = (scratchDir() / "radiance-shard").string();
  ASSERT_EQ(run("bake " + scene(0) + settings + " --shard 1/2 -o " + radianceShard).code, 0);
  expectCleanFailure("merge" + shards.substr(0, shards.find(' ', 1)) + " " + radianceShard +
                     " -o /tmp/x.vol");
  const std::string resumed = (scratchDir() / "transfer-resumed.vol").string();
  const Result killed =
      run("bake " + scene(0) + settings + " --transfer 3 --checkpoints 4 -o " + resumed,
          "PRTLIGHT_FAULT_KILL_AFTER_PIECES=2");
  EXPECT_NE(killed.code, 0);
  EXPECT_FALSE(fs::exists(resumed));
  const Result again =
      run("bake " + scene(0) + settings + " --transfer 3 --checkpoints 4 -o " + resumed);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("2 of 4 checkpoints were already baked"), std::string::npos)
      << again.err;
  EXPECT_TRUE(slurp(resumed) == slurp(transfer)) << "resumed transfer bake differs";
  EXPECT_FALSE(fs::exists(resumed + ".part0-of-4"));
}
