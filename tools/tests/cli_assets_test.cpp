// Scenes as a modelling tool writes them (issue 31, first part): a glTF's or an OBJ's own
// materials, KHR_lights_punctual lights and camera, through the real CLI, each checked against a
// closed form rendered by the reference renderer or cpu_ref, never against the loader's code.
#include <prtlight/io/image_io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using namespace prtlight::cli_test;

namespace {

constexpr double kPi = 3.141592653589793;

// Horizontal quads at height y facing +Y, one glTF primitive each (non-indexed triangles).
struct Quad {
  float x0, x1, z0, z1, y;
  int material; // -1: none
};

// A glTF with the quads on node 0, and `extraNodes` (JSON objects, comma-separated) after it;
// `rest` adds top-level members ("materials", "extensions", "cameras", ...).
std::string gltfWithQuads(const std::vector<Quad>& quads, const std::string& extraNodes,
                          const std::string& rest) {
  std::vector<float> data;
  for (const Quad& q : quads) {
    const float corners[6][2] = {{q.x0, q.z0}, {q.x0, q.z1}, {q.x1, q.z1},
                                 {q.x0, q.z0}, {q.x1, q.z1}, {q.x1, q.z0}};
    for (const auto& c : corners) data.insert(data.end(), {c[0], q.y, c[1]});
    for (int k = 0; k < 6; ++k) data.insert(data.end(), {0.0f, 1.0f, 0.0f});
  }
  std::string views, accessors, primitives;
  for (std::size_t i = 0; i < quads.size(); ++i) {
    const std::size_t offset = i * 144;
    const Quad& q = quads[i];
    views += std::string(i ? ", " : "") + R"({"buffer": 0, "byteOffset": )" +
             std::to_string(offset) + R"(, "byteLength": 72}, {"buffer": 0, "byteOffset": )" +
             std::to_string(offset + 72) + R"(, "byteLength": 72})";
    accessors += std::string(i ? ", " : "") + R"({"bufferView": )" + std::to_string(2 * i) +
                 R"(, "componentType": 5126, "count": 6, "type": "VEC3", "min": [)" +
                 std::to_string(q.x0) + ", " + std::to_string(q.y) + ", " + std::to_string(q.z0) +
                 "], \"max\": [" + std::to_string(q.x1) + ", " + std::to_string(q.y) + ", " +
                 std::to_string(q.z1) + R"(]}, {"bufferView": )" + std::to_string(2 * i + 1) +
                 R"(, "componentType": 5126, "count": 6, "type": "VEC3"})";
    primitives += std::string(i ? ", " : "") + R"({"attributes": {"POSITION": )" +
                  std::to_string(2 * i) + R"(, "NORMAL": )" + std::to_string(2 * i + 1) + "}" +
                  (q.material >= 0 ? R"(, "material": )" + std::to_string(q.material) : "") + "}";
  }
  std::string nodes = R"({"mesh": 0})";
  if (!extraNodes.empty()) nodes += ", " + extraNodes;
  std::string sceneNodes = "0";
  // Every node after the mesh is a root of the scene: one per top-level object.
  int count = 1;
  for (std::size_t depth = 0, i = 0; i < extraNodes.size(); ++i) {
    if (extraNodes[i] == '{' && depth++ == 0) sceneNodes += ", " + std::to_string(count++);
    if (extraNodes[i] == '}') --depth;
  }
  return R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [)" + sceneNodes +
         R"(]}], "nodes": [)" + nodes + R"(], "meshes": [{"primitives": [)" + primitives +
         R"(]}], "buffers": [{"byteLength": )" + std::to_string(data.size() * 4) + R"(, "uri": ")" +
         dataUri(data.data(), data.size() * 4) + R"("}], "bufferViews": [)" + views +
         R"(], "accessors": [)" + accessors + "]" + (rest.empty() ? "" : ", " + rest) + "}";
}

