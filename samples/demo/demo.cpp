// The README's main job (scripts/main-job.sh): the seed's "Varying Lighting" figure on the
// Stanford bunny. A room with a skylight open to a blender-data HDR sky, the bunny on the floor and
// two small spherical lights beside it. The radiance volume of the room is baked (Embree, one
// bounce, gradients from extra captures), then the bunny is drawn by the GL renderer (default
// backend: EGL or OSMesa) lit only by probe samples looked up in the volume: one sample at the
// bunny's centre, then eight at its bounding-box corners, each without and with gradients
// (Annen04). The ground truth is cpu_ref's G-buffer shaded per pixel by dense ray casting. Writes
// out/*.png, out/*.exr and out/demo.json and out/demo_errors.csv, and prints timings and each
// image's error against the ground truth.
#include "core/internal/parallel_for.hpp"
#include <prtlight/bake/bake.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/volume/volume.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <imgui.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

using namespace prtlight;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// One quad as two counter-clockwise triangles (front face towards the normal a x b).
void addQuad(Mesh& m, const glm::vec3& corner, const glm::vec3& a, const glm::vec3& b) {
  const auto base = std::uint32_t(m.positions.size());
  const glm::vec3 n = glm::normalize(glm::cross(a, b));
  for (const glm::vec3& p : {corner, corner + a, corner + a + b, corner + b}) {
    m.positions.push_back(p);
    m.normals.push_back(n);
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

// A 4 x 2.5 x 4 room, faces towards the inside, with a 1.6 x 1.6 skylight in the ceiling.
Mesh room() {
  Mesh m;
  const float s = 2.0f, h = 2.5f, w = 0.8f;
  addQuad(m, {-s, 0, -s}, {0, 0, 2 * s}, {2 * s, 0, 0}); // floor, normal +y
  addQuad(m, {-s, 0, -s}, {2 * s, 0, 0}, {0, h, 0});     // z = -s wall, normal +z
  addQuad(m, {s, 0, s}, {-2 * s, 0, 0}, {0, h, 0});      // z = +s wall, normal -z
  addQuad(m, {-s, 0, s}, {0, 0, -2 * s}, {0, h, 0});     // x = -s wall, normal +x
  addQuad(m, {s, 0, -s}, {0, 0, 2 * s}, {0, h, 0});      // x = +s wall, normal -x
  // Ceiling (normal -y) around the opening |x|, |z| < w.
  addQuad(m, {-s, h, -s}, {2 * s, 0, 0}, {0, 0, s - w});
  addQuad(m, {-s, h, w}, {2 * s, 0, 0}, {0, 0, s - w});
  addQuad(m, {-s, h, -w}, {s - w, 0, 0}, {0, 0, 2 * w});
  addQuad(m, {w, h, -w}, {s - w, 0, 0}, {0, 0, 2 * w});
  m.material = 1;
  return m;
}

// The bunny scaled to `height`, standing on the floor at the origin.
Mesh bunny(float height) {
  Mesh m = io::loadObj("/usr/share/glmark2/models/bunny.obj");
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float scale = height / (hi.y - lo.y);
  const glm::vec3 base((lo.x + hi.x) / 2, lo.y, (lo.z + hi.z) / 2);
  for (auto& p : m.positions) p = (p - base) * scale;
  m.material = 0;
  return m;
}

// Luminance-weighted relative RMS over the pixels the bunny covers.
double relativeRms(const Image& a, const Image& truth, const std::vector<int>& material) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < material.size(); ++i) {
    if (material[i] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgb[3 * i + c]) - truth.rgb[3 * i + c];
      num += d * d;
      den += double(truth.rgb[3 * i + c]) * truth.rgb[3 * i + c];
    }
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

Image scaled(const Image& img, float k) {
  Image out = img;
  for (float& v : out.rgb) v *= k;
  return out;
}

// Captions inside the figure's panels, in Dear ImGui's built-in font (ProggyClean, rasterised on
// the CPU by its font atlas): no GL, no font file, nothing beyond a dependency the viewer uses.
class Captions {
public:
  Captions() : context_(ImGui::CreateContext()) {
    font_ = ImGui::GetIO().Fonts->AddFontDefault();
    ImGui::GetIO().Fonts->GetTexDataAsAlpha8(&atlas_, &atlasWidth_, &atlasHeight_);
  }
  ~Captions() { ImGui::DestroyContext(context_); }
  Captions(const Captions&) = delete;
  Captions& operator=(const Captions&) = delete;

  // White text on a darkened band across the panel's top, as large as fits (1 to 3 image pixels
  // per font pixel).
  void draw(Image& img, const std::string& text) const {
    float width = 0.0f;
    for (char ch : text)
      if (const ImFontGlyph* g = font_->FindGlyph(ImWchar((unsigned char)ch))) width += g->AdvanceX;
    const int scale = std::clamp(int((img.width - 8) / std::max(width, 1.0f)), 1, 3);
    const int band = int(font_->FontSize * scale) + 2 * scale;
    for (int y = 0; y < std::min(band, img.height); ++y)
      for (int x = 0; x < img.width; ++x)
        for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] *= 0.25f;
    float pen = float(2 * scale);
    for (char ch : text) {
      const ImFontGlyph* g = font_->FindGlyph(ImWchar((unsigned char)ch));
      if (!g) continue;
      const int u0 = int(g->U0 * atlasWidth_), v0 = int(g->V0 * atlasHeight_);
      const int gw = int(g->X1 - g->X0), gh = int(g->Y1 - g->Y0);
      for (int j = 0; j < gh * scale; ++j)
        for (int i = 0; i < gw * scale; ++i) {
          const int x = int(pen + g->X0 * scale) + i, y = scale + int(g->Y0 * scale) + j;
          if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
          const float a = atlas_[(v0 + j / scale) * atlasWidth_ + u0 + i / scale] / 255.0f;
          for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] += a * (1.0f - img.pixel(x, y)[c]);
        }
      pen += g->AdvanceX * scale;
    }
  }

