// Frame times of the GL renderer (OSMesa, EGL/llvmpipe) and the CPU reference on the same scenes,
// in one run. Scenes come from tests/scenes (PRTLIGHT_BENCH_SCENES).
#include "gl/internal/renderer_internals.hpp"
#include <prtlight/bake/bake.hpp>
#include <prtlight/bake/moving_lights.hpp>
#include <prtlight/bake/transfer.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/lighting.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/gpu/shading_blocks.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/volume/transfer_volume.hpp>
#include <prtlight/volume/volume.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include <benchmark/benchmark.h>
#include <glad/gl.h>
#include <tbb/global_control.h>

using namespace prtlight;

namespace {

const std::string kScenes = PRTLIGHT_BENCH_SCENES;

const Scene& bunny() {
  static const Scene s = io::loadScene(kScenes + "/bunny.json");
  return s;
}

// A sphere that fills most of a 512x512 frame, lit by k spherical lights.
Scene lightsScene(int k) {
  Scene s;
  s.camera.position = {0, 0, 2.2f};
  s.meshes.push_back(makeSphere(glm::vec3(0), 1.0f, 128));
  for (int i = 0; i < k; ++i) {
    const float a = 6.2831853f * float(i) / float(k);
    s.sphericalLights.push_back(
        {glm::vec3(2.0f * std::cos(a), 1.0f, 2.0f * std::sin(a) + 1.0f), 0.2f, glm::vec3(5.0f)});
  }
  return s;
}

gl::Context* context(gl::Backend b) {
  static std::unique_ptr<gl::Context> osmesa, egl;
  auto& slot = b == gl::Backend::OSMesa ? osmesa : egl;
  if (!slot) {
    try {
      slot = gl::createContext(b);
    } catch (const Error&) {
      return nullptr;
    }
  }
  return slot.get();
}

void glFrame(benchmark::State& state, gl::Backend backend, const Scene& scene) {
  gl::Context* ctx = context(backend);
  if (!ctx) {
    state.SkipWithError("no such GL backend here");
    return;
  }
  gl::Renderer r(*ctx);
  r.setScene(scene);
  for (auto _ : state) benchmark::DoNotOptimize(r.renderFrame(512, 512));
  state.SetLabel(ctx->description());
}

void BM_BunnyOSMesa(benchmark::State& state) {
  glFrame(state, gl::Backend::OSMesa, bunny());
}
void BM_BunnyEgl(benchmark::State& state) {
  glFrame(state, gl::Backend::Egl, bunny());
}
void BM_BunnyCpuRef(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(cpu_ref::render(bunny(), 512, 512));
}
// The per-pixel volume lookup (3D texture, order 3 with gradients: 27 trilinear fetches and
// 9 x 4 multiply-adds per pixel): the bunny with and without it, in the same run; the difference
// divided by the covered pixels (state label) is the GPU lookup cost per pixel.
void BM_BunnyVolumeOSMesa(benchmark::State& state) {
  Scene s = bunny();
  if (state.range(0)) {
    VolumeGrid g;
    g.boundsMin = glm::dvec3(-1.5);
    g.boundsMax = glm::dvec3(1.5);
    g.dims = {8, 8, 8};
    auto v = std::make_shared<RadianceVolume>(g, true);
    for (std::size_t p = 0; p < g.probeCount(); ++p)
      v->setProbe(p, sphereLight(3, {1.8, 1.5, 1.8}, 0.2, g.probePosition(p), {12, 5, 4}));
    gradientsFromNeighbours(*v);
    s.lightingVolume = v;
  }
  auto ctx = gl::createContext(gl::Backend::OSMesa);
  gl::Renderer r(*ctx);
  r.setScene(s);
  for (auto _ : state) benchmark::DoNotOptimize(r.renderFrame(512, 512));
  const Image img = cpu_ref::render(s, 512, 512);
  std::size_t covered = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    covered += img.rgb[i] + img.rgb[i + 1] + img.rgb[i + 2] > 0;
  state.SetLabel(std::to_string(covered) + " covered pixels");
}
BENCHMARK(BM_BunnyVolumeOSMesa)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_BunnyOSMesa)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BunnyEgl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BunnyCpuRef)->Unit(benchmark::kMillisecond)->UseRealTime();

