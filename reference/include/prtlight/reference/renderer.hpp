#pragma once
// The reference renderer: exit radiance of a Scene by Monte Carlo integration of the light itself,
// in double precision. It shares no code with the SH path (no ShadingBlocks, no SH of the lights,
// no bake): the environment is sampled from its full-resolution map (luminance importance
// sampling with the cosine or uniform strategy, balance heuristic), spherical lights and discs are
// sampled over their solid angle with shadow rays to the light itself, emissive surfaces are hit
// by rays, and interreflections are path traced with the albedos (Embree rays). Primary hits come
// from cpu_ref's rasteriser, so silhouettes match the SH renderers pixel for pixel.
//
// Units and conventions are docs/conventions.md's: E(n) = integral L(w) max(0, n.w) dw, a white
// Lambertian surface has exit radiance E / pi, plus its emission. Probe samples, lighting volumes
// and per-vertex radiance are not light and are ignored.
#include <cstdint>
#include <functional>
#include <memory>

#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/scene/scene.hpp>

namespace prtlight::reference {

enum class Mode {
  Unshadowed, // no visibility, no interreflection: what the SH renderers model
  Full,       // shadow rays and interreflections
};

struct Settings {
  Mode mode = Mode::Full;
  int samplesPerPixel = 64;
  // Full: the most surface reflections along a path, the one the camera sees included. 1 is
  // direct light (sky, lights, emitters seen by the surface); N gives a furnace L (1 + ... +
  // rho^N).
  int bounces = 1;
  // > 0 weighs the light arriving at the shaded point by the clamped cosine truncated to bands
  // l < bandLimit instead of the clamped cosine. By Funk-Hecke that is exactly what an
  // order-bandLimit SH renderer computes from that light's SH: unshadowed, the two then differ by
  // noise alone; in full mode it is the order-N irradiance of the true incident light at the
  // point (a perfect probe there), the error floor of any order-N method. Light reflected on the
  // way is always weighed by the clamped cosine.
  int bandLimit = 0;
  std::uint64_t seed = 1; // images are a function of (scene, settings), whatever the thread count
  // Rows done so far; called from worker threads, one call at a time.
  std::function<void(int done, int total)> progress;
};

struct Result {
  Image image;         // exit radiance, linear RGB, first row on top; background 0
  Image standardError; // per pixel and channel: the samples' standard deviation / sqrt(spp)
  double meanStandardError = 0; // over covered pixels and channels
  double meanRadiance = 0;      // likewise
};

// Throws Error for bad settings (spp < 1, bounces < 1 in Full mode, bandLimit outside 0..16) or
// an invalid scene.
class Renderer {
public:
  Renderer(const Scene& scene, Settings settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Result render(int width, int height) const;

  struct Estimate {
    glm::dvec3 value{0.0}, standardError{0.0};
  };
  // Irradiance E at p with unit normal n, over `samples` independent estimates, in the settings'
  // mode; `bounces` reflections are left for the light arriving at p (Full mode).
  Estimate irradiance(const glm::dvec3& p, const glm::dvec3& n, int samples,
                      std::uint64_t stream = 0) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Renderer(scene, settings).render(width, height).
Result render(const Scene& scene, int width, int height, const Settings& settings);

// How the reports and the demo score an image against the reference: the mean-brightness ratio
// sum(got) / sum(truth), and the relative RMS with the reference's own Monte Carlo noise (and
// `gotNoise`'s, when `got` is Monte Carlo too) taken out in quadrature:
// sqrt(max(0, sum (got - truth)^2 - sum noise^2) / sum truth^2). Throws Error for images of
// another size than the reference's.
struct Score {
  double brightnessRatio = 0, relativeRms = 0;
};
Score score(const Image& got, const Result& truth, const Image* gotNoise = nullptr);

// The clamped cosine's SH kernel truncated to bands l < order, as a function of cos(angle):
// sum_l A_l (2l+1)/(4 pi) P_l(x), with A_l in closed form (Ramamoorthi & Hanrahan 2001).
double bandLimitedCosine(int order, double x);

} // namespace prtlight::reference
