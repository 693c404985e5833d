// The sample viewer: a GLFW window (GL 4.5 core) with Dear ImGui controls over prtlight's renderer,
// which draws straight into the window (Renderer::draw on the window's context through
// gl::useHostContext: no readback, exposure and sRGB in the shader).
//   prtlight_viewer [SCENE.json] [--volume FILE] [--size WxH] [--frames N] [--screenshot OUT.png]
//                   [--hide-ui] [--offscreen] [--exposure EV] [--no-light-spheres]
//                   [--surface-transfer] [--surface-face N] [--map NAME] [--sun-as-light]
// Controls: orbit camera (drag with the left button, wheel to zoom), spherical lights (move, add,
// remove), environment map and its live rotation (SH rotation, or Haar re-projection of the
// rotated cube map) and the time of day, probe lookup (none, trilinear, gradient) from the scene's
// volume (baked as transfer and relit every frame, so the probes follow the sky and the lights),
// the meshes' own surfaces relit from per-vertex transfer (self-shadowed, one interreflection;
// --surface-transfer or its control), a map's sun split off as a light that turns with the sky
// (--sun-as-light or its control), SH order and window, a probe view (small spheres shaded with
// each probe's SH, and the volume's bounds), and the frame time. --offscreen renders --frames
// frames (default 1) through the default embedded backend (no window), prints their mean time, and
// writes the last as --screenshot, with the probe view painted in under --probe-view; without a
// display the viewer says so and exits 1.
#include <prtlight/bake/bake.hpp>
#include <prtlight/bake/moving_lights.hpp>
#include <prtlight/bake/transfer.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/sun.hpp>
#include <prtlight/scene/environment.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/volume/transfer_volume.hpp>
#include <prtlight/volume/volume.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#define GLFW_INCLUDE_NONE // GL comes from glad
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <glad/gl.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <imgui.h>
#include <tbb/parallel_for.h>

using namespace prtlight;

namespace {

const char* const kMaps[] = {"the scene's own", "forest", "city",    "courtyard", "interior",
                             "night",           "studio", "sunrise", "sunset"};
const char* const kWindows[] = {"none", "hanning", "lanczos", "auto"};
const char* const kLookups[] = {"none (lights and sky direct)", "trilinear", "gradient"};

struct Options {
  std::string scene = PRTLIGHT_VIEWER_DEFAULT_SCENE, volume, screenshot;
  int width = 1280, height = 720, frames = 0;
  bool offscreen = false, hideUi = false, probeView = false, lightSpheres = true,
       surfaceTransfer = false, sunAsLight = false;
  int map = 0;              // kMaps index
  int surfaceFaceSize = 16; // --surface-face
  // --present readback: the viewer's frame before the host path, kept as the baseline its frame
  // time is measured against (docs/demo.md): meshes uploaded every frame, an offscreen RGBA32F
  // frame read back, converted to sRGB8 on the CPU, uploaded again and blitted to the window.
  bool readbackBaseline = false;
  int lookup = 0;
  std::optional<float> exposure; // default: the scene's camera.exposure, as prtlight render
};

Options parseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--volume")
      o.volume = value();
    else if (a == "--screenshot")
      o.screenshot = value();
    else if (a == "--frames")
      o.frames = std::stoi(value());
    else if (a == "--size") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 16 ||
          o.height < 16 || o.width > 8192 || o.height > 8192)
        throw Error("--size expects WxH within 16..8192, got \"" + v + "\"");
    } else if (a == "--offscreen")
      o.offscreen = true;
    else if (a == "--exposure") {
      const std::string v = value();
      char* end = nullptr;
      const float e = std::strtof(v.c_str(), &end);
      if (end == v.c_str() || *end || !(std::abs(e) <= 64))
        throw Error("--exposure expects stops within -64..64, got \"" + v + "\"");
      o.exposure = e;
    } else if (a == "--no-light-spheres")
      o.lightSpheres = false;
    else if (a == "--present") {
      const std::string v = value();
      if (v != "direct" && v != "readback")
        throw Error("--present must be direct or readback, got \"" + v + "\"");
      o.readbackBaseline = v == "readback";
    } else if (a == "--hide-ui")
      o.hideUi = true;
    else if (a == "--probe-view")
      o.probeView = true;
    else if (a == "--surface-transfer")
      o.surfaceTransfer = true;
    else if (a == "--surface-face") {
      const std::string v = value();
      o.surfaceFaceSize = std::atoi(v.c_str());
      if (o.surfaceFaceSize < 2 || o.surfaceFaceSize > 64 || std::to_string(o.surfaceFaceSize) != v)
        throw Error("--surface-face must be an integer within 2..64, got \"" + v + "\"");
    } else if (a == "--sun-as-light")
      o.sunAsLight = true;
    else if (a == "--map") {
      const std::string v = value();
      o.map = -1;
      for (int k = 1; k < int(std::size(kMaps)); ++k)
        if (v == kMaps[k]) o.map = k;
      if (o.map < 0)
        throw Error("--map must name a blender-data studio light (forest, city, courtyard, "
                    "interior, night, studio, sunrise, sunset), got \"" +
                    v + "\"");
    } else if (a == "--lookup") {
      const std::string v = value();
      o.lookup = v == "none" ? 0 : v == "trilinear" ? 1 : v == "gradient" ? 2 : -1;
      if (o.lookup < 0) throw Error("--lookup must be none, trilinear or gradient");
    } else if (a == "--help" || a == "-h") {
      std::puts("prtlight_viewer [SCENE.json] [--volume FILE] [--size WxH] [--frames N] "
                "[--screenshot OUT.png] [--hide-ui] [--offscreen] [--probe-view] "
                "[--lookup none|trilinear|gradient] [--exposure EV] [--no-light-spheres] "
                "[--present direct|readback] [--surface-transfer] [--surface-face N] [--map NAME] "
                "[--sun-as-light]");
      std::exit(0);
    } else if (!a.empty() && a[0] == '-')
      throw Error("unknown option " + a);
    else
      o.scene = a;
  }
  if (o.frames < 0) throw Error("--frames must be >= 0");
  if (o.offscreen && o.screenshot.empty()) throw Error("--offscreen needs --screenshot OUT.png");
  return o;
}

