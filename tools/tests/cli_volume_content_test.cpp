// What a volume holds (issue 32, first part), as `prtlight render --volume` uses it: the renderer
// adds exactly the light the bake left out, so nothing is counted twice or lost. cpu_ref shades
// linearly in its light, so the picture of a partial volume is the picture of the volume alone
// plus the picture of the light it lacks.
#include <prtlight/io/image_io.hpp>

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using namespace prtlight::cli_test;
using nlohmann::json;

namespace {

// A sphere on a floor inside a box room with a sun disc and a sky; the light in `lights`.
std::string roomScene(const std::string& name, const std::string& lights,
                      const std::string& environment) {
  return writeFile(name,
                   R"({"meshes": [{"sphere": {"center": [0, 0.5, 0], "radius": 0.4}},
      {"obj": ")" +
                       writeFile("content_room.obj",
                                 "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nf 1 4 3\nf 1 3 2\n") +
                       R"("}],
    "camera": {"position": [0, 1.5, 3], "target": [0, 0.4, 0]},
    "spherical_lights": [)" +
                       lights + R"(],
    "environment": [)" +
                       environment + R"(],
    "volume": {"min": [-1.5, 0.1, -1.5], "max": [1.5, 1.5, 1.5], "dims": [4, 3, 4]}})");
}

const std::string kLamp =
    R"({"position": [0.8, 1.2, 0.5], "radius": 0.1, "radiance": [30, 25, 20]})";
const std::string kSky = R"({"hemisphere": {"sky": [0.4, 0.5, 0.7], "ground": [0.1, 0.1, 0.1]}})";
const std::string kSun =
    R"({"disc": {"dir": [0.3, 1, 0.2], "half_angle": 0.05, "color": [300, 280, 250]}})";

prtlight::Image render(const std::string& scene, const std::string& volume) {
  const std::string out = writeFile("content_render.exr", "");
  const Result r = run("render " + scene + " --backend cpu --size 40x30" +
                       (volume.empty() ? "" : " --volume " + volume) + " -o " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  return prtlight::io::loadImage(out);
}

// max |a - (b + c)| over the picture, relative to a's largest value.
double worstOfSum(const prtlight::Image& a, const prtlight::Image& b, const prtlight::Image& c) {
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    worst = std::max(worst, double(std::abs(a.rgb[i] - (b.rgb[i] + c.rgb[i]))));
    largest = std::max(largest, double(std::abs(a.rgb[i])));
  }
  return worst / largest;
}

double largestOf(const prtlight::Image& img) {
  double m = 0;
  for (float v : img.rgb) m = std::max(m, double(v));
  return m;
}

std::string bake(const std::string& scene, const std::string& content, const std::string& name) {
  const std::string vol = writeFile(name, "");
  const Result r =
      run("bake " + scene + " --face 8 --bounces 1 --content " + content + " -o " + vol);
  EXPECT_EQ(r.code, 0) << r.err;
  return vol;
}

} // namespace

TEST(CliVolumeContent, RenderAddsExactlyWhatTheVolumeLacks) {
  const std::string full = roomScene("content_full.json", kLamp, kSky + ", " + kSun);
  const std::string noLamp = roomScene("content_no_lamp.json", "", kSky + ", " + kSun);
  const std::string lampOnly = roomScene("content_lamp_only.json", kLamp, "");
  const std::string sunOnly = roomScene("content_sun_only.json", "", kSun);
  const std::string skyAndLamp = roomScene("content_sky_lamp.json", kLamp, kSky + ", " + kSun);

  // sky-indirect: the lamp and the sun are drawn per pixel; the rest comes from the volume.
  const std::string si = bake(full, "sky-indirect", "content_si.vol");
  const json info = json::parse(run("info " + si).out);
  EXPECT_EQ(info["bake"]["content"], "sky-indirect");
  EXPECT_EQ(info["bake"]["per_pixel_lights"], json::array({0}));
  const prtlight::Image withAll = render(full, si);
  const prtlight::Image volumeAndSun = render(noLamp, si); // the lamp's index is gone
  const prtlight::Image lamp = render(lampOnly, "");
  EXPECT_GT(largestOf(lamp), 0.05 * largestOf(withAll)) << "the lamp adds nothing: vacuous";
  EXPECT_LT(worstOfSum(withAll, volumeAndSun, lamp), 1e-5);
  // The sun: the same volume under a scene whose sky has no disc adds nothing of it.
  const std::string skyOnly = roomScene("content_sky_only.json", "", kSky);
  const prtlight::Image volumeAlone = render(skyOnly, si), sun = render(sunOnly, "");
  EXPECT_GT(largestOf(sun), 0.05 * largestOf(withAll)) << "the sun adds nothing: vacuous";
  EXPECT_LT(worstOfSum(volumeAndSun, volumeAlone, sun), 1e-5);

  // indirect: the whole sky and the lamp per pixel.
  const std::string ind = bake(full, "indirect", "content_ind.vol");
  const prtlight::Image indirectAll = render(skyAndLamp, ind);
  const prtlight::Image indirectNoLamp = render(noLamp, ind);
  EXPECT_LT(worstOfSum(indirectAll, indirectNoLamp, lamp), 1e-5);

  // everything: nothing is added; the same picture whatever the scene's lights.
  const std::string all = bake(full, "everything", "content_all.vol");
  const prtlight::Image allWithLamp = render(full, all), allNoLamp = render(noLamp, all);
  const prtlight::Image black(allWithLamp.width, allWithLamp.height);
  EXPECT_LT(worstOfSum(allWithLamp, allNoLamp, black), 1e-6);

  // A light marked "drawn": "per-pixel" is drawn per pixel from an everything volume.
  const std::string markedLamp =
      R"({"position": [0.8, 1.2, 0.5], "radius": 0.1, "radiance": [30, 25, 20], "drawn": "per-pixel"})";
  const std::string marked = roomScene("content_marked.json", markedLamp, kSky + ", " + kSun);
  const std::string markedVol = bake(marked, "everything", "content_marked.vol");
  EXPECT_EQ(json::parse(run("info " + markedVol).out)["bake"]["per_pixel_lights"],
            json::array({0}));
  const prtlight::Image markedAll = render(marked, markedVol),
                        markedNoLamp = render(noLamp, markedVol);
  EXPECT_LT(worstOfSum(markedAll, markedNoLamp, lamp), 1e-5);

  // Transfer bakes take a content too, and the relit volume's record carries it.
  const std::string transfer = writeFile("content_t.vol", "");
  ASSERT_EQ(
      run("bake " + full + " --face 8 --transfer 2 --content sky-indirect -o " + transfer).code, 0);
  const std::string sky =
      writeFile("content_sky.json", run("light disc --dir 0,1,0 --half-angle 1 --order 2").out);
  const std::string relit = writeFile("content_relit.vol", "");
  ASSERT_EQ(run("relight " + transfer + " --sky " + sky + " -o " + relit).code, 0);
  EXPECT_EQ(json::parse(run("info " + relit).out)["bake"]["content"], "sky-indirect");
  expectCleanFailure("bake " + full + " --face 8 --content direct -o " +
                     writeFile("content_x.vol", ""));
}
