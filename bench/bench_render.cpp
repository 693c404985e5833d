// Frame times of the GL renderer (OSMesa, EGL/llvmpipe) and the CPU reference on the same scenes,
// in one run. Scenes come from tests/scenes (PRTLIGHT_BENCH_SCENES).
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/error.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/scene_io.hpp>
#include <prtlight/lights.hpp>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include <benchmark/benchmark.h>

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
  for (auto _ : state) r.uploadBlocks(blocks);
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

} // namespace

BENCHMARK_MAIN();