// Everything the controls change; applyTo() turns it into the renderer's scene.
struct ViewerState {
  Scene base;
  std::optional<RadianceVolume> volume;
  // A scene's own volume is baked as transfer (without the spherical lights, which move): every
  // frame it is relit under the turned sky and the moving lights' probes are added, so the probes
  // follow the sky and the lights (docs/relighting.md). A --volume file is used as it is.
  std::optional<TransferVolume> transfer;
  std::unique_ptr<bake::MovingLightProbes> movingLights;
  // What the relit volume was made from, so a frame in which nothing moved relights nothing.
  ShRgb relitSky;
  std::vector<SphericalLightSource> relitLights;
  std::size_t probesToRefresh = 0; // moving-light probes not yet refreshed since the last move
  int map = 0, order = 3, window = 0, lookupMode = 0, haarKeep = 300;
  float yawDeg = 0.0f, blur = 0.0f, exposure = 0.0f;
  bool haar = false, probeView = false, lightSpheres = true;
  float orbitYaw = 0.0f, orbitPitch = 0.1f, orbitDistance = 4.0f;
  glm::vec3 target{0.0f};
  // The meshes' own surfaces relit from per-vertex transfer (shadowed by all meshes, one
  // interreflection off their own mesh) by the same turned sky as the probes, instead of the
  // unshadowed sky per pixel: baked on first use, relit when the sky moves.
  bool surfaceTransfer = false;
  int surfaceFaceSize = 16; // the per-vertex cubes: the bunny's 34,835 vertices bake in seconds
  std::vector<bake::VertexTransfer> surfaces;          // per mesh of `base`
  std::vector<std::vector<glm::vec3>> surfaceRadiance; // per mesh, under surfaceSky
  ShRgb surfaceSky;
  std::uint64_t surfaceRevision = 0; // counts the relights, so the window uploads only new ones
  // The chosen map as the library's Environment (its SH, cube faces and Haar result cached),
  // re-made when the map or the sun choice changes.
  int loadedMap = -1;
  std::optional<Environment> environment;
  // "sun as a light": the map's sun split off (extractSun) and lit as a spherical light far
  // away that turns with the sky, the environment made of the residual map. The probes get it
  // with visibility (moving-light probes), the surfaces with one shadow ray a vertex.
  bool sunAsLight = false;
  std::optional<DiscLightFit> sun; // in the map's own frame
  std::unique_ptr<bake::RayScene> surfaceRays;
  glm::vec3 surfaceSun{0.0f}; // the sun (direction times solid angle) the surfaces were relit with
};

// The sun as a spherical light at this distance, its radius from sin tau = r / d.
constexpr double kSunDistance = 1000.0;

glm::dmat3 yawMatrix(float degrees) {
  return glm::dmat3(
      glm::rotate(glm::dmat4(1.0), glm::radians(double(degrees)), glm::dvec3(0, 1, 0)));
}