prtlight::Image renderImage(const std::string& scene, const std::string& backend,
                            const std::string& size, const std::string& extra = "") {
  const std::string out = writeFile("asset_render.exr", "");
  const Result r = run("render " + scene + " --backend " + backend + " --size " + size + " " +
                       extra + " -o " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  return prtlight::io::loadImage(out);
}

glm::dvec3 pixel(const prtlight::Image& img, int x, int y) {
  const std::size_t i = 3 * (std::size_t(y) * img.width + x);
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

// A uniform sky of radiance 1 seen from straight above the quads: an unoccluded diffuse surface
// under it has E = pi and leaves L = albedo (E / pi) + emission, exactly, in every backend.
const std::string kUniformSkyFromAbove = R"(
  "camera": {"position": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, -1]},
  "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [1, 1, 1]}}])";

} // namespace

// baseColorFactor x (1 - metallicFactor) is the albedo, emissiveFactor x emissiveStrength the
// emission, and each primitive keeps its own material.
TEST(CliAssets, GltfMaterialsGiveTheirDiffuseAlbedoAndEmissionPerPrimitive) {
  const std::string gltf = writeFile(
      "materials.gltf", gltfWithQuads({{-1, 0, -1, 1, 0, 0}, {0, 1, -1, 1, 0, 1}}, "",
                                      R"("extensionsUsed": ["KHR_materials_emissive_strength"],
      "materials": [{"name": "half metal", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.4, 0.2, 1], "metallicFactor": 0.5}},
                    {"name": "glowing", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.6, 0.4, 1], "metallicFactor": 0},
                     "emissiveFactor": [0.1, 0.2, 0.3], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}}])"));
  const std::string scene = writeFile("materials.json", R"({"meshes": [{"gltf": ")" + gltf +
                                                            R"("}],)" + kUniformSkyFromAbove + "}");
  const glm::dvec3 left(0.4, 0.2, 0.1),
      right = glm::dvec3(0.2, 0.6, 0.4) + glm::dvec3(0.2, 0.4, 0.6);
  for (const std::string backend : {"cpu", "reference"}) {
    const prtlight::Image img =
        renderImage(scene, backend, "16x16", backend == "reference" ? "--spp 64" : "");
    for (int y : {6, 9}) {
      // Columns 5 and 10 see x = -0.39 and +0.47: the two quads.
      const glm::dvec3 l = pixel(img, 5, y), r = pixel(img, 10, y);
      for (int c = 0; c < 3; ++c) {
        // cpu: float shading; reference: the uniform sky's cosine-weighted estimate has no
        // variance, so float rounding is all that is left.
        EXPECT_NEAR(l[c], left[c], 2e-3 * left[c] + 1e-5) << backend << " left, channel " << c;
        EXPECT_NEAR(r[c], right[c], 2e-3 * right[c] + 1e-5) << backend << " right, channel " << c;
      }
    }
  }
  // A material named in the scene file overrides the file's: one albedo for both quads.
  const std::string overridden = writeFile(
      "materials_override.json", R"({"materials": [{"name": "grey", "albedo": [0.3, 0.3, 0.3]}],
      "meshes": [{"gltf": ")" + gltf +
                                     R"(", "material": "grey"}],)" + kUniformSkyFromAbove + "}");
  const prtlight::Image grey = renderImage(overridden, "cpu", "16x16");
  EXPECT_NEAR(pixel(grey, 5, 8).x, 0.3, 1e-3);
  EXPECT_NEAR(pixel(grey, 10, 8).y, 0.3, 1e-3);
}