private:
  ImGuiContext* context_;
  ImFont* font_ = nullptr;
  unsigned char* atlas_ = nullptr;
  int atlasWidth_ = 0, atlasHeight_ = 0;
};

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
}

// Panels side by side with a 4-pixel gap, for docs/.
Image strip(const std::vector<Image>& panels) {
  const int gap = 4, w = panels[0].width, h = panels[0].height;
  Image out(int(panels.size()) * (w + gap) - gap, h);
  std::fill(out.rgb.begin(), out.rgb.end(), 1.0f);
  for (std::size_t k = 0; k < panels.size(); ++k)
    for (int y = 0; y < h; ++y)
      std::copy(panels[k].pixel(0, y), panels[k].pixel(0, y) + 3 * w,
                out.pixel(int(k) * (w + gap), y));
  return out;
}

ProbeSampleSource sampleAt(const RadianceVolume& v, const glm::vec3& p, bool withGradient) {
  const std::size_t n = v.coeffsPerProbe();
  ProbeSampleSource s;
  s.position = p;
  s.radiance = lookup(v, glm::dvec3(p));
  s.gradient.assign(3 * n, glm::dvec3(0.0)); // zero: no extrapolation
  if (withGradient) {
    std::vector<float> g(3 * n * 3);
    lookupGradient(v.view(), glm::dvec3(p), g.data());
    for (std::size_t i = 0; i < n; ++i)
      for (int axis = 0; axis < 3; ++axis)
        s.gradient[3 * i + axis] =
            glm::dvec3(g[(axis * n + i) * 3], g[(axis * n + i) * 3 + 1], g[(axis * n + i) * 3 + 2]);
  }
  return s;
}

} // namespace