// The environment for the current controls, set up by the library (Environment): the map, its
// turn, SH rotation or the Haar re-projection (recomputed on change only), and the window.
void applyEnvironment(ViewerState& s, Scene& scene) {
  const int mapKey = 2 * s.map + (s.sunAsLight ? 1 : 0);
  if (s.loadedMap != mapKey) {
    s.loadedMap = mapKey;
    s.sun.reset();
    if (s.map == 0) {
      s.environment = Environment::fromScene(s.base);
    } else {
      const std::string path =
          std::string("/usr/share/blender/datafiles/studiolights/world/") + kMaps[s.map] + ".exr";
      auto map = std::make_shared<const Image>(io::loadImage(path));
      if (s.sunAsLight) {
        SunSplit split = extractSun(*map);
        s.sun = split.sun;
        map = std::make_shared<const Image>(std::move(split.residual));
      }
      s.environment = Environment::fromMap(std::move(map), 5, 64);
    }
  }
  Environment& env = *s.environment;
  env.setRotation(yawMatrix(s.yawDeg));
  // The scene's own environment is SH only: no map to re-project.
  if (s.haar && env.hasMap())
    env.setHaar(Environment::Haar{std::size_t(s.haarKeep), double(s.blur)});
  else
    env.setHaar(std::nullopt);
  env.setWindow(WindowKind(s.window));
  env.applyTo(scene);
}

ProbeSampleSource sampleFromVolume(const RadianceVolume& v, const glm::vec3& p, bool gradient,
                                   int order) {
  const std::size_t n = v.coeffsPerProbe();
  ProbeSampleSource s;
  s.position = p;
  s.radiance = withOrder(lookup(v, glm::dvec3(p)), order);
  s.gradient.assign(3 * coeffCount(order), glm::dvec3(0.0));
  if (gradient && !v.gradients.empty()) {
    std::vector<float> g(3 * n * 3);
    lookupGradient(v.view(), glm::dvec3(p), g.data());
    for (std::size_t i = 0; i < std::min<std::size_t>(n, coeffCount(order)); ++i)
      for (int a = 0; a < 3; ++a)
        s.gradient[3 * i + a] =
            glm::dvec3(g[(a * n + i) * 3], g[(a * n + i) * 3 + 1], g[(a * n + i) * 3 + 2]);
  }
  return s;
}

// Probes refreshed per frame for moved lights: a move reaches all of the default scene's 216
// probes in 4 frames, at about 1 ms a frame for its two lights.
constexpr std::size_t kMovingLightProbesPerFrame = 64;

bool sameLights(const std::vector<SphericalLightSource>& a,
                const std::vector<SphericalLightSource>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const auto& x, const auto& y) {
    return x.position == y.position && x.radius == y.radius && x.radiance == y.radiance;
  });
}

void relightVolume(ViewerState& s, const ShRgb& sky,
                   const std::vector<SphericalLightSource>& lights) {
  if (!s.transfer) return;
  if (!sameLights(lights, s.relitLights)) {
    s.movingLights->setLights(lights);
    s.relitLights = lights;
    s.probesToRefresh = s.transfer->grid.probeCount();
  }
  const bool skyMoved = sky.order != s.relitSky.order || sky.coeffs != s.relitSky.coeffs;
  if (!skyMoved && s.probesToRefresh == 0) return;
  if (s.probesToRefresh > 0)
    s.probesToRefresh -=
        s.movingLights->update(std::min(s.probesToRefresh, kMovingLightProbesPerFrame));
  s.relitSky = sky;
  relight(*s.transfer, sky, *s.volume);
  s.movingLights->addTo(*s.volume, sky);
  gradientsFromNeighbours(*s.volume);
}

// The maps' SH order (loadMap): the probes and surfaces see all of the sky the viewer lights with.
constexpr int kTransferSkyOrder = 5;

void bakeSurfaceTransfer(ViewerState& s, int skyOrder) {
  Scene fixed = s.base;
  fixed.sphericalLights.clear();
  s.surfaceRays = std::make_unique<bake::RayScene>(fixed);
  const bake::RayScene& rays = *s.surfaceRays;
  std::fprintf(stderr, "prtlight_viewer: baking the surfaces' per-vertex transfer...\n");
  s.surfaces.clear();
  for (std::size_t i = 0; i < fixed.meshes.size(); ++i) {
    const Mesh& m = fixed.meshes[i];
    const glm::vec3 albedo = fixed.materials[std::size_t(m.material)].meanAlbedo();
    bake::TransferSettings ts;
    ts.shOrder = skyOrder;
    ts.faceSize = s.surfaceFaceSize;
    ts.haar = false;
    ts.bounces = 1;
    // The interreflection's albedo is grey (TransferSettings): the material's mean, its texture's
    // included.
    ts.albedo = std::min((albedo.x + albedo.y + albedo.z) / 3.0f, 0.99f);
    ts.triangles = &m.indices;
    ts.meshIndex = int(i);
    s.surfaces.push_back(bake::computeTransfer(rays, m.positions, m.normals, ts));
  }
}

