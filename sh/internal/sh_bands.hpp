#pragma once
// The hand-unrolled SH bands 0-4, private to the runtime. Templated on the value type so that the
// same polynomials serve float, double and GCC vector types (the batched and projection kernels).
#include <cstddef>

namespace prtlight::detail {

typedef float Float8 __attribute__((vector_size(32)));

template <class T> struct ScalarOf { using type = T; };
template <> struct ScalarOf<Float8> { using type = float; };
template <class T> struct Zero {
  static T value() { return T(0); }
};
template <> struct Zero<Float8> {
  static Float8 value() { return Float8{}; }
};

// Hand-unrolled bands, written through an output functor o(index, value) so that the same
// polynomials serve the single-direction path (o writes out[k]) and the batched SoA path (o writes
// out[k * n + i], contiguous in i, which the compiler vectorises). Constants with their closed
// forms; CS phase: odd m negative.
template <class T, class O> [[gnu::always_inline]] inline void band0(O&& o) {
  using S = typename ScalarOf<T>::type;
  o(0, Zero<T>::value() + S(0.28209479177387814)); // 1/(2 sqrt(pi))
}
template <class T, class O> [[gnu::always_inline]] inline void band1(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  o(1, S(-0.4886025119029199) * y); // -sqrt(3/(4pi)) y
  o(2, S(0.4886025119029199) * z);
  o(3, S(-0.4886025119029199) * x);
}
template <class T, class O> [[gnu::always_inline]] inline void band2(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  const T z2 = z * z;
  o(4, S(1.0925484305920792) * x * y);                       // sqrt(15/(4pi)) xy
  o(5, S(-1.0925484305920792) * y * z);                      // -sqrt(15/(4pi)) yz
  o(6, S(0.9461746957575601) * z2 - S(0.31539156525252005)); // sqrt(5/(16pi)) (3z^2-1)
  o(7, S(-1.0925484305920792) * x * z);                      // -sqrt(15/(4pi)) xz
  o(8, S(0.5462742152960396) * (x * x - y * y));             // sqrt(15/(16pi)) (x^2-y^2)
}
template <class T, class O> [[gnu::always_inline]] inline void band3(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  const T x2 = x * x, y2 = y * y, z2 = z * z;
  o(9, S(-0.5900435899266435) * y * (S(3) * x2 - y2));    // -sqrt(35/(32pi)) y(3x^2-y^2)
  o(10, S(2.890611442640554) * x * y * z);                // sqrt(105/(4pi)) xyz
  o(11, S(-0.4570457994644658) * y * (S(5) * z2 - S(1))); // -sqrt(21/(32pi)) y(5z^2-1)
  o(12, S(0.3731763325901154) * z * (S(5) * z2 - S(3)));  // sqrt(7/(16pi)) z(5z^2-3)
  o(13, S(-0.4570457994644658) * x * (S(5) * z2 - S(1)));
  o(14, S(1.445305721320277) * z * (x2 - y2)); // sqrt(105/(16pi)) z(x^2-y^2)
  o(15, S(-0.5900435899266435) * x * (x2 - S(3) * y2));
}
template <class T, class O> [[gnu::always_inline]] inline void band4(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  const T x2 = x * x, y2 = y * y, z2 = z * z;
  o(16, S(2.5033429417967046) * x * y * (x2 - y2));                      // 3/4 sqrt(35/pi)
  o(17, S(-1.7701307697799304) * y * z * (S(3) * x2 - y2));              // -3/4 sqrt(35/(2pi))
  o(18, S(0.9461746957575601) * x * y * (S(7) * z2 - S(1)));             // 3/4 sqrt(5/pi)
  o(19, S(-0.6690465435572892) * y * z * (S(7) * z2 - S(3)));            // -3/4 sqrt(5/(2pi))
  o(20, S(0.10578554691520431) * (S(35) * z2 * z2 - S(30) * z2 + S(3))); // 3/16 sqrt(1/pi)
  o(21, S(-0.6690465435572892) * x * z * (S(7) * z2 - S(3)));
  o(22, S(0.47308734787878004) * (x2 - y2) * (S(7) * z2 - S(1))); // 3/8 sqrt(5/pi)
  o(23, S(-1.7701307697799304) * x * z * (x2 - S(3) * y2));
  o(24,
    S(0.6258357354491761) * (x2 * (x2 - S(3) * y2) - y2 * (S(3) * x2 - y2))); // 3/16 sqrt(35/pi)
}

template <int Order, class T, class O>
[[gnu::always_inline]] inline void evalUnrolled(T x, T y, T z, O&& o) {
  band0<T>(o);
  if constexpr (Order > 1) band1(x, y, z, o);
  if constexpr (Order > 2) band2(x, y, z, o);
  if constexpr (Order > 3) band3(x, y, z, o);
  if constexpr (Order > 4) band4(x, y, z, o);
}

} // namespace prtlight::detail