// A KHR_lights_punctual point light of intensity I candela lights a floor point at distance d
// and angle theta with E = (I / 683) cos(theta) / d^2; the file's camera (straight down, up -Z) is
// the one used, since the scene file gives none.
TEST(CliAssets, GltfPointLightAndCameraMatchTheClosedForm) {
  // 6830 candela: a radiant intensity of 10 at 683 lm/W (docs/conventions.md).
  const double intensity = 6830.0 / 683.0, albedo = 0.5;
  const std::string gltf = writeFile(
      "point_light.gltf",
      gltfWithQuads(
          {{-2, 2, -2, 2, 0, 0}},
          R"({"translation": [0.5, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                      {"translation": [0, 3, 0], "rotation": [-0.7071067811865476, 0, 0, 0.7071067811865476], "camera": 0})",
          R"("extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 6830, "color": [1, 0.5, 0.25], "extras": {"radius": 0.02}}]}},
      "cameras": [{"type": "perspective", "perspective": {"yfov": 0.785398, "znear": 0.1, "zfar": 50}}],
      "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}}])"));
  const std::string scene =
      writeFile("point_light.json", R"({"meshes": [{"gltf": ")" + gltf + R"("}]})");
  const std::string errorImage = writeFile("point_light_error.exr", "");
  const prtlight::Image img =
      renderImage(scene, "reference", "9x9", "--spp 1024 --error-output " + errorImage);
  const prtlight::Image error = prtlight::io::loadImage(errorImage);
  // The centre pixel's ray meets the floor at the origin: d^2 = 1.25, cos(theta) = 1 / sqrt(1.25).
  const double e = intensity * (1.0 / std::sqrt(1.25)) / 1.25;
  const glm::dvec3 expected = albedo * e / kPi * glm::dvec3(1, 0.5, 0.25);
  const glm::dvec3 got = pixel(img, 4, 4), sigma = pixel(error, 4, 4);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], expected[c], 4.0 * sigma[c] + 1e-3 * expected[c])
        << "channel " << c << " (standard error " << sigma[c] << ")";
  EXPECT_LT(sigma.x, 0.005 * expected.x) << "too noisy to hold the 1 % target";
  // The scene file's own radius rule: without extras.radius, point_light_radius (default 0.05).
  std::string text = slurp(gltf);
  const std::string extras = R"(, "extras": {"radius": 0.02})";
  text.erase(text.find(extras), extras.size());
  const std::string noRadius = writeFile("point_light_default.gltf", text);
  const Result info =
      run("render " +
          writeFile("point_light_default.json", R"({"meshes": [{"gltf": ")" + noRadius +
                                                    R"(", "point_light_radius": 0.03}]})") +
          " --backend reference --spp 4 --size 9x9 -o " + writeFile("point_light_default.exr", ""));
  EXPECT_EQ(info.code, 0) << info.err;
  // "file_lights": false leaves the light out: the floor is black.
  const prtlight::Image dark =
      renderImage(writeFile("point_light_off.json",
                            R"({"meshes": [{"gltf": ")" + gltf + R"(", "file_lights": false}]})"),
                  "reference", "9x9", "--spp 4");
  EXPECT_EQ(pixel(dark, 4, 4), glm::dvec3(0.0));
}

// A directional light of E lux, shining down its node's -Z: the floor leaves albedo (E / 683) / pi.
TEST(CliAssets, GltfDirectionalLightMatchesItsIlluminance) {
  const std::string gltf = writeFile(
      "sun.gltf",
      gltfWithQuads(
          {{-2, 2, -2, 2, 0, 0}},
          R"({"rotation": [-0.7071067811865476, 0, 0, 0.7071067811865476], "extensions": {"KHR_lights_punctual": {"light": 0}}})",
          R"("extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 2049, "color": [1, 0.8, 0.6]}]}},
      "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}}])"));
  const std::string scene = writeFile(
      "sun.json",
      R"({"meshes": [{"gltf": ")" + gltf +
          R"("}], "camera": {"position": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, -1]}})");
  const prtlight::Image img = renderImage(scene, "reference", "9x9", "--spp 16");
  const glm::dvec3 expected = 0.5 * (2049.0 / 683.0) / kPi * glm::dvec3(1, 0.8, 0.6);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixel(img, 4, 4)[c], expected[c], 1e-3 * expected[c]);
}