// Exit radiance per unit albedo, 1/pi * (integral L T dw + the sun's cos * Omega * radiance where
// its shadow ray escapes), per vertex; `sun` is the direction to the sun times its solid angle
// (zero: no sun). An unchanged sky and sun relight nothing.
void relightSurfaces(ViewerState& s, const ShRgb& sky, const glm::vec3& sunRadiance,
                     const glm::vec3& sun) {
  if (s.surfaces.empty()) bakeSurfaceTransfer(s, kTransferSkyOrder);
  if (s.surfaceRevision > 0 && sky.order == s.surfaceSky.order &&
      sky.coeffs == s.surfaceSky.coeffs && sun == s.surfaceSun)
    return;
  const float solidAngle = glm::length(sun);
  const glm::vec3 toSun = solidAngle > 0.0f ? sun / solidAngle : glm::vec3(0.0f);
  s.surfaceRadiance.resize(s.surfaces.size());
  for (std::size_t i = 0; i < s.surfaces.size(); ++i) {
    const Mesh& m = s.base.meshes[i];
    // Per unit albedo (Mesh::vertexRadiancePerAlbedo): the renderer multiplies in the albedo,
    // textured or not, where it shades.
    const float k = 1.0f / float(std::numbers::pi);
    std::vector<glm::vec3>& out = s.surfaceRadiance[i];
    out = bake::relightSh(s.surfaces[i], sky);
    tbb::parallel_for(std::size_t(0), out.size(), [&](std::size_t v) {
      const float c = glm::dot(m.normals[v], toSun);
      // The transfer's own ray offset (bake/src/transfer.cpp).
      if (c > 0.0f && !s.surfaceRays->occluded(m.positions[v] + 1e-4f * m.normals[v], toSun, 1e30f))
        out[v] += c * solidAngle * sunRadiance;
      out[v] *= k;
    });
  }
  s.surfaceSky = sky;
  s.surfaceSun = sun;
  ++s.surfaceRevision;
}

// Which surface radiance the meshes carry: 0 without surface transfer, else its relight count.
std::uint64_t surfaceKey(const ViewerState& s) {
  return s.surfaceTransfer ? s.surfaceRevision : 0;
}

Scene sceneFor(ViewerState& s) {
  Scene scene = s.base;
  scene.shOrder = s.order;
  const glm::vec3 dir(std::cos(s.orbitPitch) * std::sin(s.orbitYaw), std::sin(s.orbitPitch),
                      std::cos(s.orbitPitch) * std::cos(s.orbitYaw));
  scene.camera.target = s.target;
  scene.camera.position = s.target + s.orbitDistance * dir;
  applyEnvironment(s, scene);
  glm::vec3 sunVector(0.0f); // world direction to the sun times its solid angle
  if (s.sun) {
    const glm::dvec3 d = s.environment->rotation() * s.sun->direction;
    scene.sphericalLights.push_back({s.target + glm::vec3(kSunDistance * d),
                                     float(kSunDistance * std::sin(s.sun->halfAngle)),
                                     glm::vec3(s.sun->radiance), true});
    sunVector = glm::vec3(d * s.sun->solidAngle);
  }
  relightVolume(s, scene.environment, scene.sphericalLights);
  if (s.surfaceTransfer) {
    // The sky reaches the surfaces through their transfer only, at the shading order and window
    // the direct path uses (shading_blocks.cpp); the sun by one shadow ray a vertex; the other
    // lights stay direct.
    relightSurfaces(s,
                    applyWindow(withOrder(scene.environment, scene.shOrder),
                                scene.environmentWindow, scene.environmentWindowCutoff),
                    s.sun ? glm::vec3(s.sun->radiance) : glm::vec3(0.0f), sunVector);
    if (s.sun) scene.sphericalLights.back().shadeDirect = false;
    for (std::size_t i = 0; i < s.surfaceRadiance.size(); ++i) {
      scene.meshes[i].vertexRadiance = s.surfaceRadiance[i];
      scene.meshes[i].vertexRadiancePerAlbedo = true;
    }
    scene.environment = ShRgb();
  } else if (s.lookupMode > 0 && s.volume) {
    // Per-object samples from the volume: the 8 corners of all meshes' bounds.
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& m : scene.meshes)
      for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    scene.probeSamples.clear();
    for (int c = 0; c < 8; ++c)
      scene.probeSamples.push_back(sampleFromVolume(
          *s.volume, glm::vec3(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z),
          s.lookupMode == 2, s.order));
    for (auto& l : scene.sphericalLights) l.shadeDirect = false; // they are in the volume
    scene.environment = ShRgb();
  }
  return scene;
}

// What the window shows: the scene, and each of its first `count` spherical lights (the ones the
// controls move; not the sun) as an emissive sphere of its radius and radiance (black albedo: it
// emits and reflects nothing).
Scene withLightSpheres(const Scene& scene, std::size_t count) {
  Scene shown = scene;
  for (std::size_t i = 0; i < std::min(count, scene.sphericalLights.size()); ++i) {
    const SphericalLightSource& l = scene.sphericalLights[i];
    shown.materials.push_back({"spherical light", glm::vec3(0.0f), l.radiance});
    shown.meshes.push_back(makeSphere(l.position, l.radius, 24, int(shown.materials.size()) - 1));
  }
  return shown;
}

