#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/sh.hpp>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {
using prtlight::testing::scratch;

// three.js SphericalHarmonics3.getBasisAt, written out from its published constants.
double threeJsBasis(int i, const glm::dvec3& d) {
  const double x = d.x, y = d.y, z = d.z;
  const double b[9] = {0.282095,
                       0.488603 * y,
                       0.488603 * z,
                       0.488603 * x,
                       1.092548 * x * y,
                       1.092548 * y * z,
                       0.315392 * (3 * z * z - 1),
                       1.092548 * x * z,
                       0.546274 * (x * x - y * y)};
  return b[i];
}
} // namespace

TEST(Interop, NoCondonShortleyMatchesThreeJsBasis) {
  const ShRgb l = discLight(3, glm::dvec3(0.3, 0.9, -0.2), 0.5, glm::dvec3(1, 2, 3));
  const ShRgb three = toConvention(l, ShConvention::NoCondonShortley);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 20; ++k) {
    const glm::dvec3 d = test::randomUnit(rng);
    double s = 0;
    for (int i = 0; i < 9; ++i) s += three.coeffs[i].y * threeJsBasis(i, d);
    PRTLIGHT_EXPECT_NEAR_BOUND(
        s, evalSh(l, d).y, 2e-5,
        "three.js's constants carry 6 significant digits"); // three.js constants carry 6 digits
    PRTLIGHT_EXPECT_NEAR_BOUND(
        evalSh(three, d).y, evalSh(l, d).y, 1e-12,
        prtlight::test::bounds::kDoubleRounding); // sets carry their convention
  }
  const ShRgb back = toConvention(three, ShConvention::CondonShortley);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back.coeffs[i], l.coeffs[i]);
}

TEST(Interop, ThreeJsLightProbeJsonAndFlatArrays) {
  const ShRgb l = directionalLight(5, glm::dvec3(0, 1, 0), glm::dvec3(1, 2, 3));
  const auto j = nlohmann::json::parse(io::toThreeJsLightProbe(l));
  EXPECT_EQ(j["type"], "LightProbe");
  ASSERT_EQ(j["sh"].size(), 27u);
  // y_1^-1 without CS is +0.488603 y: positive for a light at +Y.
  PRTLIGHT_EXPECT_NEAR(j["sh"][3].get<double>(), 0.488603, 1e-6);
  PRTLIGHT_EXPECT_NEAR(j["sh"][4].get<double>(), 2 * 0.488603, 1e-6); // green
  const auto flat = toFlatArray(l, FlatLayout::Planar);
  ASSERT_EQ(flat.size(), 75u);
  EXPECT_FLOAT_EQ(flat[25 + 1], float(l.coeffs[1].y));
  const ShRgb back =
      fromFlatArray(toFlatArray(l, FlatLayout::Interleaved), 5, FlatLayout::Interleaved);
  for (int i = 0; i < 25; ++i)
    PRTLIGHT_EXPECT_NEAR_BOUND(back.coeffs[i].z, l.coeffs[i].z,
                               1e-6 * std::abs(l.coeffs[i].z) + 1e-30,
                               prtlight::test::bounds::kFloatRounding);
  EXPECT_THROW(fromFlatArray(flat, 4, FlatLayout::Planar), Error);
}

TEST(CoeffsJson, RoundTripsBitExactly) {
  ShRgb l = sphereLight(6, glm::dvec3(1, 2, 3), 0.5, glm::dvec3(0), glm::dvec3(0.1, 1e-30, 3e8));
  l.convention = ShConvention::NoCondonShortley;
  const ShRgb back = io::coeffsFromJson(io::coeffsToJson(l));
  EXPECT_EQ(back.order, 6);
  EXPECT_EQ(back.convention, ShConvention::NoCondonShortley);
  for (int i = 0; i < 36; ++i) EXPECT_EQ(back.coeffs[i], l.coeffs[i]);
}

TEST(CoeffsJson, RejectsMalformedInputWithReasons) {
  const char* bad[] = {"",
                       "{",
                       "[]",
                       "{\"order\": 2}",
                       "{\"order\": 0, \"coeffs\": []}",
                       "{\"order\": 2, \"coeffs\": [[1,2,3]]}",
                       "{\"order\": 1, \"coeffs\": [[1,2]]}",
                       "{\"order\": 1, \"coeffs\": [[1,\"a\",2]]}",
                       "{\"order\": 1, \"convention\": \"x\", \"coeffs\": [[1,2,3]]}",
                       "{\"order\": 1.5, \"coeffs\": [[1,2,3]]}",
                       "{\"order\": 1, \"coeffs\": [[1e999,2,3]]}"};
  for (const char* text : bad) EXPECT_THROW(io::coeffsFromJson(text), Error) << text;
  EXPECT_THROW(io::loadCoeffs("/nonexistent/file.json"), Error);
}

TEST(ImageIo, ExrRoundTripAndAtomicWrite) {
  Image img(7, 3);
  for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(i) * 0.25f - 1.0f;
  const fs::path p = scratch("roundtrip.exr");
  io::saveImage(p.string(), img);
  const Image back = io::loadImage(p.string());
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.rgb, img.rgb);
  for (const auto& e : fs::directory_iterator(p.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos)
        << "temporary left behind";
  EXPECT_THROW(io::saveImage(scratch("x.bmpx").string(), img), Error);
  EXPECT_THROW(io::saveImage("/nonexistent-dir/x.exr", img), Error);
}

