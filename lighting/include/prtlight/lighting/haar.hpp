#pragma once
// All-frequency environment lighting with Haar wavelets on cube faces (Ng, Ramamoorthi &
// Hanrahan 2003; the seed chapter's "Environment Maps - Haar Wavelets" and "Rotation of HDR map").
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

// ---- resampling ---------------------------------------------------------------------------------

// Bilinear lookup of a cube map at a direction (clamped at face edges).
glm::dvec3 sampleCubeMap(const CubeMap& cube, const glm::dvec3& dir);

// Lat-long or cube map to cube faces of a power-of-two size. Each target texel averages a grid of
// sub-samples spread over its footprint (as many per side as source texels fall across it, at least
// 2), each a bilinear lookup: a box filter, so downsampling does not alias.
CubeMap resampleToCube(const Image& latLong, int size);
CubeMap resampleToCube(const CubeMap& cube, int size);

// The environment turned by R (active, as rotate() for SH: light from d comes from R d after),
// resampled into faces of the same size. blurRadians > 0 first blurs on the sphere with a Gaussian
// of that standard deviation (evaluated by 32 stratified offsets in each texel's tangent plane),
// which keeps the kept-coefficient set from flickering as the map turns.
CubeMap rotateCubeMap(const CubeMap& cube, const glm::dmat3& R, double blurRadians = 0.0);

// ---- transform ----------------------------------------------------------------------------------

// In-place 2D non-standard Haar transform of one size x size channel (size a power of two) with
// orthonormal filters: each level maps a 2x2 block (a b; c d) to the average (a+b+c+d)/2 and the
// details (a-b+c-d)/2, (a+b-c-d)/2, (a-b-c+d)/2, averages to the top-left quadrant. `stride` is the
// distance between consecutive values (3 for interleaved RGB).
void haarForward(float* data, int size, int stride = 1);
void haarInverse(float* data, int size, int stride = 1);

// A cube of Haar coefficients: the same layout as a CubeMap (face, row, column, RGB).
struct HaarCube {
  CubeMap coeffs;
};
HaarCube haarTransform(const CubeMap& cube); // throws Error unless the size is a power of two
CubeMap haarReconstruct(const HaarCube& h);

// ---- non-linear approximation -------------------------------------------------------------------

enum class HaarRanking {
  Magnitude,    // |c|
  AreaWeighted, // |c| sqrt(solid angle of the support / its texel area): L2 on the sphere
};
enum class HaarChannels {
  PerChannel, // K per channel
  Luminance,  // K positions ranked on 0.2126 |r| + 0.7152 |g| + 0.0722 |b|, all channels kept
};

struct HaarSelection {
  std::size_t kept[3] = {0, 0, 0};      // non-zero coefficients kept per channel
  std::vector<std::uint32_t> positions; // kept positions (face * size^2 + row * size + col),
                                        // sorted; for PerChannel the union over channels
};

// Zeroes all but the K most significant coefficients over all six faces. Ties at the cut are
// broken by position, so the result is deterministic.
HaarSelection keepLargest(HaarCube& h, std::size_t k,
                          HaarRanking ranking = HaarRanking::AreaWeighted,
                          HaarChannels channels = HaarChannels::PerChannel);

// The Haar path to a turned environment's radiance SH (the seed's alternative to SH rotation for
// all-frequency light): the cube map turned by R in image space with a pre-blur, its K most
// significant Haar terms kept (area-weighted, by luminance), reconstructed and projected to
// `order`. Throws Error as the steps do (a power-of-two face size is needed).
ShRgb haarReprojectedSh(const CubeMap& cube, const glm::dmat3& R, std::size_t keep,
                        double blurRadians, int order);

// Quantises every coefficient to a signed `bits`-bit integer with one scale per face and channel
// (max |c| / (2^(bits-1) - 1)) and stores the dequantised value back. Returns the bytes the
// quantised kept coefficients take (value, plus a 32-bit position per kept coefficient).
std::size_t quantize(HaarCube& h, int bits = 16);

// Relative L2 error on the sphere, sqrt(sum Omega |a-b|^2 / sum Omega |a|^2), RGB together.
double relativeL2Error(const CubeMap& reference, const CubeMap& approx);

// Irradiance E(n) of a cube map by brute force over its texels (exact solid angles).
glm::dvec3 cubeIrradiance(const CubeMap& cube, const glm::dvec3& normal);

} // namespace prtlight

namespace prtlight {

// Flicker of the K-term approximation while the map turns about `axis` by `degreesPerStep` for
// `steps` frames (seed: "Potential problems: flickering. Avoid: blur the environment map").
struct FlickerStats {
  double meanChurn = 0; // mean over frames of the fraction of kept positions replaced
  double maxChurn = 0;
  // Frame-to-frame change of the irradiance of the approximation at 64 fixed normals, minus the
  // change of the exact rotated map's irradiance (what the turn itself causes), relative to the
  // mean irradiance: the excess is flicker.
  double meanExcessChange = 0;
  double meanRelativeL2 = 0; // approximation error against the (blurred) rotated map
};
// `progress`, when given, is called with the fraction of steps done after each step.
FlickerStats measureFlicker(const CubeMap& cube, const glm::dvec3& axis, int steps,
                            double degreesPerStep, std::size_t keep, double blurRadians,
                            const std::function<void(double)>& progress = {});

} // namespace prtlight