// OBJ: the .mtl's Kd is the albedo and Ke the emission, per face.
TEST(CliAssets, ObjMtlMaterialsColourTheirFaces) {
  const std::string mtlName = std::to_string(getpid()) + "-two.mtl";
  writeFile("two.mtl", "newmtl red\nKd 0.7 0.1 0.1\nnewmtl lamp\nKd 0.1 0.5 0.1\nKe 0.2 0.3 0.4\n");
  const std::string obj =
      writeFile("two.obj", "mtllib " + mtlName +
                               "\nv -1 0 -1\nv -1 0 1\nv 0 0 1\nv 0 0 -1\nv 1 0 1\nv 1 0 -1\n"
                               "usemtl red\nf 1 2 3\nf 1 3 4\nusemtl lamp\nf 4 3 5\nf 4 5 6\n");
  const std::string scene =
      writeFile("two_obj.json", R"({"meshes": [{"obj": ")" + obj + R"(", "faces": "keep"}],)" +
                                    kUniformSkyFromAbove + "}");
  const prtlight::Image img = renderImage(scene, "cpu", "16x16");
  const glm::dvec3 red(0.7, 0.1, 0.1), lamp = glm::dvec3(0.1, 0.5, 0.1) + glm::dvec3(0.2, 0.3, 0.4);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(pixel(img, 5, 8)[c], red[c], 2e-3 * red[c]) << c;
    EXPECT_NEAR(pixel(img, 10, 8)[c], lamp[c], 2e-3 * lamp[c]) << c;
  }
}

// What a file has and prtlight does not read is named once, on stderr; what cannot be drawn
// right is an error.
TEST(CliAssets, UnreadFeaturesAreNamedAndUnsupportedOnesRefused) {
  const std::string gltf = writeFile(
      "unread.gltf",
      gltfWithQuads(
          {{-1, 1, -1, 1, 0, 0}},
          R"({"translation": [0, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}})",
          R"("extensionsUsed": ["KHR_lights_punctual", "KHR_materials_clearcoat", "EXT_meshopt_compression"],
      "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 1, "range": 5}]}},
      "materials": [{"name": "coated", "alphaMode": "BLEND", "pbrMetallicRoughness": {"metallicFactor": 0},
                     "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}}])"));
  const Result r = renderMeshFile("gltf", gltf);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const std::string what :
       {"alphaMode BLEND's partial cover (drawn and baked as MASK at 0.5)",
        "KHR_materials_clearcoat", "extension EXT_meshopt_compression", "range 5"}) {
    const auto at = r.err.find(what);
    EXPECT_NE(at, std::string::npos) << what << "\n" << r.err;
    EXPECT_EQ(r.err.find(what, at + 1), std::string::npos) << what << " named twice\n" << r.err;
  }
  const std::string spot = writeFile(
      "spot.gltf", gltfWithQuads({{-1, 1, -1, 1, 0, -1}},
                                 R"({"extensions": {"KHR_lights_punctual": {"light": 0}}})",
                                 R"("extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot", "spot": {"outerConeAngle": 0.5}}]}})"));
  const Result sp = renderMeshFile("gltf", spot);
  EXPECT_EQ(sp.code, 1);
  EXPECT_NE(sp.err.find("spot lights are not supported"), std::string::npos) << sp.err;
  const std::string draco = writeFile(
      "draco.gltf",
      gltfWithQuads(
          {{-1, 1, -1, 1, 0, -1}}, "",
          R"("extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"])"));
  const Result d = renderMeshFile("gltf", draco);
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.err.find("requires the extension KHR_draco_mesh_compression"), std::string::npos)
      << d.err;
}

namespace {

// The JSON chunk of a GLB (glTF 2.0 binary: a 12-byte header, then the chunk's length and type),
// read here so that the expected values come from the file itself, not from the loader.
nlohmann::json glbJson(const std::string& path) {
  const std::string bytes = slurp(path);
  std::uint32_t length = 0, type = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  std::memcpy(&type, bytes.data() + 16, 4);
  EXPECT_EQ(type, 0x4E4F534Au) << "the first chunk of a GLB is JSON";
  return nlohmann::json::parse(bytes.substr(20, length));
}

} // namespace

