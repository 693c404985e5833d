// Google Benchmark programs for the figures in docs/benchmarks.md. The prtlight-only figures; the
// side-by-side ratios to DirectXMath, google/spherical-harmonics and three.js come from the peer
// harness (docs/benchmarks.md, "Side by side"), which needs their sources and stays outside.
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <random>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

using namespace prtlight;

namespace {

std::vector<glm::vec3> directions(std::size_t n) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> d(n);
  for (auto& v : d) v = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
  return d;
}

std::vector<glm::mat3> rotations(std::size_t n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> a(-3.1f, 3.1f);
  std::vector<glm::mat3> r(n);
  const auto d = directions(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = glm::mat3(glm::rotate(glm::mat4(1.0f), a(rng), d[i]));
  return r;
}

// --- basis -------------------------------------------------------------------------------------

void BM_BasisUnrolled(benchmark::State& state) {
  const int order = int(state.range(0));
  void (*eval)(const glm::vec3&, float*) = order == 3 ? evalBasis3 : evalBasis5;
  const auto dirs = directions(1024);
  float out[25];
  std::size_t i = 0;
  for (auto _ : state) {
    eval(dirs[i++ & 1023], out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BasisUnrolled)->Arg(3)->Arg(5);

// Like for like with the unrolled forms: the general recurrence (any order), float, no allocation.
void BM_BasisGeneral(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto dirs = directions(1024);
  float out[25];
  std::size_t i = 0;
  for (auto _ : state) {
    evalBasis(order, dirs[i++ & 1023], out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BasisGeneral)->Arg(3)->Arg(5);

void BM_BasisBatch(benchmark::State& state) {
  const int order = int(state.range(0));
  constexpr std::size_t n = 4096;
  const auto dirs = directions(n);
  std::vector<float> x(n), y(n), z(n), out(n * order * order);
  for (std::size_t i = 0; i < n; ++i) x[i] = dirs[i].x, y[i] = dirs[i].y, z[i] = dirs[i].z;
  for (auto _ : state) {
    evalBasisBatch(order, n, x.data(), y.data(), z.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_BasisBatch)->Arg(3)->Arg(5);

// --- rotation ----------------------------------------------------------------------------------

void BM_RotateFast(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto rots = rotations(256);
  // Input and output a cache line apart at least: with the two 36-byte vectors next to each other
  // on the heap, the masked load of the input overlapped the previous call's masked store and
  // waited for it (order 3: 21 ns against 12).
  alignas(64) float in[64], out[64];
  std::fill(in, in + 64, 0.5f);
  std::size_t i = 0;
  for (auto _ : state) {
    rotateCoeffs(order, rots[i++ & 255], in, out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RotateFast)->Arg(3)->Arg(5)->Arg(8);

// The matrix path (double, allocating): ShRotation for callers that apply one rotation many times.
void BM_RotateMatrixIR(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto rots = rotations(256);
  std::vector<double> in(order * order, 0.5), out(order * order);
  std::size_t i = 0;
  for (auto _ : state) {
    const ShRotation r = ShRotation::fromMatrix(order, glm::dmat3(rots[i++ & 255]));
    r.apply(in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RotateMatrixIR)->Arg(3)->Arg(5)->Arg(8);

// Fused RGB: one set-up, three channels (the RGB row against 3 x XMSHRotate).
void BM_RotateRgbFused(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto rots = rotations(256);
  std::vector<glm::vec3> in(order * order, glm::vec3(0.5f)), out(order * order);
  std::size_t i = 0;
  for (auto _ : state) {
    rotateCoeffs(order, rots[i++ & 255], in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RotateRgbFused)->Arg(3)->Arg(5)->Arg(8);

// The checked double API: validation, one allocation, the fused double path.
void BM_RotateShRgb(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto rots = rotations(256);
  ShRgb in(order);
  for (auto& c : in.coeffs) c = glm::dvec3(0.5);
  std::size_t i = 0;
  for (auto _ : state) {
    ShRgb out = rotate(in, glm::dmat3(rots[i++ & 255]));
    benchmark::DoNotOptimize(out.coeffs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RotateShRgb)->Arg(3)->Arg(5)->Arg(8);

// --- disc and spherical lights -----------------------------------------------------------------

void BM_DiscLightFast(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto dirs = directions(1024);
  glm::vec3 out[25];
  std::size_t i = 0;
  for (auto _ : state) {
    discLightFast(order, dirs[i++ & 1023], 0.3f, glm::vec3(1, 2, 3), out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DiscLightFast)->Arg(3)->Arg(5);

void BM_SphereLightFast(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto dirs = directions(1024);
  glm::vec3 out[25];
  std::size_t i = 0;
  for (auto _ : state) {
    sphereLightFast(order, 4.0f * dirs[i++ & 1023], 0.5f, glm::vec3(0.0f), glm::vec3(1, 2, 3), out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SphereLightFast)->Arg(3)->Arg(5);

// The checked double API (asin, allocation, validation): reported beside, not as a baseline.
void BM_SphereLightDouble(benchmark::State& state) {
  const int order = int(state.range(0));
  const auto dirs = directions(1024);
  std::size_t i = 0;
  for (auto _ : state) {
    ShRgb l = sphereLight(order, 4.0 * glm::dvec3(dirs[i++ & 1023]), 0.5, glm::dvec3(0.0),
                          glm::dvec3(1, 2, 3));
    benchmark::DoNotOptimize(l.coeffs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SphereLightDouble)->Arg(3)->Arg(5);

// --- environment maps (one thread) -------------------------------------------------------------

glm::dvec3 testRadiance(const glm::dvec3& d) {
  return glm::dvec3(1.0 + d.x, 2.0 + d.y * d.z, 1.5 - d.y);
}

void BM_ProjectCube(benchmark::State& state) {
  const int order = int(state.range(0));
  const CubeMap cube = cubeMapFromFunction(128, testRadiance);
  ProjectOptions one;
  one.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(projectCubeMap(cube, order, one));
  state.SetItemsProcessed(state.iterations() * 6 * 128 * 128);
}
BENCHMARK(BM_ProjectCube)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);

// Both cores (the default options: every thread oneTBB has), wall time.
void BM_ProjectCubeAllThreads(benchmark::State& state) {
  const int order = int(state.range(0));
  const CubeMap cube = cubeMapFromFunction(128, testRadiance);
  for (auto _ : state) benchmark::DoNotOptimize(projectCubeMap(cube, order));
  state.SetItemsProcessed(state.iterations() * 6 * 128 * 128);
}
BENCHMARK(BM_ProjectCubeAllThreads)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ProjectCubeReference(benchmark::State& state) {
  const int order = int(state.range(0));
  const CubeMap cube = cubeMapFromFunction(128, testRadiance);
  for (auto _ : state) benchmark::DoNotOptimize(projectCubeMapReference(cube, order));
  state.SetItemsProcessed(state.iterations() * 6 * 128 * 128);
}
BENCHMARK(BM_ProjectCubeReference)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_ProjectLatLong(benchmark::State& state) {
  const int order = int(state.range(0));
  const Image map = latLongFromFunction(512, 256, testRadiance);
  ProjectOptions one;
  one.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(projectLatLong(map, order, one));
  state.SetItemsProcessed(state.iterations() * 512 * 256);
}
BENCHMARK(BM_ProjectLatLong)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);

void BM_ProjectLatLongAllThreads(benchmark::State& state) {
  const int order = int(state.range(0));
  const Image map = latLongFromFunction(512, 256, testRadiance);
  for (auto _ : state) benchmark::DoNotOptimize(projectLatLong(map, order));
  state.SetItemsProcessed(state.iterations() * 512 * 256);
}
BENCHMARK(BM_ProjectLatLongAllThreads)
    ->Arg(3)
    ->Arg(5)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_ProjectLatLongReference(benchmark::State& state) {
  const int order = int(state.range(0));
  const Image map = latLongFromFunction(512, 256, testRadiance);
  for (auto _ : state) benchmark::DoNotOptimize(projectLatLongReference(map, order));
  state.SetItemsProcessed(state.iterations() * 512 * 256);
}
BENCHMARK(BM_ProjectLatLongReference)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

// --- Haar ----------------------------------------------------------------------------------------

void BM_HaarTransformSelect(benchmark::State& state) {
  const CubeMap cube = cubeMapFromFunction(64, [](const glm::dvec3& d) {
    return glm::dvec3(1.0 + 100.0 * std::pow(std::max(0.0, d.x), 200.0), 1.0 + d.y,
                      1.0 + d.z * d.z);
  });
  const std::size_t keep = std::size_t(state.range(0));
  for (auto _ : state) {
    HaarCube h = haarTransform(cube);
    benchmark::DoNotOptimize(keepLargest(h, keep));
  }
}
BENCHMARK(BM_HaarTransformSelect)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
