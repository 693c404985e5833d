#pragma once
// Environment maps to SH: l_i = integral of L(w) y_i(w) dw, summed over texels with their exact
// solid angles. The fast paths are multithreaded (oneTBB) and deterministic: partial sums are
// combined in a fixed order, so the result does not depend on the thread count.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <prtlight/core/image.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

struct ProjectOptions {
  // NaN/Inf texels make projection fail with their count; with this set they count as zero.
  bool skipNonFinite = false;
  // 0 uses every core; 1 runs on the calling thread only (used by the one-thread benchmarks).
  int threads = 0;
};

// Lat-long: separable. For each row, Fourier sums over the columns, combined with the row's
// associated Legendre values in a frame whose pole is +Y, then one exact SH rotation to world.
ShRgb projectLatLong(const Image& map, int order, const ProjectOptions& options = {});
// The same projection fed band by band, for maps too large to hold (io::projectLatLongFile reads
// a file through it): bands come in order, each a multiple of kRowAlignment rows except the last.
// The result has the same bits as projectLatLong on the whole map.
class LatLongStream {
public:
  static constexpr int kRowAlignment = 8;
  LatLongStream(int width, int height, int order, const ProjectOptions& options = {});
  void addRows(int row0, int rowCount, const float* rgb); // rowCount * width * 3 floats
  ShRgb finish() const; // throws for missing rows or (unless skipped) NaN/Inf texels
  int nextRow() const { return nextRow_; }

private:
  int width_, height_, order_;
  ProjectOptions options_;
  std::shared_ptr<const struct AzimuthTables> tables_; // cos, sin (m phi), cached per size
  std::vector<std::vector<double>> partial_;
  int nextRow_ = 0;
  std::size_t nonFinite_ = 0;
};

// Cube map: per-texel basis (unrolled, vectorised for orders 2-5) times the exact corner-area
// solid angle, which is cached per face size.
ShRgb projectCubeMap(const CubeMap& cube, int order, const ProjectOptions& options = {});

// Slow, obvious references for tests: every texel's direction, double-precision general basis.
ShRgb projectLatLongReference(const Image& map, int order);
ShRgb projectCubeMapReference(const CubeMap& cube, int order);

// Stratified Monte Carlo over the sphere (sqrt(n) x sqrt(n) strata in cos theta and phi) of any
// radiance function. Deterministic for a given seed.
ShRgb projectMonteCarlo(const std::function<glm::dvec3(const glm::dvec3&)>& radiance, int order,
                        std::size_t samples, std::uint64_t seed = 1);

// Irradiance E(n) of a lat-long map by brute force over all texels (exact row solid angles):
// the slow reference for SH irradiance (cubeIrradiance in haar.hpp is the cube-map twin).
glm::dvec3 latLongIrradiance(const Image& map, const glm::dvec3& normal);

// Resampling helpers used by tests and tools: bilinear lookup of a lat-long map at a direction
// (wrapping in u, clamped in v), and cube-map construction from any radiance function.
glm::dvec3 sampleLatLong(const Image& map, const glm::dvec3& dir);
CubeMap cubeMapFromFunction(int size, const std::function<glm::dvec3(const glm::dvec3&)>& radiance);
Image latLongFromFunction(int width, int height,
                          const std::function<glm::dvec3(const glm::dvec3&)>& radiance);

} // namespace prtlight