// What withLightSpheres adds as geometry: each light's position and radius (none when the
// spheres are off; a leading count tells "off" from "no lights").
std::vector<glm::vec4> sphereGeometry(const ViewerState& s) {
  std::vector<glm::vec4> g{
      glm::vec4(s.lightSpheres ? float(s.base.sphericalLights.size()) : -1.0f)};
  if (s.lightSpheres)
    for (const auto& l : s.base.sphericalLights) g.emplace_back(l.position, l.radius);
  return g;
}

// The scene as drawn: with the light spheres when they are on.
Scene shownScene(const ViewerState& s, const Scene& scene) {
  return s.lightSpheres ? withLightSpheres(scene, s.base.sphericalLights.size()) : scene;
}

std::vector<unsigned char> toSrgb8(const Image& img, float exposure) {
  std::vector<unsigned char> px(std::size_t(img.width) * img.height * 4, 255);
  const float k = std::exp2(exposure);
  for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(img.rgb[3 * i + c] * k, 0.0f, 1.0f);
      const float srgb = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      px[4 * i + c] = (unsigned char)std::lround(255.0f * srgb);
    }
  return px;
}

// 8-bit sRGB pixels back to linear floats, first row on top (glReadPixels rows are bottom-up).
Image fromRgba8(const std::vector<unsigned char>& px, int w, int h, bool bottomUp) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t row = bottomUp ? std::size_t(h - 1 - y) : std::size_t(y);
        const float s = px[4 * (row * w + x) + c] / 255.0f;
        img.pixel(x, y)[c] = s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
      }
  return img;
}

void initState(ViewerState& s, const Options& o) {
  s.base = io::loadScene(o.scene);
  s.probeView = o.probeView;
  s.lookupMode = o.lookup;
  s.exposure = o.exposure.value_or(s.base.camera.exposure);
  s.lightSpheres = o.lightSpheres;
  s.surfaceTransfer = o.surfaceTransfer;
  s.surfaceFaceSize = o.surfaceFaceSize;
  s.sunAsLight = o.sunAsLight;
  s.map = o.map;
  s.order = s.base.shOrder;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& m : s.base.meshes)
    for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  s.target = s.base.camera.target;
  const glm::vec3 off = s.base.camera.position - s.base.camera.target;
  s.orbitDistance = glm::length(off);
  s.orbitPitch = std::asin(std::clamp(off.y / s.orbitDistance, -1.0f, 1.0f));
  s.orbitYaw = std::atan2(off.x, off.z);
  if (!o.volume.empty()) {
    s.volume = io::readVolume(o.volume);
  } else if (s.base.volume) {
    bake::BakeSettings settings;
    settings.grid = *s.base.volume;
    settings.faceSize = 16;
    std::fprintf(stderr, "prtlight_viewer: baking the scene's %zu probes as transfer...\n",
                 settings.grid.probeCount());
    Scene fixed = s.base;
    fixed.sphericalLights.clear();
    s.transfer = bake::bakeTransferVolume(fixed, settings, kTransferSkyOrder);
    s.movingLights = std::make_unique<bake::MovingLightProbes>(fixed, settings.grid, 64, true,
                                                               kTransferSkyOrder);
    s.movingLights->setLights(s.base.sphericalLights);
    s.movingLights->updateAll();
    s.relitLights = s.base.sphericalLights;
    s.volume = RadianceVolume(settings.grid, true);
  }
}

// Small shaded spheres at every probe (each cell of the impostor evaluates that probe's
// irradiance for the sphere normal there) and the volume's box: screen-space primitives, drawn by
// ImGui in the window and painted into the image by --offscreen.
struct ProbeOverlay {
  struct Line {
    float x0, y0, x1, y1;
  };
  struct Cell {
    float x0, y0, x1, y1;
    unsigned char r, g, b;
  };
  std::vector<Line> boxEdges;
  std::vector<Cell> cells;
};

