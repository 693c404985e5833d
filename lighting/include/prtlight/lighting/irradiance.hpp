#pragma once
// Irradiance from radiance SH (Ramamoorthi & Hanrahan 2001): E_lm = A_l L_lm with the clamped
// cosine factors A_0 = pi, A_1 = 2pi/3, A_2 = pi/4, A_odd>1 = 0. E is not divided by pi.
#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

// A_l = 2 pi * integral_0^1 x P_l(x) dx, closed form for every band.
double clampedCosineFactor(int l);

// Radiance SH -> irradiance SH (multiplies band l by A_l).
ShRgb convolveIrradiance(const ShRgb& radiance);

// Evaluate a coefficient set at a direction (normalised here).
glm::dvec3 evalSh(const ShRgb& coeffs, const glm::dvec3& dir);
// E(n) from radiance coefficients.
glm::dvec3 evalIrradiance(const ShRgb& radiance, const glm::dvec3& normal);

// Windows against ringing (Sloan08 "Stupid SH Tricks", section on windowing). Band l is scaled by
//   Hanning: (1 + cos(pi l / w)) / 2 for l < w, else 0
//   Lanczos: sinc(pi l / w) for l < w, else 0
// with cutoff w (0 means w = order).
enum class WindowKind { None, Hanning, Lanczos, Auto };
WindowKind parseWindowKind(const char* name); // none|hanning|lanczos|auto; throws Error
double windowFactor(WindowKind kind, int l, double cutoff);
ShRgb applyWindow(const ShRgb& in, WindowKind kind, double cutoff = 0.0);

// Auto: the widest Hanning cutoff for which the reconstruction (of the irradiance if
// `irradiance`, else of the radiance) is non-negative on 4096 directions of a Fibonacci sphere.
// Returns 0 when no window is needed. When even the DC term alone is negative in some channel
// no window helps; the smallest window is returned.
double autoWindowCutoff(const ShRgb& radiance, bool irradiance);

// Lat-long irradiance map E(n) at the pixel centres of a width x height map (lat-long
// convention of docs/conventions.md). Multithreaded.
Image irradianceMap(const ShRgb& radiance, int width, int height);

} // namespace prtlight
