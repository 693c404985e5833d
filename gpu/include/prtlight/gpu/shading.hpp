#pragma once
// Diffuse shading terms, CPU side: the CPU twin of gpu/shaders/*.glsl, term by term (same names,
// same order of operations); cpu_ref calls them. Float, like the GPU. The constants both sides
// use (basis, A_l, limits, epsilon) reach the GLSL through gpu/generator, never by hand.
#include <glm/vec3.hpp>

#include <prtlight/gpu/blocks.hpp>

namespace prtlight {

// The float basis of orders 1..5 as sh_basis.glsl evaluates it (y[order^2]).
void shBasisF(int order, const glm::vec3& n, float* y);

// sum_i E_i y_i(n) over order^2 coefficients of an irradiance block (order 1..5).
glm::vec3 shadeEnvironment(int order, const EnvironmentShBlock& env, const glm::vec3& n);

// Irradiance at p with normal n from one spherical light, unshadowed, by the Legendre form
//   E(n) = sum_l A_l z_l sqrt((2l+1)/4pi) P_l(n.d),  z_l sqrt(4pi/(2l+1)) = 2pi (P_{l-1} -
//   P_{l+1})(cos tau)/(2l+1)
// so E = sum_l A_l g_l (2l+1)/(4pi) P_l(n.d) with g_l the bracket. Inside the sphere: tau = pi.
glm::vec3 shadeSphericalLight(int order, const Std140SphericalLight& light, const glm::vec3& p,
                              const glm::vec3& n);
glm::vec3 shadeSphericalLights(int order, const SphericalLightsBlock& lights, const glm::vec3& p,
                               const glm::vec3& n);

// Added to |q - p_k|^2 in the probe-blend weights so that a query at a sample stays finite.
inline constexpr float kProbeWeightEpsilon = 1e-4f;

// Probe samples: each is extrapolated to q as c + grad c . (q - p_k) (Annen04), the results are
// blended with weights 1/(|q - p_k|^2 + eps) normalised to sum 1, then evaluated at n.
glm::vec3 shadeProbeSamples(int order, const ProbeSamplesBlock& probes, const glm::vec3& q,
                            const glm::vec3& n);

// The clamped-cosine factor A_l in float for l < 5 (pi, 2pi/3, pi/4, 0, -pi/24):
// clampedCosineFactor rounded to float, as the generated GLSL table holds it.
float clampedCosineFactorF(int l);

} // namespace prtlight
