#pragma once
// A set of RGB SH coefficients that carries its own order and sign convention.
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace prtlight {

enum class ShConvention {
  CondonShortley,   // prtlight, Sloan08, DirectXMath: y_1^{-1} = -0.4886 y
  NoCondonShortley, // three.js, Unity-style: y_1^{-1} = +0.4886 y
};

const char* conventionName(ShConvention c);
// Accepts the names conventionName() writes; throws Error otherwise.
ShConvention parseConvention(const std::string& name);

struct ShRgb {
  int order = 0;
  ShConvention convention = ShConvention::CondonShortley;
  std::vector<glm::dvec3> coeffs; // order^2 rows, index l(l+1)+m

  ShRgb() = default;
  explicit ShRgb(int order_, ShConvention c = ShConvention::CondonShortley)
      : order(order_), convention(c), coeffs(std::size_t(order_) * order_, glm::dvec3(0.0)) {}

  ShRgb& operator+=(const ShRgb& other); // throws Error on order or convention mismatch
  ShRgb& operator*=(double s);
};

// Change the sign convention: odd-m coefficients flip sign. A no-op when already there.
ShRgb toConvention(const ShRgb& in, ShConvention target);

// Truncate (drop higher bands) or zero-pad to another order.
ShRgb withOrder(const ShRgb& in, int order);

} // namespace prtlight

namespace prtlight {

// Flat float arrays for upload or export: Interleaved is r0 g0 b0 r1 g1 b1 ...; Planar is all red
// coefficients, then green, then blue.
enum class FlatLayout { Interleaved, Planar };
std::vector<float> toFlatArray(const ShRgb& in, FlatLayout layout);
ShRgb fromFlatArray(const std::vector<float>& data, int order, FlatLayout layout,
                    ShConvention convention = ShConvention::CondonShortley);

} // namespace prtlight
