#pragma once
// Radiance volumes (Greger98, Mantiuk02): a regular grid of probes over a box, each holding RGB SH
// of the incident radiance, its gradient along x, y, z (Annen04) and a validity flag. Lookups
// blend the 8 neighbours trilinearly, optionally extrapolating each by half its gradient:
// l(q) = sum_k w_k (l_k + kGradientBlendWeight grad l_k . (q - p_k)).
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

struct VolumeGrid {
  glm::dvec3 boundsMin{0.0}, boundsMax{1.0};
  glm::ivec3 dims{2, 2, 2}; // probes per axis, each >= 1
  int order = 3;

  std::size_t probeCount() const { return std::size_t(dims.x) * dims.y * dims.z; }
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k) * dims.y + j) * dims.x + i;
  }
  glm::dvec3 probePosition(std::size_t index) const;
  glm::dvec3 spacing() const; // 0 on an axis with one probe
};

// Throws Error for non-finite or empty bounds, dims < 1, orders out of 1..kMaxOrder, or a grid
// whose arrays would exceed 2^31 floats (refused up front, before anything is allocated).
void checkGrid(const VolumeGrid& grid);

// Read-only views of probe arrays with RadianceVolume's layout, owned elsewhere (a RadianceVolume
// or a memory-mapped file, io::MappedVolume). gradients may be null; valid has probeCount() bytes.
struct VolumeView {
  VolumeGrid grid;
  const float* coeffs = nullptr;
  const float* gradients = nullptr;
  const std::uint8_t* valid = nullptr;
  const float* depth = nullptr; // [probe][cube face][mean, mean^2] hit distances, or null
  std::size_t coeffsPerProbe() const { return std::size_t(grid.order) * grid.order; }
};

// Where a volume's gradients came from.
enum class GradientSource : std::uint32_t { None = 0, Neighbours = 1, Analytic = 2, Captures = 3 };

// What a radiance volume holds (docs/volume.md, "What a volume holds"): everything the probes see;
// the sky and the bounces, without the direct light of the spherical lights and of the sky's disc
// and directional terms (a renderer draws those itself, per pixel); or the bounces alone, without
// any direct light. Every renderer that reads a volume adds exactly what it lacks.
enum class VolumeContent : std::uint32_t { Everything = 0, SkyAndIndirect = 1, IndirectOnly = 2 };
const char* volumeContentName(VolumeContent content); // "everything", "sky-indirect", "indirect"

// How a volume was baked (volume files from version 2 on; all zero: not recorded). `prtlight info`
// prints it; checkpoints, shards and merge compare it before joining pieces, so pieces of another
// scene or other settings are never mixed in.
struct BakeRecord {
  std::uint32_t faceSize = 0;
  std::uint32_t raysPerTexel = 0; // 0: texel centres; k: k jittered rays per texel
  std::uint32_t bounces = 0, lightSamples = 0, bounceSkySamples = 0, bounceLightSamples = 0;
  GradientSource gradients = GradientSource::None;
  // 1: limitGradients (monotonized central) applied, or, in a shard file, to apply after merging.
  std::uint32_t gradientLimiter = 0;
  std::uint64_t sceneHash = 0; // contentHash of the scene (geometry, materials, lights, sky SH)
  VolumeContent content = VolumeContent::Everything;
  // Bit i: spherical light i's direct light is not in the probes (content other than everything,
  // or the light marked "drawn": "per-pixel"); the renderer draws it.
  std::uint32_t perPixelLights = 0;
  bool operator==(const BakeRecord&) const = default;
};

struct RadianceVolume {
  VolumeGrid grid;
  BakeRecord bake;
  std::vector<float> coeffs;       // [probe][coeff][rgb]
  std::vector<float> gradients;    // [probe][axis][coeff][rgb]; empty when the volume has none
  std::vector<std::uint8_t> valid; // [probe]; 0 = inside geometry, never used by lookups
  // DDGI-style visibility (Majercik et al. 2019, at cube-face resolution): per probe and cube face
  // (+X, -X, +Y, -Y, +Z, -Z) the mean and mean square of the bake's hit distances in that face;
  // empty when the volume has none.
  std::vector<float> depth;

  explicit RadianceVolume(const VolumeGrid& g = {}, bool withGradients = true);
  std::size_t coeffsPerProbe() const { return std::size_t(grid.order) * grid.order; }
  void setProbe(std::size_t probe, const ShRgb& radiance);
  void setGradient(std::size_t probe, int axis, const ShRgb& derivative);
  ShRgb probe(std::size_t probe) const;
  VolumeView view() const {
    return {grid, coeffs.data(), gradients.empty() ? nullptr : gradients.data(), valid.data(),
            depth.empty() ? nullptr : depth.data()};
  }
};

enum class LookupMode { Trilinear, Gradient };

// The weight of the gradient term in the blend. In 1D, with t the fraction across a cell of size
// h, trilinear interpolation errs by +f'' h^2 t(1-t)/2 and the blend of full first-order
// extrapolations (Annen04's l + grad l . d at each of the 8 corners) by -f'' h^2 t(1-t)/2: the
// same size, the opposite sign. Their mean, the blend with half the gradient, cancels the h^2
// term and is third order (per axis, trilinear weights being a tensor product), and still exact
// for linear fields. Measured off-grid against the reference (docs/volume.md): 5.5x better than
// trilinear near spherical lights with analytic gradients at 5^3, where the full-gradient blend
// is 1.1x worse. A single probe sample (ProbeSampleSource) keeps the full gradient: there the
// first-order Taylor step is the right one.
inline constexpr double kGradientBlendWeight = 0.5;

