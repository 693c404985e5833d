#include <prtlight/core/image.hpp>

#include <prtlight/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace prtlight {

void checkCubeMap(const CubeMap& cube) {
  if (cube.size <= 0) throw Error("cube map faces must be non-empty");
  for (const Image& f : cube.faces)
    if (f.width != cube.size || f.height != cube.size ||
        f.rgb.size() != std::size_t(cube.size) * cube.size * 3)
      throw Error("cube map faces must all be square and of size " + std::to_string(cube.size));
}

glm::dvec3 cubeFaceDirection(int face, double sc, double tc) {
  switch (face) {
  case kPosX:
    return {1.0, -tc, -sc};
  case kNegX:
    return {-1.0, -tc, sc};
  case kPosY:
    return {sc, 1.0, tc};
  case kNegY:
    return {sc, -1.0, -tc};
  case kPosZ:
    return {sc, -tc, 1.0};
  case kNegZ:
    return {-sc, -tc, -1.0};
  default:
    throw Error("cube face index must be 0..5");
  }
}

glm::dvec3 cubeTexelDirection(int face, int size, int i, int j) {
  return cubeFaceDirection(face, 2.0 * (i + 0.5) / size - 1.0, 2.0 * (j + 0.5) / size - 1.0);
}

namespace {
double cornerArea(double x, double y) {
  return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0));
}
} // namespace

double cubeTexelSolidAngle(int size, int i, int j) {
  const double x0 = 2.0 * i / size - 1.0, x1 = 2.0 * (i + 1) / size - 1.0;
  const double y0 = 2.0 * j / size - 1.0, y1 = 2.0 * (j + 1) / size - 1.0;
  return cornerArea(x0, y0) - cornerArea(x0, y1) - cornerArea(x1, y0) + cornerArea(x1, y1);
}

glm::dvec3 latLongDirection(double u, double v) {
  const double phi = 2.0 * std::numbers::pi * (u - 0.5), theta = std::numbers::pi * v;
  return {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
}

void directionToLatLong(const glm::dvec3& d, double& u, double& v) {
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  v = std::acos(std::clamp(d.y / len, -1.0, 1.0)) / std::numbers::pi;
  u = std::atan2(d.z, d.x) / (2.0 * std::numbers::pi) + 0.5;
  if (u >= 1.0) u -= 1.0;
  if (v >= 1.0) v = std::nextafter(1.0, 0.0);
}

double latLongPixelSolidAngle(int width, int height, int row) {
  const double t0 = std::numbers::pi * row / height, t1 = std::numbers::pi * (row + 1) / height;
  return 2.0 * std::numbers::pi / width * (std::cos(t0) - std::cos(t1));
}

std::size_t countNonFinite(const Image& image) {
  std::size_t n = 0;
  for (float v : image.rgb) n += std::isfinite(v) ? 0 : 1;
  return n;
}

} // namespace prtlight
