#pragma once
// The hand-unrolled SH bands 0-4, private to the runtime. Templated on the value type so that the
// same polynomials serve float, double and GCC vector types (the batched and projection kernels).
#include <cstddef>

namespace prtlight::detail {

typedef float Float8 __attribute__((vector_size(32)));
typedef float Float16 __attribute__((vector_size(64))); // AVX-512 kernels only

template <class T> struct ScalarOf { using type = T; };
template <> struct ScalarOf<Float8> { using type = float; };
template <class T> struct Zero {
  static constexpr T value() { return T(0); }
};
template <> struct Zero<Float8> {
  static Float8 value() { return Float8{}; }
};
template <> struct ScalarOf<Float16> { using type = float; };
template <> struct Zero<Float16> {
  static Float16 value() { return Float16{}; }
};

// Hand-unrolled bands, written through an output functor o(index, value) so that the same
// polynomials serve the single-direction path (o writes out[k]) and the batched SoA path (o writes
// out[k * n + i], contiguous in i, which the compiler vectorises). Constants with their closed
// forms; CS phase: odd m negative.
// constexpr for scalar T: the AVX-512 single-direction basis reads its tables off these at
// compile time (sh.cpp).
template <class T, class O> [[gnu::always_inline]] constexpr void band0(O&& o) {
  using S = typename ScalarOf<T>::type;
  o(0, Zero<T>::value() + S(0.28209479177387814)); // 1/(2 sqrt(pi))
}
template <class T, class O> [[gnu::always_inline]] constexpr void band1(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  o(1, S(-0.4886025119029199) * y); // -sqrt(3/(4pi)) y
  o(2, S(0.4886025119029199) * z);
  o(3, S(-0.4886025119029199) * x);
}
// Bands 2-4 in factored form: y_lm = K_lm P_l^|m|(z) r^|m| {cos, sin}(|m| phi), where
// C_m + i S_m = (x + i y)^m = r^m e^{i m phi}. Every band then shares z^2, C_m and S_m, and each
// output is one product (about half the multiplies of the expanded polynomials in band2-band4).
// Each constant is the band's normalisation with the Legendre polynomial's own factor folded in.
template <int Order, class T, class O>
[[gnu::always_inline]] constexpr void evalUnrolled(T x, T y, T z, O&& o) {
  using S = typename ScalarOf<T>::type;
  band0<T>(o);
  if constexpr (Order > 1) band1(x, y, z, o);
  if constexpr (Order > 2) {
    const T z2 = z * z, xy = x * y;
    const T c2 = x * x - y * y;
    o(4, S(1.0925484305920792) * xy); // sqrt(15/(4pi)) xy = sqrt(15/(16pi)) S_2
    o(5, S(-1.0925484305920792) * (y * z));
    o(6, S(0.9461746957575601) * z2 - S(0.31539156525252005));
    o(7, S(-1.0925484305920792) * (x * z));
    o(8, S(0.5462742152960396) * c2);
    if constexpr (Order > 3) {
      const T s2 = S(2) * xy;
      const T c3 = x * c2 - y * s2, s3 = x * s2 + y * c2;
      const T p31 =
          S(-2.2852289973223288) * z2 + S(0.4570457994644658); // -sqrt(21/(32pi)) (5z^2-1)
      const T p32 = S(1.445305721320277) * z;                  // sqrt(105/(16pi)) z
      o(9, S(-0.5900435899266435) * s3);                       // -sqrt(35/(32pi)) S_3
      o(10, p32 * s2);
      o(11, p31 * y);
      o(12, z * (S(1.865881662950577) * z2 - S(1.1195289977703462))); // sqrt(7/(16pi)) (5z^3-3z)
      o(13, p31 * x);
      o(14, p32 * c2);
      o(15, S(-0.5900435899266435) * c3);
      if constexpr (Order > 4) {
        const T c4 = x * c3 - y * s3, s4 = x * s3 + y * c3;
        // -3/4 sqrt(5/(2pi)) (7z^3-3z), 3/8 sqrt(5/pi) (7z^2-1), -3/4 sqrt(35/(2pi)) z
        const T p41 = z * (S(-4.683325804901024) * z2 + S(2.0071396306718676));
        const T p42 = S(3.3116114351514603) * z2 - S(0.47308734787878004);
        const T p43 = S(-1.7701307697799304) * z;
        o(16, S(0.6258357354491761) * s4); // 3/16 sqrt(35/pi) S_4
        o(17, p43 * s3);
        o(18, p42 * s2);
        o(19, p41 * y);
        // 3/16 sqrt(1/pi) (35z^4 - 30z^2 + 3)
        o(20, z2 * (S(3.7024941420321507) * z2 - S(3.1735664074561294)) + S(0.31735664074561293));
        o(21, p41 * x);
        o(22, p42 * c2);
        o(23, p43 * c3);
        o(24, S(0.6258357354491761) * c4);
      }
    }
  }
}

// The portable single-direction path (orders 2-5) that evalBasis3 and evalBasis5 take without
// AVX-512 (sh.cpp), for the tests to check on any machine.
void evalBasisPortable(int order, float x, float y, float z, float* out);

} // namespace prtlight::detail