// Queries outside the box are clamped to it (the value at the nearest point of the box; no
// extrapolation beyond it). Invalid probes get weight 0 and the others are renormalised; when all
// 8 are invalid the result is zero. Gradient mode needs gradients (else Error).
ShRgb lookup(const RadianceVolume& volume, const glm::dvec3& q,
             LookupMode mode = LookupMode::Trilinear);
// The same into out[order^2 * 3] floats, without allocation (the real-time path).
// Leak-aware weights on top of validity (DDGI): with a surface normal n, each neighbour's weight is
// multiplied by ((1 + n . dir)/2)^2 + 0.2 with dir the unit vector from q to the probe (probes
// behind the surface count less); with depth moments, a neighbour whose distance to q exceeds the
// mean hit distance in that direction gets the Chebyshev bound var / (var + (d - mean)^2), cubed
// (probes on the far side of a wall count ~0). Weights are renormalised as for validity.
struct LookupOptions {
  LookupMode mode = LookupMode::Trilinear;
  const glm::dvec3* normal = nullptr; // the receiving surface's normal, if any
  bool useDepth = true;               // when the volume has depth moments
};
void lookup(const VolumeView& volume, const glm::dvec3& q, const LookupOptions& options,
            float* out);
ShRgb lookup(const RadianceVolume& volume, const glm::dvec3& q, const LookupOptions& options);

// Thread-safe: lookups only read the volume, so any number may run concurrently.
void lookup(const RadianceVolume& volume, const glm::dvec3& q, LookupMode mode, float* out);
void lookup(const VolumeView& volume, const glm::dvec3& q, LookupMode mode, float* out);

// The gradient of the radiance SH at q: the blend (lookup's default weights: trilinear, validity,
// depth moments when present) of the stored
// probe gradients, into out[3 * order^2 * 3] floats laid out [axis][coeff][rgb]. Needs gradients.
// Per-object probe samples (ProbeSampleSource) take their value from lookup and this gradient.
void lookupGradient(const VolumeView& volume, const glm::dvec3& q, float* out);

// Numerical gradients where the probes are not a 3D grid (the seed's "Numerical Gradient"):
// along a 1D path, the derivative with respect to arc length at each sample (non-uniform central
// differences, second order; one-sided at the ends), and across a 2D plane sampled on a regular
// nu x nv grid (samples[v * nu + u], spacings du, dv along the plane's two axes), the two in-plane
// components at each sample. Throws Error for fewer than 2 samples per direction, repeated path
// points, mismatched sizes or orders.
std::vector<ShRgb> pathDerivative(const std::vector<glm::dvec3>& points,
                                  const std::vector<ShRgb>& samples);
struct PlaneGradient {
  ShRgb alongU, alongV;
};
std::vector<PlaneGradient> planeGradient(int nu, int nv, double du, double dv,
                                         const std::vector<ShRgb>& samples);

// Gradients by central differences between neighbouring grid probes (one-sided at the faces).
void gradientsFromNeighbours(RadianceVolume& volume);

// Slope limiting of the stored gradients, per coefficient, channel and axis, with D-, D+ the
// secant slopes to the valid neighbours and minmod zero where its arguments' signs differ:
//  - a probe whose cells are smooth keeps its gradient: on each side the secant agrees with the
//    mean of the two end slopes (the trapezoid rule) to 0.25 of their size. A shadow edge or an
//    occluder between two probes breaks that agreement;
//  - otherwise, where the samples are monotone along the axis, g = minmod(g, 2 D-, 2 D+) (the
//    monotonized central limiter, van Leer 1977): no overshoot across a shadow edge, half a cell
//    of extrapolation never leaves the neighbours' range;
//  - and at an extremum of the samples (D-, D+ of opposite signs), g = minmod(g, D- + D+): the
//    slope keeps the side of the peak that the central difference gives and overshoots the
//    probe's value by at most half the neighbours' difference (a one-probe lit band gets none).
// Applied at bake time, it needs no change in any lookup path (CPU, GLSL, cpu_ref).
// docs/volume.md argues the choice and measures the alternatives.
void limitGradients(RadianceVolume& volume);

// The largest difference of a coefficient or gradient between two volumes on one grid, over the
// largest coefficient of `reference`: how the reports and the demo compare a relit volume with
// its re-bake. Throws Error for volumes of different shapes.
double maxRelativeDifference(const RadianceVolume& volume, const RadianceVolume& reference);

// For lookups that cannot skip invalid probes (hardware trilinear filtering: the GL volume
// texture, three.js's grid): each invalid probe's record (recordSize floats per probe, in probe
// order) becomes the mean of its valid 26-neighbours, pass by pass outwards from the valid ones,
// so the filter blends towards the neighbours instead of towards whatever the probe held. Probes
// with no valid probe anywhere keep their records. Returns how many probes were filled.
std::size_t fillInvalidProbes(const VolumeGrid& grid, const std::vector<std::uint8_t>& valid,
                              std::vector<float>& records, std::size_t recordSize);

} // namespace prtlight
