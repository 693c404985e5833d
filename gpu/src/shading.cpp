#include <prtlight/gpu/shading.hpp>

#include <prtlight/lighting/irradiance.hpp>

#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "sh/internal/sh_bands.hpp"

namespace prtlight {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

// The GLSL evaluates the same unrolled polynomials: gpu/generator prints sh_basis.glsl from them.
void basis(int order, const glm::vec3& n, float* y) {
  auto store = [y](int k, float v) { y[k] = v; };
  switch (order) {
  case 1:
    detail::evalUnrolled<1>(n.x, n.y, n.z, store);
    break;
  case 2:
    detail::evalUnrolled<2>(n.x, n.y, n.z, store);
    break;
  case 3:
    detail::evalUnrolled<3>(n.x, n.y, n.z, store);
    break;
  case 4:
    detail::evalUnrolled<4>(n.x, n.y, n.z, store);
    break;
  default:
    detail::evalUnrolled<5>(n.x, n.y, n.z, store);
    break;
  }
}

glm::vec3 xyz(const Std140Vec4& v) {
  return {v.x, v.y, v.z};
}
} // namespace

void shBasisF(int order, const glm::vec3& n, float* y) {
  basis(order, n, y);
}

float clampedCosineFactorF(int l) {
  static const std::array<float, 5> a = [] {
    std::array<float, 5> t{};
    for (int k = 0; k < 5; ++k) t[k] = float(clampedCosineFactor(k));
    return t;
  }();
  return a[l];
}

glm::vec3 shadeEnvironment(int order, const EnvironmentShBlock& env, const glm::vec3& n) {
  float y[25];
  basis(order, n, y);
  glm::vec3 e(0.0f);
  for (int i = 0; i < order * order; ++i) e += y[i] * xyz(env.irradiance[i]);
  return e;
}

glm::vec3 shadeSphericalLight(int order, const Std140SphericalLight& light, const glm::vec3& p,
                              const glm::vec3& n) {
  const glm::vec3 toLight = xyz(light.positionRadius) - p;
  const float r = light.positionRadius.w;
  const float d2 = glm::dot(toLight, toLight);
  // Inside, the sphere fills every direction: cos tau = -1, sin^2 tau = 0, 1 - cos tau = 2.
  float cosTau = -1.0f, sinSq = 0.0f, oneMinusCos = 2.0f;
  glm::vec3 axis(0.0f, 0.0f, 1.0f);
  if (d2 > r * r) {
    // sin^2 tau = r^2/d^2 exactly, and 1 - cos tau = sin^2 tau / (1 + cos tau): a sun 4.65 mrad
    // across has 1 - cos tau = 1.1e-5, which 1 - cosTau in float carries to 0.5 % only.
    const float invD = 1.0f / std::sqrt(d2);
    cosTau = std::sqrt(d2 - r * r) * invD;
    sinSq = r * r * invD * invD;
    oneMinusCos = sinSq / (1.0f + cosTau);
    axis = toLight * invD;
  }
  const float c = glm::dot(n, axis);
  // P_l and P_l' at cos tau (Bonnet's recurrence, and P'_l = P'_{l-2} + (2l-1) P_{l-1}) and P_l
  // at n.d, for l < order.
  float pt[5], dt[5], pn[5];
  pt[0] = 1.0f;
  pt[1] = cosTau;
  dt[0] = 0.0f;
  dt[1] = 1.0f;
  pn[0] = 1.0f;
  pn[1] = c;
  for (int l = 2; l < order; ++l) {
    pt[l] = (float(2 * l - 1) * cosTau * pt[l - 1] - float(l - 1) * pt[l - 2]) / float(l);
    dt[l] = dt[l - 2] + float(2 * l - 1) * pt[l - 1];
    pn[l] = (float(2 * l - 1) * c * pn[l - 1] - float(l - 1) * pn[l - 2]) / float(l);
  }
  float e = 0.0f;
  for (int l = 0; l < order; ++l) {
    // g_l = 2pi int_{cos tau}^1 P_l = 2pi (1 - x^2) P_l'(x) / (l(l+1)) for l >= 1 (Legendre's
    // equation integrated from x to 1), without the cancellation of P_{l-1} - P_{l+1}.
    const float g =
        l == 0 ? 2.0f * kPi * oneMinusCos : 2.0f * kPi * sinSq * dt[l] / float(l * (l + 1));
    e += clampedCosineFactorF(l) * g * (float(2 * l + 1) / (4.0f * kPi)) * pn[l];
  }
  return e * xyz(light.radiance);
}

glm::vec3 shadeSphericalLights(int order, const SphericalLightsBlock& lights, const glm::vec3& p,
                               const glm::vec3& n) {
  glm::vec3 e(0.0f);
  for (int i = 0; i < lights.count; ++i) e += shadeSphericalLight(order, lights.lights[i], p, n);
  return e;
}

glm::vec3 shadeProbeSamples(int order, const ProbeSamplesBlock& probes, const glm::vec3& q,
                            const glm::vec3& n) {
  if (probes.count <= 0) return glm::vec3(0.0f);
  float y[25];
  basis(order, n, y);
  glm::vec3 sum(0.0f);
  float weightSum = 0.0f;
  for (int k = 0; k < probes.count; ++k) {
    const Std140ProbeSample& s = probes.samples[k];
    const glm::vec3 d = q - xyz(s.position);
    const float w = 1.0f / (glm::dot(d, d) + kProbeWeightEpsilon);
    glm::vec3 e(0.0f);
    for (int i = 0; i < order * order; ++i) {
      const glm::vec3 c =
          xyz(s.coeffs[i]) + d.x * xyz(s.gradX[i]) + d.y * xyz(s.gradY[i]) + d.z * xyz(s.gradZ[i]);
      e += y[i] * c;
    }
    sum += w * e;
    weightSum += w;
  }
  return sum / weightSum;
}

} // namespace prtlight