TEST(ImageIo, MissingEmptyAndCorruptFilesGiveErrors) {
  EXPECT_THROW(io::loadImage("/nonexistent/map.exr"), Error);
  const fs::path empty = scratch("empty.exr");
  std::ofstream(empty).close();
  EXPECT_THROW(io::loadImage(empty.string()), Error);
  // A real EXR cut in half.
  Image img(64, 32);
  const fs::path good = scratch("good.exr"), cut = scratch("cut.exr");
  io::saveImage(good.string(), img);
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(io::loadImage(cut.string()), Error);
  const fs::path junk = scratch("junk.hdr");
  std::ofstream(junk) << "#?RADIANCE\nthis is not a valid header\n";
  EXPECT_THROW(io::loadImage(junk.string()), Error);
  EXPECT_THROW(io::loadEnvMap(scratch("good.exr").string() + ",a,b"), Error); // 3 faces
}

TEST(ImageIo, EnvMapLayoutDetection) {
  const CubeMap cube =
      cubeMapFromFunction(8, [](const glm::dvec3& d) { return d + glm::dvec3(2); });
  const fs::path h = scratch("hcross.exr"), v = scratch("vcross.exr"), ll = scratch("ll.exr");
  io::saveImage(h.string(), io::crossFromCube(cube, io::EnvLayout::HorizontalCross));
  io::saveImage(v.string(), io::crossFromCube(cube, io::EnvLayout::VerticalCross));
  io::saveImage(ll.string(), Image(16, 8));
  EXPECT_EQ(io::loadEnvMap(h.string()).layout, io::EnvLayout::HorizontalCross);
  EXPECT_EQ(io::loadEnvMap(v.string()).layout, io::EnvLayout::VerticalCross);
  EXPECT_EQ(io::loadEnvMap(ll.string()).layout, io::EnvLayout::LatLong);
  std::string six;
  for (int f = 0; f < 6; ++f) {
    const fs::path p = scratch("face" + std::to_string(f) + ".exr");
    io::saveImage(p.string(), cube.faces[f]);
    six += (f ? "," : "") + p.string();
  }
  const io::EnvMap faces = io::loadEnvMap(six);
  EXPECT_EQ(faces.layout, io::EnvLayout::Faces);
  EXPECT_EQ(faces.cube.faces[3].rgb, cube.faces[3].rgb);
  io::saveImage(scratch("odd.exr").string(), Image(10, 7));
  EXPECT_THROW(io::loadEnvMap(scratch("odd.exr").string()), Error);
}

// Streaming projection reads the file in bands of scanlines; every band size gives the bits of the
// in-memory projection, and a NaN texel is counted as it is by projectLatLong.
TEST(ImageIo, StreamedLatLongProjectionHasTheInMemoryBits) {
  const std::string map = "/usr/share/blender/datafiles/studiolights/world/forest.exr";
  const Image img = io::loadImage(map);
  for (int order : {3, 6}) {
    const ShRgb whole = projectLatLong(img, order);
    for (std::size_t band :
         {std::size_t(1), std::size_t(img.width) * 12 * 17, std::size_t(1) << 30}) {
      const ShRgb streamed = io::projectLatLongFile(map, order, {}, band);
      for (int i = 0; i < coeffCount(order); ++i)
        ASSERT_EQ(whole.coeffs[i], streamed.coeffs[i]) << "order " << order << " band " << band;
    }
  }
  Image bad(64, 32);
  std::fill(bad.rgb.begin(), bad.rgb.end(), 0.5f);
  bad.rgb[3 * (20 * 64 + 5) + 1] = std::numeric_limits<float>::quiet_NaN();
  bad.rgb[3 * (3 * 64 + 9)] = std::numeric_limits<float>::infinity();
  const fs::path path = scratch("nan.exr");
  io::saveImage(path.string(), bad);
  try {
    io::projectLatLongFile(path.string(), 3, {}, 1);
    FAIL() << "NaN map projected";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 non-finite"), std::string::npos) << e.what();
  }
  ProjectOptions skip;
  skip.skipNonFinite = true;
  EXPECT_TRUE(std::isfinite(io::projectLatLongFile(path.string(), 3, skip, 1).coeffs[0].x));
  fs::remove(path);
  EXPECT_THROW(io::projectLatLongFile("/usr/share/glmark2/models/bunny.obj", 3), Error);
}

TEST(ImageIo, LatLongStreamRejectsBandsOutOfOrder) {
  LatLongStream s(16, 8 * 3, 3);
  std::vector<float> rows(16 * 8 * 3, 1.0f);
  s.addRows(0, 8, rows.data());
  EXPECT_THROW(s.addRows(16, 8, rows.data()), Error); // skips rows 8..15
  EXPECT_THROW(s.addRows(8, 5, rows.data()), Error);  // not a multiple of 8, not the last band
  EXPECT_THROW(s.finish(), Error);                    // rows missing
  EXPECT_THROW(LatLongStream(0, 8, 3), Error);
}
