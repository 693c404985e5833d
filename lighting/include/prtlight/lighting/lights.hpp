#pragma once
// Analytic lights projected to SH (Sloan08; the seed chapter's "Analytical Solutions").
// Radiance units: a disc or spherical light has uniform radiance `color` over the cap it subtends;
// a directional light is a delta of unit integral times `color` (intensity E_perp).
#include <array>
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

// Zonal coefficients z_l (l < order) of a cap of half-angle tau about +z with unit radiance:
//   z_0 = 2 pi sqrt(1/4pi) (1 - cos tau)
//   z_l = 2 pi sqrt((2l+1)/4pi) (P_{l-1}(cos tau) - P_{l+1}(cos tau)) / (2l+1)
// from (2l+1) P_l = P'_{l+1} - P'_{l-1} integrated over [cos tau, 1].
std::vector<double> discZonal(int order, double halfAngle);
// The same from cos tau, so callers that know cos tau (spherical lights) avoid trigonometry.
void discZonalFromCos(int order, double cosTau, double* out);

// Rotate zonal coefficients to axis dir: l_lm = sqrt(4pi/(2l+1)) z_l y_lm(dir) (Sloan05).
void zonalRotate(int order, const double* zonal, const glm::dvec3& dir, double* out);

ShRgb directionalLight(int order, const glm::dvec3& dir, const glm::dvec3& color = glm::dvec3(1));
ShRgb discLight(int order, const glm::dvec3& dir, double halfAngle,
                const glm::dvec3& color = glm::dvec3(1));

// Irradiance per unit radiance from a uniform cap of half-angle tau whose axis makes cos(theta)
// with the normal, clipped at the horizon, in closed form (Snyder 1996, "Area light sources for
// real-time graphics"; the form of Lagarde & de Rousiers 2014, eq. 17): pi sin^2(tau) cos(theta)
// while the cap is wholly above the horizon, the exact partial integral while it crosses it, 0
// below. Throws Error for tau outside (0, pi/2] or a non-finite cosine.
double discIrradiance(double cosTheta, double halfAngle);

// A sphere of centre c and radius r seen from p is a disc with sin tau = r/|c-p|, about c-p.
// Documented limits: on the surface (|c-p| = r) the sphere fills a hemisphere (tau = pi/2, the
// limit from outside); inside (|c-p| < r) it fills every direction, so the result is uniform
// radiance over the whole sphere (tau = pi, only the DC term).
double sphereLightHalfAngle(const glm::dvec3& center, double radius, const glm::dvec3& at);
ShRgb sphereLight(int order, const glm::dvec3& center, double radius, const glm::dvec3& at,
                  const glm::dvec3& color = glm::dvec3(1));

// The gradient of sphereLight with respect to `at`, in closed form (orders 1..5): with
// w = (c - p)/d, cos tau = sqrt(1 - r^2/d^2) and l_lm = k_l y_lm(w), k_l = 2 pi int_{cos tau}^1
// P_l,
//   dk_l/dd = -2 pi P_l(cos tau) r^2 / (d^3 cos tau),  dd/dp = -w,  dw/dp = -(I - w w^T)/d,
// so d l_lm/dp = -(dk_l/dd) y_lm(w) w - k_l grad y_lm(w) / d. [0], [1], [2] are d/dx, d/dy, d/dz.
// Inside or on the sphere the result is zero (the field is constant inside; undefined on it).
std::array<ShRgb, 3> sphereLightGradient(int order, const glm::dvec3& center, double radius,
                                         const glm::dvec3& at,
                                         const glm::dvec3& color = glm::dvec3(1));

// Fast float path for real-time use (order 1..5), RGB out[i] = coefficient i. No trigonometry:
// cos tau = sqrt(1 - r^2/d^2). Same documented limit as sphereLight.
void sphereLightFast(int order, const glm::vec3& center, float radius, const glm::vec3& at,
                     const glm::vec3& color, glm::vec3* out);

// Fast float path for a disc (cone) light, orders 1..5, with no allocation: RGB out[i] =
// coefficient i of discLight(order, dir, halfAngle, color). dir need not be unit length (it is
// normalised) but must be non-zero and finite; halfAngle is clamped to [0, pi]. Not validated
// further: the real-time counterpart of discLight, which checks its arguments.
void discLightFast(int order, const glm::vec3& dir, float halfAngle, const glm::vec3& color,
                   glm::vec3* out);

// Hemisphere light: radiance sky over the hemisphere around `up`, ground below.
ShRgb hemisphereLight(int order, const glm::dvec3& up, const glm::dvec3& sky,
                      const glm::dvec3& ground);
// Constant radiance in every direction.
ShRgb ambientLight(int order, const glm::dvec3& color);

} // namespace prtlight