// tests/assets/two_cubes.glb, made by Blender 3.4 (scripts/assets/make_two_cubes.py): a grey
// floor, a red and a green cube, a 100 W point lamp and a camera, as a new user would export
// them. Their colours, the lamp and the camera all reach the picture.
TEST(CliAssets, ABlenderExportKeepsItsMaterialsLampAndCamera) {
  const std::string glb = std::string(PRTLIGHT_TEST_ASSETS) + "/two_cubes.glb";
  const nlohmann::json file = glbJson(glb);
  auto albedoOf = [&](const std::string& name) {
    for (const auto& m : file["materials"])
      if (m["name"] == name) {
        const auto& pbr = m["pbrMetallicRoughness"];
        const double metallic = pbr.value("metallicFactor", 1.0);
        return glm::dvec3(pbr["baseColorFactor"][0], pbr["baseColorFactor"][1],
                          pbr["baseColorFactor"][2]) *
               (1.0 - metallic);
      }
    ADD_FAILURE() << "no material " << name;
    return glm::dvec3(0.0);
  };
  // The cubes' top faces (y = 1) under a uniform sky of radiance 1, seen from straight above:
  // nothing is above them, so they leave their albedo in every backend.
  const std::string sky = writeFile("two_cubes_sky.json", R"({"meshes": [{"gltf": ")" + glb +
                                                              R"(", "file_lights": false}],
      "camera": {"position": [0, 6, 0], "target": [0, 0, 0], "up": [0, 0, -1]},
      "environment": [{"hemisphere": {"sky": [1, 1, 1], "ground": [1, 1, 1]}}]})");
  // 33 x 33 at 45 degrees from y = 6: the top faces at y = 1 span 0.5 / (5 tan 22.5 deg) of the
  // half-width, so x = -0.8 and +0.8 fall on columns 16 -+ 6.4.
  for (const std::string backend : {"cpu", "reference"}) {
    const prtlight::Image img =
        renderImage(sky, backend, "33x33", backend == "reference" ? "--spp 16 --bounces 1" : "");
    const glm::dvec3 red = pixel(img, 10, 16), green = pixel(img, 22, 16);
    const glm::dvec3 wantRed = albedoOf("Red"), wantGreen = albedoOf("Green");
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(red[c], wantRed[c], 2e-3 * wantRed[c] + 1e-4) << backend << " red cube, " << c;
      EXPECT_NEAR(green[c], wantGreen[c], 2e-3 * wantGreen[c] + 1e-4)
          << backend << " green cube, " << c;
    }
  }
  // The lamp: its node's position and its candela from the file; on the floor at (0, 0, 1.5),
  // between the cubes and clear of them, E = (I / 683) cos(theta) / d^2 (direct light only).
  double candela = 0.0;
  glm::dvec3 lamp(0.0);
  for (const auto& n : file["nodes"])
    if (n.contains("extensions")) {
      lamp = glm::dvec3(n["translation"][0], n["translation"][1], n["translation"][2]);
      candela = file["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"];
    }
  ASSERT_GT(candela, 0.0);
  const glm::dvec3 floorPoint(0, 0, 1.5), toLamp = lamp - floorPoint;
  const double d2 = glm::dot(toLamp, toLamp), cosTheta = toLamp.y / std::sqrt(d2);
  const double floorAlbedo = albedoOf("Floor").x;
  const double expected = floorAlbedo * (candela / 683.0) * cosTheta / d2 / kPi;
  const std::string lit = writeFile("two_cubes_lamp.json", R"({"meshes": [{"gltf": ")" + glb +
                                                               R"(", "point_light_radius": 0.1}],
      "camera": {"position": [0, 5, 1.5], "target": [0, 0, 1.5], "up": [0, 0, -1]}})");
  const std::string errorImage = writeFile("two_cubes_error.exr", "");
  const prtlight::Image img =
      renderImage(lit, "reference", "9x9", "--spp 1024 --bounces 1 --error-output " + errorImage);
  const double got = pixel(img, 4, 4).x, sigma = pixel(prtlight::io::loadImage(errorImage), 4, 4).x;
  EXPECT_NEAR(got, expected, 4.0 * sigma + 1e-3 * expected) << "standard error " << sigma;
  EXPECT_LT(sigma, 0.005 * expected);
  // As the user ran it: only the GLB. The file's camera frames the cubes and the lamp lights
  // them: nothing is dropped, and the picture is not black.
  const std::string asIs =
      writeFile("two_cubes_as_is.json", R"({"meshes": [{"gltf": ")" + glb + R"("}]})");
  const std::string out = writeFile("two_cubes_as_is.exr", "");
  const Result r = run("render " + asIs + " --backend cpu --size 64x36 -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const prtlight::Image view = prtlight::io::loadImage(out);
  double redSum = 0, greenSum = 0;
  for (std::size_t i = 0; i < view.rgb.size(); i += 3) {
    redSum += view.rgb[i] > 2 * view.rgb[i + 1] ? 1 : 0;
    greenSum += view.rgb[i + 1] > 2 * view.rgb[i] ? 1 : 0;
  }
  EXPECT_GT(redSum, 20) << "no red pixels: the red cube lost its material or is out of view";
  EXPECT_GT(greenSum, 20) << "no green pixels";
}

