// Scene files: errors that name the field, glTF node transforms, OBJ winding, and regression
// inputs found by fuzzing. GL-free.
#include <prtlight/core/error.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/scene/scene.hpp>

#include <memory>

#include <filesystem>

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <numbers>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {
const fs::path kSceneDir = PRTLIGHT_TEST_SCENES;
} // namespace

TEST(SceneFiles, ErrorsNameTheField) {
  auto expectError = [](const std::string& json, const std::string& field) {
    try {
      io::parseScene(json, "/tmp", "s.json");
      ADD_FAILURE() << "no error for " << json;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectError(R"({"meshes": [{"sphere": {}, "material": "nope"}]})", "meshes[0].material");
  expectError(R"({"camera": {"position": [0, 0]}})", "camera.position");
  expectError(R"({"spherical_lights": [{"position": [0,0,0], "radius": -1, "radiance": [1,1,1]}]})",
              "spherical_lights[0].radius");
  expectError(R"({"meshes": [{"obj": "missing.obj"}]})", "meshes[0]");
  expectError(R"({"sh_order": 9})", "sh_order");
  expectError(R"({"colour": 1})", "scene.colour");
  expectError(R"({"environment": [{"map": "nope.exr"}]})", "environment[0]");
  expectError("{", "malformed");
}

TEST(SceneFiles, GltfWithNodeTransform) {
  const Mesh m = io::loadGltf((kSceneDir / "triangle.gltf").string());
  ASSERT_EQ(m.positions.size(), 3u);
  ASSERT_EQ(m.indices.size(), 3u);
  // translation (0, 0, -2) after scale 2: vertex (1, 0, 0) lands at (2, 0, -2).
  EXPECT_EQ(m.positions[1], glm::vec3(2, 0, -2));
  PRTLIGHT_EXPECT_NEAR_BOUND(m.normals[0].z, 1.0f, 1e-6f, prtlight::test::bounds::kFloatRounding);
  EXPECT_THROW(io::loadGltf("/nonexistent.gltf"), Error);
}

TEST(SceneFiles, ObjWindingIsMadeOutward) {
  const Mesh bunny = io::loadObj("/usr/share/glmark2/models/bunny.obj");
  double volume = 0.0;
  for (std::size_t i = 0; i < bunny.indices.size(); i += 3) {
    const glm::dvec3 a(bunny.positions[bunny.indices[i]]), b(bunny.positions[bunny.indices[i + 1]]),
        c(bunny.positions[bunny.indices[i + 2]]);
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  EXPECT_GT(volume, 0.0);
  EXPECT_EQ(bunny.normals.size(), bunny.positions.size());
}

// "faces": "auto" on closed meshes: the bunny, which the probe grid surrounds, is an object and
// faces out, although the grid box's centre lies inside it (the viewer's scene); a closed box that
// holds the grid is a room and faces in. The camera is outside both, and there are no lights.
TEST(SceneFiles, AutoFacesTellARoomFromAnObjectItsProbeGridSurrounds) {
  const fs::path dir = fs::temp_directory_path() / "prtlight_auto_faces";
  fs::create_directories(dir);
  {
    std::ofstream box(dir / "box.obj");
    for (int k = 0; k < 8; ++k)
      box << "v " << (k & 1 ? 3 : -3) << " " << (k & 2 ? 3 : -3) << " " << (k & 4 ? 3 : -3) << "\n";
    box << "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\n"
           "f 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
  }
  auto outwardFraction = [](const Scene& scene) {
    const Mesh& m = scene.meshes.at(0);
    glm::dvec3 centre(0.0);
    for (const auto& p : m.positions) centre += glm::dvec3(p);
    centre /= double(m.positions.size());
    std::size_t outward = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v)
      outward += glm::dot(glm::dvec3(m.normals[v]), glm::dvec3(m.positions[v]) - centre) > 0.0;
    return double(outward) / double(m.positions.size());
  };
  auto sceneWith = [&](const std::string& obj, const std::string& box) {
    return io::parseScene(R"({"camera": {"position": [0, 0.4, 9], "target": [0, 0, 0]},
      "meshes": [{"obj": ")" + obj +
                              R"("}], "volume": )" + box + "}",
                          dir.string(), "s.json");
  };
  const Scene bunny =
      sceneWith("/usr/share/glmark2/models/bunny.obj",
                R"({"min": [-1.6, -1.2, -1.6], "max": [1.6, 1.6, 1.6], "dims": [6, 6, 6]})");
  ASSERT_TRUE(io::isClosedMesh(bunny.meshes[0]));
  ASSERT_TRUE(io::meshEncloses(bunny.meshes[0], glm::dvec3(0.0, 0.2, 0.0))) << "the grid's centre";
  EXPECT_GT(outwardFraction(bunny), 0.8) << "an object the grid surrounds faces out";
  const Scene room =
      sceneWith("box.obj", R"({"min": [-2, -2, -2], "max": [2, 2, 2], "dims": [3, 3, 3]})");
  ASSERT_TRUE(io::isClosedMesh(room.meshes[0]));
  EXPECT_EQ(outwardFraction(room), 0.0) << "a room that holds the grid faces in";
  fs::remove_all(dir);
}