double coveredPixels(const Scene& s) {
  const cpu_ref::GBuffer g = cpu_ref::rasterize(s, 512, 512);
  return double(std::count_if(g.material.begin(), g.material.end(), [](int m) { return m >= 0; }));
}

void BM_LightsOSMesa(benchmark::State& state) {
  const Scene s = lightsScene(int(state.range(0)));
  glFrame(state, gl::Backend::OSMesa, s);
  state.counters["covered_px"] = coveredPixels(s);
}
void BM_LightsCpuRef(benchmark::State& state) {
  const Scene s = lightsScene(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cpu_ref::render(s, 512, 512));
  state.counters["covered_px"] = coveredPixels(s);
}
BENCHMARK(BM_LightsOSMesa)
    ->Arg(0)
    ->Arg(1)
    ->Arg(4)
    ->Arg(16)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_LightsCpuRef)
    ->Arg(0)
    ->Arg(1)
    ->Arg(4)
    ->Arg(16)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_UploadBlocksOSMesa(benchmark::State& state) {
  gl::Context* ctx = context(gl::Backend::OSMesa);
  gl::Renderer r(*ctx);
  const Scene s = lightsScene(16);
  const ShadingBlocks blocks = makeShadingBlocks(s);
  for (auto _ : state) gl::RendererInternals::uploadBlocks(r, blocks);
  state.SetBytesProcessed(state.iterations() * (sizeof blocks.lights + sizeof blocks.environment +
                                                sizeof blocks.probes));
}
BENCHMARK(BM_UploadBlocksOSMesa)->Unit(benchmark::kMicrosecond);

void BM_MakeBlocks(benchmark::State& state) {
  Scene s = lightsScene(16);
  s.environment = hemisphereLight(3, glm::dvec3(0, 1, 0), glm::dvec3(1), glm::dvec3(0.2));
  for (auto _ : state) benchmark::DoNotOptimize(makeShadingBlocks(s));
}
BENCHMARK(BM_MakeBlocks)->Unit(benchmark::kMicrosecond);

// gl::Lighting's CPU cost per frame for a host that calls update(scene) every frame (issue 17's
// target: <= 2 us when nothing changed): /0 nothing changed (blocks built and compared, nothing
// sent), /1 all 16 lights move every frame (the lights block sent).
void BM_LightingUpdateOSMesa(benchmark::State& state) {
  gl::Context* ctx = context(gl::Backend::OSMesa);
  gl::Lighting lighting(*ctx);
  Scene s = lightsScene(16);
  s.environment = hemisphereLight(3, glm::dvec3(0, 1, 0), glm::dvec3(1), glm::dvec3(0.2));
  lighting.update(s);
  const bool move = state.range(0) == 1;
  std::size_t bytes = 0;
  float step = 0.01f;
  for (auto _ : state) {
    if (move) {
      for (auto& l : s.sphericalLights) l.position.y += step;
      step = -step;
    }
    bytes += lighting.update(s).bytes;
  }
  state.counters["bytes_per_frame"] = double(bytes) / double(state.iterations());
}
BENCHMARK(BM_LightingUpdateOSMesa)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// --- radiance volumes ----------------------------------------------------------------------------

