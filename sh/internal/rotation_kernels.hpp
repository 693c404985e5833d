#pragma once
// Private to prtlight::sh: the pieces of the fast SH rotation shared by the portable unrolled path
// (rotation.cpp) and the AVX-512 kernel (rotation_avx512.cpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <glm/mat3x3.hpp>

namespace prtlight::detail {

// The Rx(90) blocks are computed at compile time by the Ivanic-Ruedenberg recurrence (Ivanic96,
// with the 1998 errata), so that every zero entry disappears from the generated code and every
// non-zero one is an immediate constant.

constexpr double constexprSqrt(double x) {
  if (x <= 0.0) return 0.0;
  double r = x > 1.0 ? x : 1.0; // Newton from above decreases monotonically to sqrt(x)
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (r + x / r);
    if (next >= r) break;
    r = next;
  }
  return r;
}
constexpr int constexprAbs(int v) {
  return v < 0 ? -v : v;
}

template <int L> using BandArray = std::array<double, std::size_t(2 * L + 1) * (2 * L + 1)>;

constexpr int kTableBands = 8; // bands 0-7: up to order 8

// All bands of the Rx(+90 deg) SH rotation, band l a row-major (2l+1)^2 block with signed indices
// (m, n) at [(m + l)(2l + 1) + n + l]. One constexpr function fills them in order (no template
// recursion, which clang does not evaluate), first without the Condon-Shortley phase (band 1 is
// (y, z, x)), then with it (flip where m + n is odd) and the rounding residue of exact zeros
// removed.
struct XQuarterTurnTable {
  double band[kTableBands][15 * 15];
};

constexpr XQuarterTurnTable makeXQuarterTurnTable() {
  XQuarterTurnTable noCs{};
  noCs.band[0][0] = 1.0;
  {
    // Rx(90) rows {{1,0,0},{0,0,-1},{0,1,0}}; element (m, n) = R[axis(m)][axis(n)], axis (y, z, x).
    const double r[3][3] = {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    const int axis[3] = {1, 2, 0};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) noCs.band[1][i * 3 + j] = r[axis[i]][axis[j]];
  }
  for (int l = 2; l < kTableBands; ++l) {
    const double* r1a = noCs.band[1];
    const double* pa = noCs.band[l - 1];
    auto r1 = [&](int m, int n) { return r1a[(m + 1) * 3 + (n + 1)]; };
    auto prev = [&](int m, int n) { return pa[(m + l - 1) * (2 * l - 1) + (n + l - 1)]; };
    auto P = [&](int i, int a, int b) {
      if (b == l) return r1(i, 1) * prev(a, l - 1) - r1(i, -1) * prev(a, -l + 1);
      if (b == -l) return r1(i, 1) * prev(a, -l + 1) + r1(i, -1) * prev(a, l - 1);
      return r1(i, 0) * prev(a, b);
    };
    for (int m = -l; m <= l; ++m) {
      const int am = constexprAbs(m);
      const double d = m == 0 ? 1.0 : 0.0;
      for (int n = -l; n <= l; ++n) {
        const double denom =
            constexprAbs(n) == l ? 2.0 * l * (2.0 * l - 1.0) : double(l + n) * (l - n);
        const double u = constexprSqrt(double(l + m) * (l - m) / denom);
        const double v =
            0.5 * constexprSqrt((1.0 + d) * (l + am - 1.0) * (l + am) / denom) * (1.0 - 2.0 * d);
        const double w = -0.5 * constexprSqrt(double(l - am - 1) * (l - am) / denom) * (1.0 - d);
        double value = 0.0;
        if (u != 0.0) value += u * P(0, m, n);
        if (v != 0.0) {
          double V = 0.0;
          if (m == 0)
            V = P(1, 1, n) + P(-1, -1, n);
          else if (m > 0)
            V = P(1, m - 1, n) * constexprSqrt(m == 1 ? 2.0 : 1.0) -
                P(-1, -m + 1, n) * (m == 1 ? 0.0 : 1.0);
          else
            V = P(1, m + 1, n) * (m == -1 ? 0.0 : 1.0) +
                P(-1, -m - 1, n) * constexprSqrt(m == -1 ? 2.0 : 1.0);
          value += v * V;
        }
        if (w != 0.0)
          value +=
              w * (m > 0 ? P(1, m + 1, n) + P(-1, -m - 1, n) : P(1, m - 1, n) - P(-1, -m + 1, n));
        noCs.band[l][(m + l) * (2 * l + 1) + (n + l)] = value;
      }
    }
  }
  XQuarterTurnTable t = noCs;
  for (int l = 1; l < kTableBands; ++l)
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n) {
        double& v = t.band[l][(m + l) * (2 * l + 1) + (n + l)];
        if ((constexprAbs(m + n) % 2) == 1) v = -v;
        if (v < 1e-12 && v > -1e-12) v = 0.0;
      }
  return t;
}
inline constexpr XQuarterTurnTable kXQuarterTurnTable = makeXQuarterTurnTable();

// Band l, entry (m, n), for constant expressions.
constexpr double xQuarterTurnEntry(int l, int m, int n) {
  return l < kTableBands ? kXQuarterTurnTable.band[l][(m + l) * (2 * l + 1) + (n + l)] : 0.0;
}

// Band L as an array, for the unrolled path.
template <int L> constexpr BandArray<L> xQuarterTurnBand() {
  BandArray<L> b{};
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = kXQuarterTurnTable.band[L][k];
  return b;
}
template <int L> inline constexpr BandArray<L> kXQuarterTurn = xQuarterTurnBand<L>();

// cos/sin of the zyz Euler angles of R = Rz(alpha) Ry(beta) Rz(gamma), glm column-major R.
template <class S> struct EulerCosSin { S ca, sa, cb, sb, cg, sg; };
template <class S>
[[gnu::always_inline]] inline EulerCosSin<S> eulerCosSin(const glm::mat<3, 3, S>& R) {
  const S r02 = R[2][0], r12 = R[2][1], r22 = R[2][2], r20 = R[0][2], r21 = R[1][2];
  const S sb2 = r02 * r02 + r12 * r12;
  const S sb = std::sqrt(sb2);
  EulerCosSin<S> e;
  if (sb > S(8) * std::numeric_limits<S>::epsilon()) {
    const S inv = S(1) / sb;
    e.ca = r02 * inv;
    e.sa = r12 * inv;
    e.cg = -r20 * inv;
    e.sg = r21 * inv;
  } else {
    // beta is 0 or pi: put the whole z-rotation into alpha (gamma = 0).
    e.cg = 1;
    e.sg = 0;
    const S sign = r22 >= 0 ? S(1) : S(-1);
    const S ca = R[0][0] * sign, sa = R[0][1] * sign;
    const S inv = S(1) / std::sqrt(ca * ca + sa * sa);
    e.ca = ca * inv;
    e.sa = sa * inv;
  }
  const S invLen = S(1) / std::sqrt(sb2 + r22 * r22);
  e.cb = r22 * invLen;
  e.sb = sb * invLen;
  return e;
}

} // namespace prtlight::detail