ProbeOverlay buildProbeOverlay(const ViewerState& s, const Scene& scene, int w, int h) {
  ProbeOverlay overlay;
  if (!s.volume) return overlay;
  const glm::mat4 clip = scene.camera.clipFromWorld(float(w) / float(h));
  auto project = [&](const glm::vec3& p, float& x, float& y) {
    const glm::vec4 c = clip * glm::vec4(p, 1.0f);
    if (c.w <= 1e-4f) return false;
    x = (c.x / c.w * 0.5f + 0.5f) * w, y = (0.5f - c.y / c.w * 0.5f) * h;
    return true;
  };
  const VolumeGrid& g = s.volume->grid;
  const glm::vec3 lo(g.boundsMin), hi(g.boundsMax);
  for (int e = 0; e < 12; ++e) {
    const int axis = e / 4, a = e % 4;
    glm::vec3 p0, p1;
    for (int k = 0; k < 3; ++k) {
      const int other = (k - axis + 3) % 3;
      const bool up = other == 1 ? (a & 1) : other == 2 ? (a & 2) : false;
      p0[k] = k == axis ? lo[k] : (up ? hi[k] : lo[k]);
      p1[k] = k == axis ? hi[k] : p0[k];
    }
    ProbeOverlay::Line l;
    if (project(p0, l.x0, l.y0) && project(p1, l.x1, l.y1)) overlay.boxEdges.push_back(l);
  }
  const glm::vec3 right =
      glm::normalize(glm::cross(scene.camera.target - scene.camera.position, scene.camera.up));
  const glm::vec3 upv =
      glm::normalize(glm::cross(right, scene.camera.target - scene.camera.position));
  const float k = std::exp2(s.exposure);
  for (std::size_t p = 0; p < g.probeCount(); ++p) {
    float cx, cy, ex, ey;
    const glm::vec3 pos(g.probePosition(p));
    if (!project(pos, cx, cy) || !project(pos + 0.035f * right, ex, ey)) continue;
    const float r = std::max(2.0f, std::abs(ex - cx));
    const ShRgb sh = s.volume->probe(p);
    constexpr int kCells = 6;
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        const float u = (i + 0.5f) / kCells * 2 - 1, v = (j + 0.5f) / kCells * 2 - 1;
        if (u * u + v * v > 1) continue;
        const glm::vec3 n =
            glm::normalize(u * right - v * upv -
                           std::sqrt(1 - u * u - v * v) *
                               glm::normalize(scene.camera.target - scene.camera.position));
        const glm::dvec3 e =
            s.volume->valid[p] ? evalIrradiance(sh, glm::dvec3(n)) / 3.14159 : glm::dvec3(0);
        auto ch = [&](double x) {
          return (unsigned char)(255 *
                                 std::clamp(std::pow(std::max(0.0, x * k), 1 / 2.2), 0.0, 1.0));
        };
        const float x0 = cx + (u - 1.0f / kCells) * r, y0 = cy + (v - 1.0f / kCells) * r;
        overlay.cells.push_back({x0, y0, x0 + 2 * r / kCells + 0.5f, y0 + 2 * r / kCells + 0.5f,
                                 ch(e.x), ch(e.y), ch(e.z)});
      }
  }
  return overlay;
}

void drawProbeView(const ProbeOverlay& overlay) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  for (const auto& l : overlay.boxEdges)
    dl->AddLine(ImVec2(l.x0, l.y0), ImVec2(l.x1, l.y1), IM_COL32(255, 220, 80, 200), 1.5f);
  for (const auto& c : overlay.cells)
    dl->AddRectFilled(ImVec2(c.x0, c.y0), ImVec2(c.x1, c.y1), IM_COL32(c.r, c.g, c.b, 255));
}

// The same overlay painted into an RGBA8 image (row 0 on top) for --offscreen: filled cells, and
// the box edges as one-pixel lines sampled every half pixel.
void paintProbeView(const ProbeOverlay& overlay, std::vector<unsigned char>& rgba, int w, int h) {
  auto put = [&](int x, int y, unsigned char r, unsigned char g, unsigned char b) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    unsigned char* p = &rgba[4 * (std::size_t(y) * w + x)];
    p[0] = r, p[1] = g, p[2] = b, p[3] = 255;
  };
  for (const auto& l : overlay.boxEdges) {
    const float len = std::max(std::abs(l.x1 - l.x0), std::abs(l.y1 - l.y0));
    const int steps = int(std::min(2.0f * len, 1e5f)) + 1;
    for (int t = 0; t <= steps; ++t) {
      const float f = float(t) / steps;
      put(int(l.x0 + f * (l.x1 - l.x0)), int(l.y0 + f * (l.y1 - l.y0)), 255, 220, 80);
    }
  }
  for (const auto& c : overlay.cells)
    for (int y = int(std::max(0.0f, c.y0)); y < int(std::min(float(h), c.y1)); ++y)
      for (int x = int(std::max(0.0f, c.x0)); x < int(std::min(float(w), c.x1)); ++x)
        put(x, y, c.r, c.g, c.b);
}