int main(int argc, char** argv) {
  try {
    const fs::path outDir = argc > 1 ? argv[1] : "out";
    const std::string sky =
        argc > 2 ? argv[2] : "/usr/share/blender/datafiles/studiolights/world/sunset.exr";
    fs::create_directories(outDir);
    const auto start = Clock::now();
    nlohmann::json report;

    // The full scene (what the bake and the ground truth see).
    Scene scene;
    scene.shOrder = 3;
    scene.materials = {Material{"bunny", glm::vec3(0.8f)},
                       Material{"room", glm::vec3(0.6f, 0.55f, 0.5f)}};
    scene.meshes = {bunny(0.8f), room()};
    scene.sphericalLights = {
        // Between grid probes (spacing about 0.54 x 0.47 x 0.54), as lights usually are.
        {glm::vec3(0.55f, 0.28f, 0.55f), 0.08f, glm::vec3(90.0f, 55.0f, 25.0f), false},
        {glm::vec3(-0.55f, 0.75f, -0.55f), 0.1f, glm::vec3(15.0f, 25.0f, 60.0f), false}};
    auto t = Clock::now();
    const auto skyMap = std::make_shared<const Image>(io::loadImage(sky));
    scene.environment = projectLatLong(*skyMap, 5);
    // The map itself, for the ground truth (the bake and the renderers use its SH).
    EnvironmentSource skySource;
    skySource.kind = EnvironmentSource::Kind::LatLongMap;
    skySource.latLong = skyMap;
    scene.environmentSources = {skySource};
    report["sky"] = sky;
    report["seconds_project_sky"] = seconds(t);

    // The bunny receives: the volume and the ground truth see the room, the lights and the sky,
    // so the figure measures how well samples carry the lighting, not self-shadowing (which needs
    // transfer vectors, not probes).
    Scene lighting = scene;
    lighting.meshes = {scene.meshes[1]};

    // Bake.
    bake::BakeSettings settings;
    settings.grid.boundsMin = {-1.9, 0.05, -1.9};
    settings.grid.boundsMax = {1.9, 2.4, 1.9};
    settings.grid.dims = {8, 6, 8};
    settings.grid.order = 3;
    settings.faceSize = 32;
    settings.bounces = 1;
    // Central differences of extra captures at p +- 0.02: 7 bakes per probe, and here the most
    // accurate gradients (per-pixel lookups 6.8 % against the reference, against 19 % for
    // analytic, 17.8 % for neighbour differences and 20.4 % without gradients; docs/volume.md).
    // Not slope-limited: on this smooth sky the limiter takes their gain away (19.0 %).
    settings.gradientsFromCaptures = true;
    settings.captureStep = 0.02;
    const bool terminal = isatty(2);
    int lastDecile = -1;
    t = Clock::now();
    RadianceVolume volume = bake::bakeVolume(
        lighting, settings, 0, settings.grid.probeCount(), [&](std::size_t done, std::size_t all) {
          const double s = seconds(t), eta = done ? s * double(all - done) / double(done) : 0.0;
          if (terminal) {
            std::fprintf(stderr, "\rbaking %zu/%zu probes, ETA %.0f s   ", done, all, eta);
          } else if (int(10 * done / std::max<std::size_t>(all, 1)) > lastDecile) {
            lastDecile = int(10 * done / std::max<std::size_t>(all, 1));
            std::fprintf(stderr, "baking %zu/%zu probes, ETA %.0f s\n", done, all, eta);
          }
        });
    if (terminal) std::fprintf(stderr, "\n");
    report["seconds_bake"] = seconds(t);
    report["probes"] = settings.grid.probeCount();
    io::writeVolume((outDir / "demo.vol").string(), volume);

    // What is drawn: the bunny alone, lit by probe samples only.
    Scene view;
    view.shOrder = 3;
    view.materials = scene.materials;
    view.meshes = {scene.meshes[0]};
    view.camera.position = {0.35f, 0.75f, 1.6f};
    view.camera.target = {0.0f, 0.36f, 0.0f};
    view.camera.fovYDegrees = 35.0f;
    const int size = 320;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : view.meshes[0].positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 centre = (lo + hi) * 0.5f;

    // Ground truth: the reference renderer at cpu_ref's G-buffer positions and normals. It
    // shares nothing with the bake: the full HDR map through the skylight (not its SH), the lights
    // as spheres with shadow rays, and as many reflections as the bake's bounces give the bunny
    // (the bake's 1 bounce lights the room, which the bunny then reflects: 2). Beside it, the
    // method's error floor: a perfect order-3 irradiance per pixel, i.e. the same incident light
    // weighed by the order-3 kernel (the best any order-3 probe at that point could do).
    t = Clock::now();
    const cpu_ref::GBuffer gb = cpu_ref::rasterize(view, size, size);
    reference::Settings truthSettings;
    truthSettings.mode = reference::Mode::Full;
    truthSettings.bounces = settings.bounces + 1;
    const reference::Renderer truthRenderer(lighting, truthSettings);
    reference::Settings floorSettings = truthSettings;
    floorSettings.bandLimit = scene.shOrder;
    const reference::Renderer floorRenderer(lighting, floorSettings);
    const int truthSamples = 256;
    Image truth(size, size), floorImage(size, size), truthNoise(size, size);
    detail::parallelFor(0, size, [&](int y) {
      for (int x = 0; x < size; ++x) {
        const std::size_t i = std::size_t(y) * size + x;
        if (gb.material[i] < 0) continue;
        const glm::dvec3 p(gb.position[i]), n(gb.normal[i]);
        const glm::dvec3 albedo =
            glm::dvec3(view.materials[gb.material[i]].albedo) / std::numbers::pi;
        const auto e = truthRenderer.irradiance(p, n, truthSamples, i);
        const auto f = floorRenderer.irradiance(p, n, truthSamples, i);
        for (int k = 0; k < 3; ++k) {
          truth.rgb[3 * i + k] = float(albedo[k] * e.value[k]);
          truthNoise.rgb[3 * i + k] = float(albedo[k] * e.standardError[k]);
          floorImage.rgb[3 * i + k] = float(albedo[k] * f.value[k]);
        }
      }
    });
    double noise2 = 0, truth2 = 0; // the truth's own noise: its standard errors against it
    for (std::size_t i = 0; i < truth.rgb.size(); ++i)
      noise2 += double(truthNoise.rgb[i]) * truthNoise.rgb[i],
          truth2 += double(truth.rgb[i]) * truth.rgb[i];
    const double truthNoiseRms = truth2 > 0 ? std::sqrt(noise2 / truth2) : 0.0;
    const double errorFloor = relativeRms(floorImage, truth, gb.material);
    report["ground_truth"] = {{"renderer", "reference, full mode"},
                              {"samples_per_pixel", truthSamples},
                              {"bounces", truthSettings.bounces},
                              {"relative_noise", truthNoiseRms}};
    report["error_floor_order3"] = errorFloor;
    report["seconds_ground_truth"] = seconds(t);

    // Exposure from the ground truth: its 99th-percentile luminance maps to 0.9.
    std::vector<float> lum;
    for (std::size_t i = 0; i < gb.material.size(); ++i)
      if (gb.material[i] >= 0)
        lum.push_back(0.2126f * truth.rgb[3 * i] + 0.7152f * truth.rgb[3 * i + 1] +
                      0.0722f * truth.rgb[3 * i + 2]);
    std::nth_element(lum.begin(), lum.begin() + lum.size() * 99 / 100, lum.end());
    const float exposure = 0.9f / std::max(1e-6f, lum[lum.size() * 99 / 100]);

    std::string log;
    auto context = gl::createContext(gl::Backend::Auto, &log);
    std::fputs(log.c_str(), stderr);
    report["backend"] = context->description();
    gl::Renderer renderer(*context);
    renderer.setScene(view);
    struct Variant {
      const char* name;
      const char* label; // the figure's caption
      bool eight, gradients;
    };
    const Variant variants[] = {{"one_sample", "1 sample", false, false},
                                {"one_sample_gradient", "1 + gradient", false, true},
                                {"eight_samples", "8 samples", true, false},
                                {"eight_samples_gradient", "8 + gradients", true, true}};
    std::vector<Image> panels;
    const Captions captions;
    std::ostringstream csv; // written by the safe-write path once complete
    csv << "image,samples,gradients,relative_rms,render_ms,error_floor\n";
    std::printf("%-24s %10s %12s %12s\n", "image", "render ms", "rel. RMS", "SH floor");
    for (const Variant& var : variants) {
      view.probeSamples.clear();
      if (!var.eight) {
        view.probeSamples.push_back(sampleAt(volume, centre, var.gradients));
      } else {
        for (int c = 0; c < 8; ++c)
          view.probeSamples.push_back(sampleAt(
              volume, glm::vec3(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z),
              var.gradients));
      }
      t = Clock::now();
      renderer.setScene(view);
      const Image img = renderer.renderFrame(size, size);
      const double ms = 1e3 * seconds(t);
      const double err = relativeRms(img, truth, gb.material);
      std::printf("%-24s %10.1f %11.2f%% %11.2f%%\n", var.name, ms, 100 * err, 100 * errorFloor);
      report["images"][var.name] = {
          {"render_ms", ms}, {"relative_rms", err}, {"error_floor", errorFloor}};
      csv << var.name << "," << (var.eight ? 8 : 1) << "," << (var.gradients ? 1 : 0) << "," << err
          << "," << ms << "," << errorFloor << "\n";
      io::saveImage((outDir / (std::string(var.name) + ".exr")).string(), img);
      io::saveImage((outDir / (std::string(var.name) + ".png")).string(), scaled(img, exposure));
      panels.push_back(scaled(img, exposure));
      captions.draw(panels.back(), std::string(var.label) + "  " + percent(err));
    }
    // The same volume looked up per pixel on the GPU (3D texture, gradient-aware trilinear).
    {
      view.probeSamples.clear();
      view.lightingVolume = std::make_shared<const RadianceVolume>(volume);
      t = Clock::now();
      renderer.setScene(view);
      const Image img = renderer.renderFrame(size, size);
      const double ms = 1e3 * seconds(t);
      const double err = relativeRms(img, truth, gb.material);
      std::printf("%-24s %10.1f %11.2f%% %11.2f%%\n", "volume_per_pixel", ms, 100 * err,
                  100 * errorFloor);
      report["images"]["volume_per_pixel"] = {
          {"render_ms", ms}, {"relative_rms", err}, {"error_floor", errorFloor}};
      csv << "volume_per_pixel,0,1," << err << "," << ms << "," << errorFloor << "\n";
      io::saveImage((outDir / "volume_per_pixel.exr").string(), img);
      io::saveImage((outDir / "volume_per_pixel.png").string(), scaled(img, exposure));
      panels.push_back(scaled(img, exposure));
      captions.draw(panels.back(), "volume/pixel  " + percent(err));
      view.lightingVolume.reset();
    }
    std::printf("%-24s %10.1f %12s   (reference, %d spp, relative noise %.2f%%)\n", "ground_truth",
                1e3 * report["seconds_ground_truth"].get<double>(), "-", truthSamples,
                100 * truthNoiseRms);
    io::saveImage((outDir / "error_floor_order3.exr").string(), floorImage);
    io::saveImage((outDir / "ground_truth.exr").string(), truth);
    io::saveImage((outDir / "ground_truth.png").string(), scaled(truth, exposure));
    panels.push_back(scaled(truth, exposure));
    captions.draw(panels.back(), "ground truth");
    io::saveImage((outDir / "figure.png").string(), strip(panels));
    report["seconds_total"] = seconds(start);
    io::saveText((outDir / "demo_errors.csv").string(), csv.str());
    io::saveText((outDir / "demo.json").string(), report.dump(2) + "\n");
    std::printf("bake %.1f s (%zu probes), ground truth %.1f s, total %.1f s on %s; wrote %s/\n",
                report["seconds_bake"].get<double>(), settings.grid.probeCount(),
                report["seconds_ground_truth"].get<double>(), report["seconds_total"].get<double>(),
                context->description().c_str(), outDir.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prtlight demo: error: %s\n", e.what());
    return 1;
  }
}