TEST(SceneFiles, MalformedGltfFoundByFuzzingIsAnError) {
  // Regression inputs from fuzz_gltf: a node naming a mesh that does not exist (was an uncaught
  // std::out_of_range), and a node that is its own child (unbounded recursion).
  EXPECT_THROW(io::loadGltf((kSceneDir / "fuzz_gltf_missing_mesh.gltf").string()), Error);
  EXPECT_THROW(io::loadGltf((kSceneDir / "fuzz_gltf_cycle.gltf").string()), Error);
  // fuzz/regressions/gltf holds these and the later ones, replayed by FuzzRegressions.gltf.
}

// A coefficient file with an extracted sun lights the scene with both: the sun becomes a disc
// term of the environment (the reference samples it as a disc), and its SH joins the sum.
TEST(SceneFiles, CoefficientFileWithASunAddsItsDisc) {
  const std::string dir = prtlight::testing::scratch("sun_scene").string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/sky.json")
      << R"({"order": 1, "coeffs": [[1, 1, 1]], "sun": {"dir": [0, 2, 0], "half_angle": 0.1,)"
      << R"( "radiance": [100, 90, 80], "solid_angle": 0.0314}})";
  const Scene s =
      io::parseScene(R"({"sh_order": 3, "environment": [{"coeffs": "sky.json"}]})", dir, "s.json");
  ASSERT_EQ(s.environmentSources.size(), 2u);
  EXPECT_EQ(s.environmentSources[1].kind, EnvironmentSource::Kind::Disc);
  PRTLIGHT_EXPECT_NEAR_BOUND(s.environmentSources[1].direction.y, 1.0, 1e-12,
                             prtlight::test::bounds::kDoubleRounding);
  // DC: the file's 1 plus the disc's integral of L y_00 over the cap, sqrt(pi) L (1 - cos tau).
  const double disc = std::sqrt(std::numbers::pi) * 100.0 * (1.0 - std::cos(0.1));
  PRTLIGHT_EXPECT_NEAR_BOUND(s.environment.coeffs[0].x, 1.0 + disc, 1e-9 * disc,
                             prtlight::test::bounds::kDoubleRounding);
  std::ofstream(dir + "/bad.json")
      << R"({"order": 1, "coeffs": [[1, 1, 1]], "sun": {"dir": [0, 0, 0], "half_angle": 0.1, "radiance": [1, 1, 1]}})";
  EXPECT_THROW(io::parseScene(R"({"environment": [{"coeffs": "bad.json"}]})", dir, "s.json"),
               Error);
}