void controls(ViewerState& s, double frameMs) {
  // Top left, narrow enough to leave the model free at the default 1280x720; items 150 px wide,
  // so every label fits beside its control.
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("prtlight");
  ImGui::PushItemWidth(150);
  ImGui::Text("frame %.1f ms (%.0f fps)", frameMs, frameMs > 0 ? 1000.0 / frameMs : 0.0);
  ImGui::Combo("environment", &s.map, kMaps, IM_ARRAYSIZE(kMaps));
  if (s.map > 0) ImGui::Checkbox("sun as a light", &s.sunAsLight);
  ImGui::SliderFloat(s.transfer ? "sky turn (deg)" : "rotate (deg)", &s.yawDeg, -180.0f, 180.0f);
  if (s.transfer) {
    float hours = 12.0f + s.yawDeg / 15.0f; // the sky turns 15 degrees an hour
    if (ImGui::SliderFloat("time of day (h)", &hours, 0.0f, 24.0f))
      s.yawDeg = (hours - 12.0f) * 15.0f;
    ImGui::TextDisabled("probes relit every frame");
  }
  ImGui::Checkbox("Haar re-projection", &s.haar);
  if (s.haar) {
    ImGui::SliderInt("Haar terms kept", &s.haarKeep, 10, 3000);
    ImGui::SliderFloat("pre-blur (rad)", &s.blur, 0.0f, 0.2f);
  }
  ImGui::SliderInt("SH order", &s.order, 2, 5);
  ImGui::Combo("window", &s.window, kWindows, IM_ARRAYSIZE(kWindows));
  ImGui::Checkbox("surfaces: relit transfer", &s.surfaceTransfer);
  if (s.surfaceTransfer) ImGui::TextDisabled("self-shadowed, one bounce; probe lookup unused");
  ImGui::Combo("probe lookup", &s.lookupMode, kLookups, IM_ARRAYSIZE(kLookups));
  if (!s.volume && s.lookupMode > 0)
    ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "no volume: pass --volume or a scene \"volume\"");
  ImGui::Checkbox("probe view", &s.probeView);
  ImGui::Checkbox("lights as spheres", &s.lightSpheres);
  ImGui::SliderFloat("exposure (EV)", &s.exposure, -6.0f, 6.0f);
  if (ImGui::CollapsingHeader("spherical lights", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (std::size_t i = 0; i < s.base.sphericalLights.size(); ++i) {
      auto& l = s.base.sphericalLights[i];
      ImGui::PushID(int(i));
      ImGui::DragFloat3("position", &l.position.x, 0.02f);
      ImGui::DragFloat("radius", &l.radius, 0.005f, 0.01f, 2.0f);
      ImGui::ColorEdit3("radiance", &l.radiance.x,
                        ImGuiColorEditFlags_HDR | ImGuiColorEditFlags_Float);
      if (ImGui::Button("remove")) {
        s.base.sphericalLights.erase(s.base.sphericalLights.begin() + long(i));
        ImGui::PopID();
        break;
      }
      ImGui::Separator();
      ImGui::PopID();
    }
    if (s.base.sphericalLights.size() + (s.sun ? 1 : 0) < std::size_t(kMaxSphericalLights) &&
        ImGui::Button("add light"))
      s.base.sphericalLights.push_back(
          {s.target + glm::vec3(0, 1.5f, 1.0f), 0.15f, glm::vec3(8.0f), true});
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

// --offscreen: --frames N frames (default 1) through the embedded backend, their mean time on
// stdout, then the last one, with the probe view painted in when asked, as the screenshot.
int runOffscreen(ViewerState& s, const Options& o) {
  std::string log;
  auto context = gl::createContext(gl::Backend::Auto, &log);
  std::fputs(log.c_str(), stderr);
  gl::Renderer renderer(*context);
  const Scene scene = sceneFor(s);
  const int frames = std::max(1, o.frames);
  Image img;
  const auto start = std::chrono::steady_clock::now();
  const Scene shown = shownScene(s, scene);
  for (int f = 0; f < frames; ++f) img = renderer.render(shown, o.width, o.height);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("prtlight_viewer: %d offscreen frame(s) at %dx%d, %.2f ms each\n", frames, o.width,
              o.height, ms / frames);
  std::vector<unsigned char> px = toSrgb8(img, s.exposure);
  if (s.probeView)
    paintProbeView(buildProbeOverlay(s, scene, o.width, o.height), px, o.width, o.height);
  io::saveImage(o.screenshot, fromRgba8(px, o.width, o.height, false));
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parseArgs(argc, argv);
    ViewerState s;
    if (!o.offscreen && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
      std::fprintf(stderr, "prtlight_viewer: error: no display (DISPLAY is not set); run it under "
                           "X or xvfb-run, or pass --offscreen --screenshot OUT.png\n");
      return 1;
    }
    initState(s, o);
    if (o.offscreen) return runOffscreen(s, o);

    glfwSetErrorCallback([](int, const char* what) { std::fprintf(stderr, "GLFW: %s\n", what); });
    if (!glfwInit()) throw Error("cannot open the display (glfwInit failed); try --offscreen");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, "prtlight viewer", nullptr, nullptr);
    if (!window) {
      glfwTerminate();
      throw Error("cannot create a GL 4.5 core window");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(0);
    auto context = gl::useHostContext(reinterpret_cast<gl::ProcAddressFn>(glfwGetProcAddress));
    int exitCode = 0;
    {
      gl::Renderer renderer(*context);
      IMGUI_CHECKVERSION();
      ImGui::CreateContext();
      ImGui::GetIO().IniFilename = nullptr;
      ImGui_ImplGlfw_InitForOpenGL(window, true);
      ImGui_ImplOpenGL3_Init("#version 450 core");
      double frameMs = 0.0, totalMs = 0.0;
      int framesDrawn = 0, framesTimed = 0;
      double lastX = 0, lastY = 0;
      std::optional<std::vector<glm::vec4>> uploadedGeometry;
      std::uint64_t uploadedSurfaces = 0;
      GLuint baselineTexture = 0, baselineFramebuffer = 0; // --present readback
      if (o.readbackBaseline) {
        glCreateTextures(GL_TEXTURE_2D, 1, &baselineTexture);
        glTextureStorage2D(baselineTexture, 1, GL_RGBA8, o.width,
                           o.height); // sRGB bytes as they are
        glCreateFramebuffers(1, &baselineFramebuffer);
        glNamedFramebufferTexture(baselineFramebuffer, GL_COLOR_ATTACHMENT0, baselineTexture, 0);
      }
      for (int frame = 0; !glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames);
           ++frame) {
        const auto t0 = std::chrono::steady_clock::now();
        glfwPollEvents();
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        const ImGuiIO& io = ImGui::GetIO();
        double x, y;
        glfwGetCursorPos(window, &x, &y);
        if (!io.WantCaptureMouse) {
          if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
            s.orbitYaw -= float(x - lastX) * 0.01f;
            s.orbitPitch = std::clamp(s.orbitPitch + float(y - lastY) * 0.01f, -1.5f, 1.5f);
          }
          s.orbitDistance =
              std::clamp(s.orbitDistance * std::exp(-0.1f * io.MouseWheel), 0.2f, 100.0f);
        }
        lastX = x, lastY = y;
        if (!o.hideUi) controls(s, frameMs);
        const Scene scene = sceneFor(s);
        // Meshes go to the GPU only when the geometry changed (the light spheres moved, resized,
        // came or went); other frames update the lighting alone.
        const std::vector<glm::vec4> geometry = sphereGeometry(s);
        if (o.readbackBaseline) {
          renderer.setScene(shownScene(s, scene));
          const Image frameImage = renderer.renderFrame(o.width, o.height);
          const std::vector<unsigned char> px = toSrgb8(frameImage, s.exposure);
          glBindFramebuffer(GL_FRAMEBUFFER, 0);
          glTextureSubImage2D(baselineTexture, 0, 0, 0, o.width, o.height, GL_RGBA,
                              GL_UNSIGNED_BYTE, px.data());
          // The image's first row is the top: flip it into GL's bottom-up window.
          glBlitNamedFramebuffer(baselineFramebuffer, 0, 0, o.height, o.width, 0, 0, 0, o.width,
                                 o.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        } else if (!uploadedGeometry || geometry != *uploadedGeometry) {
          renderer.setScene(shownScene(s, scene));
          uploadedGeometry = geometry;
          uploadedSurfaces = surfaceKey(s);
        } else {
          renderer.setLighting(shownScene(s, scene));
          if (uploadedSurfaces != surfaceKey(s)) { // relit, or switched on or off
            for (std::size_t i = 0; i < s.base.meshes.size(); ++i)
              renderer.setVertexRadiance(i, scene.meshes[i].vertexRadiance,
                                         scene.meshes[i].vertexRadiancePerAlbedo);
            uploadedSurfaces = surfaceKey(s);
          }
        }
        // Straight into the window: no readback, no re-upload; exposure and sRGB in the shader.
        if (!o.readbackBaseline) renderer.draw({0, o.width, o.height, true, std::exp2(s.exposure)});
        if (s.probeView) drawProbeView(buildProbeOverlay(s, scene, o.width, o.height));
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (o.frames > 0 && frame == o.frames - 1 && !o.screenshot.empty()) {
          // What the window shows (the UI too, unless --hide-ui).
          std::vector<unsigned char> screen(std::size_t(o.width) * o.height * 4);
          glPixelStorei(GL_PACK_ALIGNMENT, 1);
          glReadBuffer(GL_BACK);
          glReadPixels(0, 0, o.width, o.height, GL_RGBA, GL_UNSIGNED_BYTE, screen.data());
          io::saveImage(o.screenshot, fromRgba8(screen, o.width, o.height, true));
        }
        glfwSwapBuffers(window);
        frameMs =
            1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        // Timed: every frame but the first (shader compiles) and the screenshot's (readback).
        const bool shot = o.frames > 0 && frame == o.frames - 1 && !o.screenshot.empty();
        if (framesDrawn++ > 0 && !shot) totalMs += frameMs, ++framesTimed;
      }
      if (o.frames > 0 && framesTimed > 0)
        std::printf("prtlight_viewer: %d window frame(s) at %dx%d, %.2f ms each (%d timed)\n",
                    framesDrawn, o.width, o.height, totalMs / framesTimed, framesTimed);
      glDeleteFramebuffers(1, &baselineFramebuffer);
      glDeleteTextures(1, &baselineTexture);
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    glfwDestroyWindow(window);
    glfwTerminate();
    return exitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prtlight_viewer: error: %s\n", e.what());
    return 1;
  }
}
