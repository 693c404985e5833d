#pragma once
// Coefficient JSON: {"order": N, "convention": "condon-shortley", "coeffs": [[r,g,b], ...]} with
// N^2 rows, index l(l+1)+m. Numbers print with 17 significant digits, enough to round-trip.
#include <cstddef>
#include <string>

#include <vector>

#include <prtlight/io/safe_write.hpp>
#include <prtlight/lighting/sun.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight::io {

std::string coeffsToJson(const ShRgb& coeffs);
// Throws Error with the reason for malformed JSON, a missing field, a wrong row count or a
// non-finite value.
ShRgb coeffsFromJson(const std::string& text);
ShRgb loadCoeffs(const std::string& path);

// Disc lights travel with the coefficients (`project --extract-sun` writes "sun": {...},
// `--extract-lights` "lights": [...]; each {"dir", "half_angle", "radiance", "solid_angle"},
// radiance uniform over the cap, on top of the coefficients' light). Commands that read a
// coefficient file carry them (rotate, eval, export) or refuse where a format cannot hold them.
struct CoeffsFile {
  ShRgb coeffs;
  std::vector<DiscLightFit> lights;
  bool asSun = false; // written as one "sun" rather than "lights"
};
// As coeffsFromJson, plus the lights (Error for a malformed one: non-finite or zero direction,
// half-angle outside (0, pi], negative or non-finite radiance).
CoeffsFile coeffsFileFromJson(const std::string& text);
// Reads a coefficient file; path "-" reads standard input.
CoeffsFile loadCoeffsFile(const std::string& path);
std::string coeffsToJson(const CoeffsFile& file);

// three.js LightProbe JSON ({"type": "LightProbe", "intensity": 1, "sh": [27 floats]}), loaded
// with LightProbe.sh.fromArray (docs/conventions.md). three.js uses no Condon-Shortley phase and
// order 3 only: the set is converted, and truncated or zero-padded to order 3.
std::string toThreeJsLightProbe(const ShRgb& coeffs);

// Filament's sh.txt as cmgen writes it with --sh-shader: nine lines
// "(r, g, b); // L00, irradiance, pre-scaled base", L00 L1-1 L10 L11 L2-2 ... L22, for
// IndirectLight::Builder::irradiance(3, sh). Pre-scaled for Filament's shader,
// Irradiance_SphericalHarmonics(n) = sum_i k_i p_i(n) with p = (1, y, z, x, yx, yz, 3z^2 - 1, zx,
// x^2 - y^2), which returns the Lambertian E(n)/pi: k_i = A_l c_i K_i / pi, with c the radiance
// SH (Condon-Shortley), A_l = pi, 2pi/3, pi/4 the cosine lobe (Ramamoorthi01) and K_i the basis
// constant in front of p_i (as in Filament's CubemapSH::preprocessSHForShader). Truncated or
// zero-padded to order 3.
std::string toFilamentShTxt(const ShRgb& coeffs);

// Unity's SphericalHarmonicsL2 as JSON, {"type": "SphericalHarmonicsL2", "frame": ..., "sh":
// [[9 red], [9 green], [9 blue]]}, where sh[c][i] is Unity's sh[c, i]. Unity stores the numbers its
// shader sums (unity_SHAr = (sh[c,3], sh[c,1], sh[c,2], sh[c,0] - sh[c,6]), unity_SHBr = (sh[c,4],
// sh[c,5], 3 sh[c,6], sh[c,7]), unity_SHC = sh[c,8]), so they are Filament's pre-scaled k_i above,
// for the same E(n)/pi, in Unity's left-handed frame: z is negated, which flips k_2, k_5 and k_7.
// (An importer that negates x instead, such as UnityGLTF's, differs by a half turn about +Y:
// `prtlight rotate --matrix -1,0,0,0,1,0,0,0,-1` first.) Truncated or zero-padded to order 3.
std::string toUnitySphericalHarmonicsL2(const ShRgb& coeffs);

} // namespace prtlight::io