// The bake record's scene hash sees the environment's sources, not only their projected SH: a
// checkpoint baked under one map is foreign to a bake under another even where the SH agree
// (the texels a bake's rays escape to differ).
TEST(SceneFiles, ContentHashSeesTheMapPixelsNotOnlyTheirSh) {
  Scene a;
  auto map = std::make_shared<Image>(8, 4);
  for (float& v : map->rgb) v = 0.5f;
  EnvironmentSource src;
  src.kind = EnvironmentSource::Kind::LatLongMap;
  src.latLong = map;
  a.environmentSources.push_back(src);
  a.environment = ShRgb(3);
  a.environment.coeffs[0] = glm::dvec3(1.0);
  Scene b = a;
  EXPECT_EQ(contentHash(a), contentHash(b));
  b.camera.position.x += 1.0f; // not something a bake sees
  EXPECT_EQ(contentHash(a), contentHash(b));
  auto other = std::make_shared<Image>(*map);
  other->rgb[5] = 0.75f; // one texel differs; the environment SH are left equal on purpose
  b.environmentSources[0].latLong = other;
  EXPECT_NE(contentHash(a), contentHash(b));
  b.environmentSources[0].latLong = map;
  b.environmentSources[0].intensity = 2.0;
  EXPECT_NE(contentHash(a), contentHash(b));
}

// A term's "rotation" turns it: a hemisphere with +Y up turned 90 degrees about +Z is the
// hemisphere with -X up (a different path: its SH is projected there directly), and the
// sources are looked up in the term's own frame (environmentRadiance, the background's).
TEST(SceneFiles, EnvironmentRotationTurnsTheTerm) {
  const Scene turned = io::parseScene(
      R"({"sh_order": 3, "environment": [{"hemisphere": {"up": [0, 1, 0], "sky": [1, 0.5, 0.2],
           "ground": [0.1, 0.2, 0.3]}, "rotation": {"axis": [0, 0, 1], "degrees": 90}}]})",
      "/tmp", "s.json");
  const Scene direct = io::parseScene(
      R"({"sh_order": 3, "environment": [{"hemisphere": {"up": [-1, 0, 0], "sky": [1, 0.5, 0.2],
           "ground": [0.1, 0.2, 0.3]}}]})",
      "/tmp", "s.json");
  ASSERT_EQ(turned.environment.coeffs.size(), direct.environment.coeffs.size());
  for (std::size_t i = 0; i < direct.environment.coeffs.size(); ++i)
    for (int c = 0; c < 3; ++c)
      PRTLIGHT_EXPECT_NEAR_BOUND(turned.environment.coeffs[i][c], direct.environment.coeffs[i][c],
                                 1e-12, prtlight::test::bounds::kDoubleRounding)
          << i;
  for (const glm::dvec3 d :
       {glm::dvec3(-1, 0.1, 0), glm::dvec3(1, 0.2, 0.3), glm::dvec3(0.1, 1, 0)})
    EXPECT_EQ(environmentRadiance(turned, glm::normalize(d)),
              environmentRadiance(direct, glm::normalize(d)));
  EXPECT_NE(contentHash(turned), contentHash(direct)) << "the orientation is part of the scene";
  for (const char* bad : {R"({"axis": [0, 0, 0], "degrees": 10})", R"({"axis": [0, 1, 0]})",
                          R"({"axis": [0, 1, 0], "degrees": 10, "angle": 1})"}) {
    try {
      io::parseScene(
          std::string(R"({"environment": [{"hemisphere": {"sky": [1, 1, 1]}, "rotation": )") + bad +
              "}]}",
          "/tmp", "s.json");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("environment[0].rotation"), std::string::npos)
          << e.what();
    }
  }
}

TEST(SceneFiles, EnvironmentWindowIsNamedOrRefused) {
  const Scene s = io::parseScene(
      R"({"environment_window": {"kind": "lanczos", "cutoff": 2.5}, "environment": []})", "/tmp",
      "s.json");
  EXPECT_EQ(s.environmentWindow, WindowKind::Lanczos);
  EXPECT_EQ(s.environmentWindowCutoff, 2.5);
  EXPECT_EQ(
      io::parseScene(R"({"environment_window": "hanning"})", "/tmp", "s.json").environmentWindow,
      WindowKind::Hanning);
  for (const char* bad : {R"({"environment_window": "gauss"})",
                          R"({"environment_window": {"kind": "hanning", "cutoff": -1}})",
                          R"({"environment_window": {"kind": "hanning", "width": 2}})"}) {
    try {
      io::parseScene(bad, "/tmp", "s.json");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("environment_window"), std::string::npos) << e.what();
    }
  }
}