// The 16-light cap is the GPU blocks' (gpu/blocks.hpp), not the scene's: 40 lights bake into the
// probes and path-trace, and only the rasterisers refuse them. At a probe in free space the
// radiance's DC coefficient is the closed form sum_i L_i Omega_i y_00, Omega_i = 2 pi (1 - cos
// tau_i), sin tau_i = r / d_i. A volume records its per-pixel lights in a 32-bit mask, so a bake
// that would draw the 33rd light per pixel is refused by name.
TEST(CliLights, FortyLightsBakeAndPathTraceAndOnlyTheRasterisersRefuseThem) {
  std::string lights;
  double dc = 0.0;
  const double kPi = 3.14159265358979323846;
  for (int i = 0; i < 40; ++i) {
    const double a = 2.0 * kPi * i / 40.0, d = 1.0 + 0.02 * i, radius = 0.05,
                 radiance = 1.0 + 0.1 * i;
    const double x = d * std::cos(a), y = 0.3 * std::sin(3.0 * a), z = d * std::sin(a);
    const double dist = std::sqrt(x * x + y * y + z * z);
    const double cosTau = std::sqrt(1.0 - radius * radius / (dist * dist));
    dc += radiance * 2.0 * kPi * (1.0 - cosTau) / std::sqrt(4.0 * kPi);
    lights += std::string(i ? ", " : "") + R"({"position": [)" + std::to_string(x) + ", " +
              std::to_string(y) + ", " + std::to_string(z) + R"(], "radius": 0.05, "radiance": [)" +
              std::to_string(radiance) + ", " + std::to_string(radiance) + ", " +
              std::to_string(radiance) + "]}";
  }
  // A small sphere far below, so that the scene has a mesh; it hides none of the lights.
  const std::string scene = writeFile("forty.json", R"({"meshes": [{"sphere": {"radius": 0.1},
      "translate": [0, -50, 0]}], "spherical_lights": [)" +
                                                        lights + R"(],
    "camera": {"position": [0, 0, 0.5], "target": [0, 0, -1]},
    "volume": {"min": [0, 0, 0], "max": [0, 0, 0], "dims": [1, 1, 1]}})");
  const std::string volume = writeFile("forty.vol", "");
  const Result b = run("bake " + scene + " --face 16 -o " + volume);
  ASSERT_EQ(b.code, 0) << b.err;
  const double got =
      nlohmann::json::parse(run("probe " + volume + " --at 0,0,0").out)["coeffs"][0][0]
          .get<double>();
  EXPECT_NEAR(got, dc, 0.02 * dc);
  const Result ref = run("render " + scene + " --backend reference --size 8x8 --spp 1 -o " +
                         writeFile("forty_ref.exr", ""));
  EXPECT_EQ(ref.code, 0) << ref.err;
  const Result cpu =
      run("render " + scene + " --backend cpu --size 8x8 -o " + writeFile("forty_cpu.exr", ""));
  EXPECT_EQ(cpu.code, 1);
  EXPECT_NE(cpu.err.find("40 spherical lights; the maximum is 16"), std::string::npos) << cpu.err;
  const Result perPixel = run("bake " + scene + " --content sky-indirect --face 16 -o " +
                              writeFile("forty_split.vol", ""));
  EXPECT_EQ(perPixel.code, 1);
  EXPECT_NE(perPixel.err.find("spherical light 32 would be drawn per pixel"), std::string::npos)
      << perPixel.err;
}
