#include <prtlight/sh/coeffs.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <cstdlib>

namespace prtlight {

const char* conventionName(ShConvention c) {
  return c == ShConvention::CondonShortley ? "condon-shortley" : "no-condon-shortley";
}

ShConvention parseConvention(const std::string& name) {
  if (name == "condon-shortley") return ShConvention::CondonShortley;
  if (name == "no-condon-shortley") return ShConvention::NoCondonShortley;
  throw Error("unknown SH convention \"" + name +
              "\" (expected condon-shortley or no-condon-shortley)");
}

ShRgb& ShRgb::operator+=(const ShRgb& other) {
  if (other.order != order || other.convention != convention)
    throw Error("cannot add SH sets of different order or convention");
  for (std::size_t i = 0; i < coeffs.size(); ++i) coeffs[i] += other.coeffs[i];
  return *this;
}

ShRgb& ShRgb::operator*=(double s) {
  for (auto& c : coeffs) c *= s;
  return *this;
}

ShRgb toConvention(const ShRgb& in, ShConvention target) {
  ShRgb out = in;
  out.convention = target;
  if (in.convention == target) return out;
  // Condon-Shortley multiplies y_lm by (-1)^m; the same factor converts either way.
  for (int l = 0; l < in.order; ++l)
    for (int m = -l; m <= l; ++m)
      if (std::abs(m) % 2 == 1) out.coeffs[shIndex(l, m)] = -out.coeffs[shIndex(l, m)];
  return out;
}

ShRgb withOrder(const ShRgb& in, int order) {
  checkOrder(order);
  ShRgb out(order, in.convention);
  const int n = std::min(coeffCount(order), coeffCount(in.order));
  for (int i = 0; i < n; ++i) out.coeffs[i] = in.coeffs[i];
  return out;
}

} // namespace prtlight

namespace prtlight {

std::vector<float> toFlatArray(const ShRgb& in, FlatLayout layout) {
  const std::size_t n = in.coeffs.size();
  std::vector<float> out(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int ch = 0; ch < 3; ++ch)
      out[layout == FlatLayout::Interleaved ? 3 * i + ch : ch * n + i] = float(in.coeffs[i][ch]);
  return out;
}

ShRgb fromFlatArray(const std::vector<float>& data, int order, FlatLayout layout,
                    ShConvention convention) {
  checkOrder(order);
  const std::size_t n = std::size_t(order) * order;
  if (data.size() != 3 * n)
    throw Error("flat SH array has " + std::to_string(data.size()) + " floats, expected " +
                std::to_string(3 * n) + " for order " + std::to_string(order));
  ShRgb out(order, convention);
  for (std::size_t i = 0; i < n; ++i)
    for (int ch = 0; ch < 3; ++ch)
      out.coeffs[i][ch] = data[layout == FlatLayout::Interleaved ? 3 * i + ch : ch * n + i];
  return out;
}

} // namespace prtlight
