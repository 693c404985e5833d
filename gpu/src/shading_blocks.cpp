#include <prtlight/gpu/shading_blocks.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/sh/sh.hpp>

#include <string>

namespace prtlight {

namespace {

Std140Vec4 vec4(const glm::dvec3& v, float w = 0.0f) {
  return {float(v.x), float(v.y), float(v.z), w};
}

} // namespace

ShadingBlocks makeShadingBlocks(const Scene& scene) {
  if (scene.shOrder < 2 || scene.shOrder > 5) throw Error("scene sh_order must be 2..5");
  if (scene.sphericalLights.size() > std::size_t(kMaxSphericalLights))
    throw Error("scene has " + std::to_string(scene.sphericalLights.size()) +
                " spherical lights; the maximum is " + std::to_string(kMaxSphericalLights));
  if (scene.probeSamples.size() > std::size_t(kMaxProbeSamples))
    throw Error("scene has " + std::to_string(scene.probeSamples.size()) +
                " probe samples; the maximum is " + std::to_string(kMaxProbeSamples));
  ShadingBlocks b{};
  for (const auto& l : scene.sphericalLights) {
    if (!l.shadeDirect) continue;
    b.lights.add(l.position, l.radius, l.radiance);
  }
  const int n = coeffCount(scene.shOrder);
  if (scene.environment.order > 0) {
    const ShRgb e = convolveIrradiance(applyWindow(
        withOrder(toConvention(scene.environment, ShConvention::CondonShortley), scene.shOrder),
        scene.environmentWindow, scene.environmentWindowCutoff));
    for (int i = 0; i < n; ++i) b.environment.set(i, glm::vec3(e.coeffs[i]));
  }
  for (std::size_t k = 0; k < scene.probeSamples.size(); ++k) {
    const ProbeSampleSource& s = scene.probeSamples[k];
    if (s.radiance.order != scene.shOrder || s.gradient.size() != std::size_t(3 * n))
      throw Error("probe sample " + std::to_string(k) + " does not match the scene's SH order");
    const ShRgb cs = toConvention(s.radiance, ShConvention::CondonShortley);
    Std140ProbeSample& out = b.probes.add(s.position);
    for (int l = 0; l < scene.shOrder; ++l) {
      const double a = clampedCosineFactor(l);
      for (int m = -l; m <= l; ++m) {
        const int i = shIndex(l, m);
        out.coeffs[i] = vec4(a * cs.coeffs[i]);
        out.gradX[i] = vec4(a * s.gradient[3 * i + 0]);
        out.gradY[i] = vec4(a * s.gradient[3 * i + 1]);
        out.gradZ[i] = vec4(a * s.gradient[3 * i + 2]);
      }
    }
  }
  return b;
}

} // namespace prtlight
