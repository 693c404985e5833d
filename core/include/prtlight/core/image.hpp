#pragma once
// Linear RGB float images and cube maps, in memory. Loading and saving live in prtlight::io.
#include <array>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

namespace prtlight {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb; // row-major, first row on top, 3 floats per pixel

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * h * 3, 0.0f) {}
  float* pixel(int x, int y) { return rgb.data() + (std::size_t(y) * width + x) * 3; }
  const float* pixel(int x, int y) const { return rgb.data() + (std::size_t(y) * width + x) * 3; }
};

// OpenGL face order +X -X +Y -Y +Z -Z; a face's first row is t = 0 (see docs/conventions.md).
enum CubeFace { kPosX = 0, kNegX, kPosY, kNegY, kPosZ, kNegZ };

struct CubeMap {
  int size = 0;
  std::array<Image, 6> faces;
};

// Throws Error unless all six faces are square, non-empty and of the same size.
void checkCubeMap(const CubeMap& cube);

// Direction (not normalised) through face coordinates sc, tc in [-1, 1], by the GL spec's
// major-axis table: +X: (1, -tc, -sc), -X: (-1, -tc, sc), +Y: (sc, 1, tc), -Y: (sc, -1, -tc),
// +Z: (sc, -tc, 1), -Z: (-sc, -tc, -1).
glm::dvec3 cubeFaceDirection(int face, double sc, double tc);
// Centre direction (not normalised) of texel (i, j) = (column, row) of a face of the given size.
glm::dvec3 cubeTexelDirection(int face, int size, int i, int j);
// Exact solid angle of a texel, from the areas of the spherical rectangles at its corners:
// A(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1)), Omega = A(x0,y0) - A(x0,y1) - A(x1,y0) + A(x1,y1).
double cubeTexelSolidAngle(int size, int i, int j);

// Lat-long convention: phi = 2 pi (u - 1/2), theta from +Y, d = (sin t cos p, cos t, sin t sin p).
glm::dvec3 latLongDirection(double u, double v);
// Inverse mapping to (u, v) in [0, 1).
void directionToLatLong(const glm::dvec3& dir, double& u, double& v);
// Exact solid angle of one pixel in row j of a W x H lat-long map.
double latLongPixelSolidAngle(int width, int height, int row);

// Counts NaN and infinite samples.
std::size_t countNonFinite(const Image& image);

} // namespace prtlight