void BM_VolumeLookup(benchmark::State& state) {
  VolumeGrid g;
  g.boundsMin = glm::dvec3(-1.0);
  g.boundsMax = glm::dvec3(1.0);
  g.dims = {16, 16, 16};
  RadianceVolume v(g, true);
  for (std::size_t i = 0; i < v.coeffs.size(); ++i) v.coeffs[i] = float(i % 7) * 0.1f;
  for (std::size_t i = 0; i < v.gradients.size(); ++i) v.gradients[i] = float(i % 5) * 0.01f;
  const LookupMode mode = state.range(0) ? LookupMode::Gradient : LookupMode::Trilinear;
  float out[27];
  std::size_t k = 0;
  for (auto _ : state) {
    const double t = double(k++ % 1000) / 1000.0;
    lookup(v, glm::dvec3(-0.9 + 1.8 * t, 0.3 - 0.5 * t, 0.7 * t), mode, out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_VolumeLookup)->Arg(0)->Arg(1);

// Probes per second: room (a box) + bunny, one spherical light and a sky, order 3, 6 x 32^2 rays
// per probe, 0 bounces, both cores.
void BM_BakeRate(benchmark::State& state) {
  Scene s = bunny();
  s.meshes.push_back(makeSphere(glm::vec3(0), 3.0f, 32)); // the room: seen from inside
  for (auto& i : s.meshes.back().normals) i = -i;
  for (std::size_t i = 0; i < s.meshes.back().indices.size(); i += 3)
    std::swap(s.meshes.back().indices[i + 1], s.meshes.back().indices[i + 2]);
  bake::BakeSettings settings;
  settings.grid.boundsMin = glm::dvec3(-1.5);
  settings.grid.boundsMax = glm::dvec3(1.5);
  settings.grid.dims = {8, 8, 8};
  settings.faceSize = 32;
  settings.bounces = int(state.range(0));
  settings.raysPerTexel = int(state.range(1)); // 0: texel centres; 4: the default jitter
  for (auto _ : state)
    benchmark::DoNotOptimize(bake::bakeVolume(s, settings, 0, settings.grid.probeCount()));
  state.SetItemsProcessed(state.iterations() * settings.grid.probeCount());
}
BENCHMARK(BM_BakeRate)
    ->ArgsProduct({{0, 1}, {0, 4}})
    ->ArgNames({"bounces", "rays_per_texel"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// --- the GPU check (scripts/gpu-check.sh) ------------------------------------------------------
// On the backend PRTLIGHT_GL names (egl-gpu there; any backend works, e.g. egl for llvmpipe).
// Frames include the RGBA32F readback: the renderer has no draw-only path yet (issue 17).

gl::Context* envContext() {
  static std::unique_ptr<gl::Context> ctx;
  static bool tried = false;
  if (!tried) {
    tried = true;
    try {
      ctx = gl::createContext(gl::Backend::Auto);
    } catch (const Error&) {
    }
  }
  return ctx.get();
}

// The bunny with 16 spherical lights around it and, with range(0) = 1, the per-pixel volume
// lookup (order 3 with gradients), at 1920x1080.
Scene gpuCheckScene(bool withVolume) {
  Scene s = bunny();
  s.sphericalLights.clear();
  for (int i = 0; i < 16; ++i) {
    const float a = 6.2831853f * float(i) / 16.0f;
    s.sphericalLights.push_back(
        {glm::vec3(1.6f * std::cos(a), 0.6f + 0.1f * float(i % 4), 1.6f * std::sin(a)), 0.1f,
         glm::vec3(2.0f)});
  }
  if (withVolume) {
    VolumeGrid g;
    g.boundsMin = glm::dvec3(-1.5);
    g.boundsMax = glm::dvec3(1.5);
    g.dims = {8, 8, 8};
    auto v = std::make_shared<RadianceVolume>(g, true);
    for (std::size_t p = 0; p < g.probeCount(); ++p)
      v->setProbe(p, sphereLight(3, {1.8, 1.5, 1.8}, 0.2, g.probePosition(p), {12, 5, 4}));
    gradientsFromNeighbours(*v);
    s.lightingVolume = v;
  }
  return s;
}

void BM_GpuCheckFrame(benchmark::State& state) {
  gl::Context* ctx = envContext();
  if (!ctx) {
    state.SkipWithError("no GL context for PRTLIGHT_GL");
    return;
  }
  gl::Renderer r(*ctx);
  r.setScene(gpuCheckScene(state.range(0) != 0));
  for (auto _ : state) benchmark::DoNotOptimize(r.renderFrame(1920, 1080));
  state.SetLabel(ctx->description() + (ctx->isHardware() ? " (hardware)" : " (software)"));
}
BENCHMARK(BM_GpuCheckFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Pixels the bunny covers at 1920x1080 (from cpu_ref's image): the divisor that turns the
// frame-time difference with and without the volume into a lookup cost per pixel.
void BM_GpuCheckCoveredPixels(benchmark::State& state) {
  std::size_t covered = 0;
  for (auto _ : state) {
    const Image img = cpu_ref::render(gpuCheckScene(false), 1920, 1080);
    covered = 0;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3)
      covered += img.rgb[i] + img.rgb[i + 1] + img.rgb[i + 2] > 0;
  }
  state.counters["covered_pixels"] = double(covered);
}
BENCHMARK(BM_GpuCheckCoveredPixels)->Iterations(1)->Unit(benchmark::kMillisecond);

// GPU cube capture + projection: probes per second, order 3, 6 x 32^2 texels.
void BM_GpuCheckBake(benchmark::State& state) {
  gl::Context* ctx = envContext();
  if (!ctx) {
    state.SkipWithError("no GL context for PRTLIGHT_GL");
    return;
  }
  Scene s = bunny();
  s.meshes.push_back(makeSphere(glm::vec3(0), 3.0f, 32));
  for (auto& i : s.meshes.back().normals) i = -i;
  for (std::size_t i = 0; i < s.meshes.back().indices.size(); i += 3)
    std::swap(s.meshes.back().indices[i + 1], s.meshes.back().indices[i + 2]);
  gl::Renderer r(*ctx);
  VolumeGrid g;
  g.boundsMin = glm::dvec3(-1.5);
  g.boundsMax = glm::dvec3(1.5);
  g.dims = {4, 4, 4};
  r.setScene(gl::captureScene(s));
  for (auto _ : state)
    for (std::size_t p = 0; p < g.probeCount(); ++p)
      benchmark::DoNotOptimize(gl::captureRadianceAt(r, glm::vec3(g.probePosition(p)), 3, 32));
  state.SetItemsProcessed(state.iterations() * g.probeCount());
  state.SetLabel(ctx->description());
}
BENCHMARK(BM_GpuCheckBake)->Unit(benchmark::kMillisecond)->UseRealTime();

// The GL capture path on the same room + bunny (one bounce is what it renders: surfaces lit
// directly), 64 probes per iteration, 6 x 32^2 texels each, on OSMesa/llvmpipe.
void BM_BakeRateGl(benchmark::State& state) {
  Scene s = bunny();
  s.meshes.push_back(makeSphere(glm::vec3(0), 3.0f, 32));
  for (auto& i : s.meshes.back().normals) i = -i;
  for (std::size_t i = 0; i < s.meshes.back().indices.size(); i += 3)
    std::swap(s.meshes.back().indices[i + 1], s.meshes.back().indices[i + 2]);
  auto ctx = gl::createContext(gl::Backend::OSMesa);
  gl::Renderer r(*ctx);
  VolumeGrid g;
  g.boundsMin = glm::dvec3(-1.5);
  g.boundsMax = glm::dvec3(1.5);
  g.dims = {4, 4, 4};
  r.setScene(gl::captureScene(s));
  for (auto _ : state)
    for (std::size_t p = 0; p < g.probeCount(); ++p)
      benchmark::DoNotOptimize(gl::captureRadianceAt(r, glm::vec3(g.probePosition(p)), 3, 32));
  state.SetItemsProcessed(state.iterations() * g.probeCount());
}
BENCHMARK(BM_BakeRateGl)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- shadowed relighting (bake/transfer.hpp) ---------------------------------------------------

// Transfer of every bunny vertex (34,835), face 16, SH order 10; made once for all cases.
const bake::VertexTransfer& bunnyTransfer() {
  static const bake::VertexTransfer t = [] {
    const Scene& s = bunny();
    const bake::RayScene rays(s);
    bake::TransferSettings ts;
    ts.shOrder = 10;
    ts.faceSize = 16;
    return bake::computeTransfer(rays, s.meshes[0].positions, s.meshes[0].normals, ts);
  }();
  return t;
}

// One frame's relighting of the whole bunny: SH dot products of order^2 terms per vertex.
void BM_RelightSh(benchmark::State& state) {
  const bake::VertexTransfer& t = bunnyTransfer();
  const int order = int(state.range(0));
  ShRgb light(order);
  for (std::size_t i = 0; i < light.coeffs.size(); ++i)
    light.coeffs[i] = glm::dvec3(1.0 / double(i + 1));
  for (auto _ : state) benchmark::DoNotOptimize(bake::relightSh(t, light));
  state.SetItemsProcessed(state.iterations() * std::int64_t(t.vertexCount));
}
BENCHMARK(BM_RelightSh)->Arg(3)->Arg(10)->Unit(benchmark::kMillisecond);

// The same in Haar: a sparse dot product over the light's K kept terms per vertex.
void BM_RelightHaar(benchmark::State& state) {
  const bake::VertexTransfer& t = bunnyTransfer();
  const CubeMap sky = cubeMapFromFunction(16, [](const glm::dvec3& d) {
    return glm::dvec3(0.2 + std::pow(std::max(0.0, d.y), 30.0) * 50.0, 0.3, 0.4 + 0.1 * d.x);
  });
  const bake::SparseHaarLight light = bake::sparseHaarLight(sky, std::size_t(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(bake::relightHaar(t, light));
  state.SetItemsProcessed(state.iterations() * std::int64_t(t.vertexCount));
}
BENCHMARK(BM_RelightHaar)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// A transfer volume of random values (the product's cost does not depend on them), order 3 from
// an order-3 sky.
TransferVolume randomTransfer(glm::ivec3 dims, bool gradients) {
  TransferVolume t;
  t.grid.dims = dims;
  t.grid.order = 3;
  t.skyOrder = 3;
  t.hasGradients = gradients;
  const std::size_t probes = t.grid.probeCount(), rows = t.rowsPerProbe();
  std::uint32_t state = 1;
  auto next = [&] { return float((state = state * 1664525u + 1013904223u) >> 8) * 0x1.0p-24f; };
  t.constant.resize(probes * rows);
  for (float& f : t.constant) f = next();
  t.transfer.resize(probes * rows * t.skyCoeffs());
  for (float& f : t.transfer) f = next();
  t.valid.assign(probes, 1);
  return t;
}

// One frame's relight of a transfer volume (issue 18's figures): 384 probes (8 x 8 x 6) on one
// core, 32^3 on both; with and without the gradients' rows.
void BM_RelightTransferVolume(benchmark::State& state) {
  const int side = int(state.range(0));
  const bool gradients = state.range(1) != 0;
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(state.range(2)));
  const TransferVolume t =
      randomTransfer(side == 8 ? glm::ivec3(8, 8, 6) : glm::ivec3(side), gradients);
  ShRgb sky(3);
  for (std::size_t i = 0; i < sky.coeffs.size(); ++i)
    sky.coeffs[i] = glm::dvec3(1.0 / double(i + 1));
  RadianceVolume out;
  relight(t, sky, out);
  for (auto _ : state) {
    relight(t, sky, out);
    benchmark::DoNotOptimize(out.coeffs.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(t.grid.probeCount()));
}
BENCHMARK(BM_RelightTransferVolume)
    ->Args({8, 0, 1})
    ->Args({8, 1, 1})
    ->Args({32, 0, 1})
    ->Args({32, 0, 2})
    ->Args({32, 1, 2})
    ->ArgNames({"side", "gradients", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// The same relight on the GPU (gl::Lighting::relight, a compute shader writing the volume's 3D
// texture, gradients included as the texture always holds them), 32^3 probes, shading order 3,
// until glFinish returns; the context is OSMesa (llvmpipe) or EGL (arg 1: a GPU when one is
// there, else skipped).
void BM_RelightTransferVolumeGl(benchmark::State& state) {
  gl::Context* ctx = context(state.range(0) ? gl::Backend::EglGpu : gl::Backend::OSMesa);
  if (!ctx) {
    state.SkipWithError("no such context here");
    return;
  }
  auto t = std::make_shared<TransferVolume>(randomTransfer(glm::ivec3(32), true));
  gl::Lighting lighting(*ctx);
  lighting.updateTransfer(t, 3);
  ShRgb sky(3);
  for (std::size_t i = 0; i < sky.coeffs.size(); ++i)
    sky.coeffs[i] = glm::dvec3(1.0 / double(i + 1));
  lighting.relight(sky);
  glFinish();
  for (auto _ : state) {
    lighting.relight(sky);
    glFinish();
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(t->grid.probeCount()));
}
BENCHMARK(BM_RelightTransferVolumeGl)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Moving lights (issue 18): one refresh of every probe of an 8^3 grid in the room + bunny of
// BM_BakeRate, for 1 and 4 spherical lights, 64 shadow rays per probe and light, gradients, and
// the sky each light hides (order 3); items are probe-light pairs. Both cores.
void BM_MovingLightUpdate(benchmark::State& state) {
  Scene s = bunny();
  s.meshes.push_back(makeSphere(glm::vec3(0), 3.0f, 32));
  for (auto& i : s.meshes.back().normals) i = -i;
  for (std::size_t i = 0; i < s.meshes.back().indices.size(); i += 3)
    std::swap(s.meshes.back().indices[i + 1], s.meshes.back().indices[i + 2]);
  VolumeGrid grid;
  grid.boundsMin = glm::dvec3(-1.5);
  grid.boundsMax = glm::dvec3(1.5);
  grid.dims = {8, 8, 8};
  grid.order = 3;
  bake::MovingLightProbes moving(s, grid, 64, true, 3);
  std::vector<SphericalLightSource> lights;
  for (int k = 0; k < int(state.range(0)); ++k)
    lights.push_back(
        {glm::vec3(1.2f * std::cos(1.5f * float(k)), 1.0f, 1.2f * std::sin(1.5f * float(k))), 0.1f,
         glm::vec3(20.0f)});
  moving.setLights(lights);
  for (auto _ : state) moving.updateAll();
  state.SetItemsProcessed(state.iterations() * std::int64_t(grid.probeCount()) * state.range(0));
}
BENCHMARK(BM_MovingLightUpdate)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

// A transfer bake against a radiance bake of the same grid, in one run: the room with a skylight,
// 4^3 probes at order 3, face 16, one bounce, analytic gradients; arg 0 radiance, 1 transfer
// (sky order 3).
void BM_TransferBakeCost(benchmark::State& state) {
  Scene room = bunny();
  room.meshes.push_back(makeSphere(glm::vec3(0), 3.0f, 32));
  for (auto& i : room.meshes.back().normals) i = -i;
  for (std::size_t i = 0; i < room.meshes.back().indices.size(); i += 3)
    std::swap(room.meshes.back().indices[i + 1], room.meshes.back().indices[i + 2]);
  room.environment = ShRgb(3);
  room.environment.coeffs[0] = glm::dvec3(3.0);
  bake::BakeSettings settings;
  settings.grid.boundsMin = glm::dvec3(-1.5);
  settings.grid.boundsMax = glm::dvec3(1.5);
  settings.grid.dims = {4, 4, 4};
  settings.faceSize = 16;
  settings.bounces = 1;
  settings.analyticGradients = true;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(bake::bakeVolume(room, settings, 0, settings.grid.probeCount()));
    else
      benchmark::DoNotOptimize(bake::bakeTransferVolume(room, settings, 3));
  }
  state.SetItemsProcessed(state.iterations() * settings.grid.probeCount());
}
BENCHMARK(BM_TransferBakeCost)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
