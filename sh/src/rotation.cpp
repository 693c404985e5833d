#include <prtlight/sh/rotation.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include "sh/internal/rotation_avx512.hpp"
#include "sh/internal/rotation_kernels.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

namespace prtlight {

namespace {

// Dense (2l+1)^2 band block with signed indices.
struct BandView {
  const double* data;
  int l;
  double operator()(int m, int n) const { return data[(m + l) * (2 * l + 1) + (n + l)]; }
};

// Ivanic-Ruedenberg helper P (Ivanic96 table 2, errata 1998), in the convention without the
// Condon-Shortley phase, where band 1 is (y, z, x).
double irP(int i, int l, int a, int b, const BandView& r1, const BandView& prev) {
  if (b == l) return r1(i, 1) * prev(a, l - 1) - r1(i, -1) * prev(a, -l + 1);
  if (b == -l) return r1(i, 1) * prev(a, -l + 1) + r1(i, -1) * prev(a, l - 1);
  return r1(i, 0) * prev(a, b);
}

// Builds band l (no CS phase) from band 1 and band l-1.
void irBand(int l, const BandView& r1, const BandView& prev, double* out) {
  for (int m = -l; m <= l; ++m) {
    const int am = std::abs(m);
    const double d = m == 0 ? 1.0 : 0.0;
    for (int n = -l; n <= l; ++n) {
      const double denom = std::abs(n) == l ? 2.0 * l * (2.0 * l - 1.0) : double(l + n) * (l - n);
      const double u = std::sqrt(double(l + m) * (l - m) / denom);
      const double v =
          0.5 * std::sqrt((1.0 + d) * (l + am - 1.0) * (l + am) / denom) * (1.0 - 2.0 * d);
      const double w = -0.5 * std::sqrt(double(l - am - 1) * (l - am) / denom) * (1.0 - d);
      double value = 0.0;
      if (u != 0.0) value += u * irP(0, l, m, n, r1, prev);
      if (v != 0.0) {
        double V;
        if (m == 0) {
          V = irP(1, l, 1, n, r1, prev) + irP(-1, l, -1, n, r1, prev);
        } else if (m > 0) {
          const double d1 = m == 1 ? 1.0 : 0.0;
          V = irP(1, l, m - 1, n, r1, prev) * std::sqrt(1.0 + d1) -
              irP(-1, l, -m + 1, n, r1, prev) * (1.0 - d1);
        } else {
          const double d1 = m == -1 ? 1.0 : 0.0;
          V = irP(1, l, m + 1, n, r1, prev) * (1.0 - d1) +
              irP(-1, l, -m - 1, n, r1, prev) * std::sqrt(1.0 + d1);
        }
        value += v * V;
      }
      if (w != 0.0) {
        const double W = m > 0 ? irP(1, l, m + 1, n, r1, prev) + irP(-1, l, -m - 1, n, r1, prev)
                               : irP(1, l, m - 1, n, r1, prev) - irP(-1, l, -m + 1, n, r1, prev);
        value += w * W;
      }
      out[(m + l) * (2 * l + 1) + (n + l)] = value;
    }
  }
}

// Fills all band blocks of the Condon-Shortley rotation matrix for R (r[i][j] = row i, col j).
void buildBlocks(int order, const double r[3][3], double* blocks) {
  blocks[0] = 1.0;
  if (order < 2) return;
  // Band 1 without CS phase is (y, z, x): element (m, n) = R[axis(m)][axis(n)].
  const int axis[3] = {1, 2, 0};
  std::vector<double> noCs(std::size_t(order) * (2 * order - 1) * (2 * order + 1) / 3);
  double* r1 = noCs.data() + 1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r1[i * 3 + j] = r[axis[i]][axis[j]];
  std::size_t offset = 1;
  for (int l = 2; l < order; ++l) {
    const std::size_t prevOffset = offset;
    offset += std::size_t(2 * l - 1) * (2 * l - 1);
    irBand(l, BandView{r1, 1}, BandView{noCs.data() + prevOffset, l - 1}, noCs.data() + offset);
  }
  // Condon-Shortley: M_cs = S M S with S = diag((-1)^m), so flip where m + n is odd.
  offset = 1;
  for (int l = 1; l < order; ++l) {
    const int size = 2 * l + 1;
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n) {
        const std::size_t k = offset + (m + l) * size + (n + l);
        blocks[k] = (std::abs(m + n) % 2) ? -noCs[k] : noCs[k];
      }
    offset += std::size_t(size) * size;
  }
}

void toRows(const glm::dmat3& R, double r[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = R[j][i]; // glm is column-major: R[col][row]
}

// Non-zero entries of one band of the Rx(90) matrix (about a quarter of the block), in compressed
// rows: row i of band l holds entries [rowStart[i], rowStart[i+1]).
template <class T> struct SparseEntry {
  int col;
  T value;
};

// Cached blocks of the SH rotation for Rx(+90 deg), all bands up to kMaxOrder, in double and float,
// dense and as sparse entry lists per band.
struct XQuarterTurn {
  std::vector<double> blocksD;
  std::vector<float> blocksF;
  // X and its transpose, as compressed rows; rowStart has 2l+2 entries per band, band l's
  // starting at index l*l + l (sum of (2k+2) for k < l).
  std::vector<SparseEntry<double>> entriesD, entriesTD;
  std::vector<SparseEntry<float>> entriesF, entriesTF;
  std::vector<int> rowStart, rowStartT;
  XQuarterTurn() {
    // Rx(90): y -> z, z -> -y.
    const double r[3][3] = {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    blocksD.resize(std::size_t(kMaxOrder) * (2 * kMaxOrder - 1) * (2 * kMaxOrder + 1) / 3);
    buildBlocks(kMaxOrder, r, blocksD.data());
    for (double& v : blocksD)
      if (std::abs(v) < 1e-14) v = 0.0; // exact zeros of the constant matrix
    blocksF.assign(blocksD.begin(), blocksD.end());
    for (int l = 0; l < kMaxOrder; ++l) {
      const int n = 2 * l + 1;
      const double* B = blocksD.data() + std::size_t(l) * (2 * l - 1) * (2 * l + 1) / 3;
      for (int transpose = 0; transpose < 2; ++transpose) {
        auto& d = transpose ? entriesTD : entriesD;
        auto& f = transpose ? entriesTF : entriesF;
        auto& starts = transpose ? rowStartT : rowStart;
        for (int i = 0; i < n; ++i) {
          starts.push_back(int(d.size()));
          for (int j = 0; j < n; ++j) {
            const double v = transpose ? B[j * n + i] : B[i * n + j];
            if (v != 0.0) d.push_back({j, v}), f.push_back({j, float(v)});
          }
        }
        starts.push_back(int(d.size()));
      }
    }
  }
};

const XQuarterTurn& xQuarterTurn() {
  static const XQuarterTurn table;
  return table;
}

template <class T> const SparseEntry<T>* xEntries(bool transpose);
template <> const SparseEntry<double>* xEntries<double>(bool transpose) {
  return transpose ? xQuarterTurn().entriesTD.data() : xQuarterTurn().entriesD.data();
}
template <> const SparseEntry<float>* xEntries<float>(bool transpose) {
  return transpose ? xQuarterTurn().entriesTF.data() : xQuarterTurn().entriesF.data();
}

// Band-l rotation about z by angle with cos/sin of m*angle given for m = 1..l.
template <class T> inline void zBand(int l, const T* c, const T* s, T* v) {
  for (int m = 1; m <= l; ++m) {
    const T a = v[l + m], b = v[l - m]; // cos-type (+m) and sin-type (-m)
    v[l + m] = a * c[m] - b * s[m];
    v[l - m] = a * s[m] + b * c[m];
  }
}

// out = A in for one band in compressed rows (A = X or X^T).
template <class T>
[[gnu::always_inline]] inline void xBandSparse(const SparseEntry<T>* e, const int* rowStart, int n,
                                               const T* in, T* out) {
  for (int i = 0; i < n; ++i) {
    T acc = 0;
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) acc += e[k].value * in[e[k].col];
    out[i] = acc;
  }
}

// ---- The unrolled path (orders up to kUnrolledMaxOrder) -------------------------------------

constexpr int kUnrolledMaxOrder = 8;

using detail::kXQuarterTurn;

template <int L, bool Transposed> constexpr double xEntry(int i, int j) {
  constexpr int n = 2 * L + 1;
  return Transposed ? kXQuarterTurn<L>[std::size_t(j * n + i)]
                    : kXQuarterTurn<L>[std::size_t(i * n + j)];
}
template <int L, bool Transposed> constexpr int firstNonZero(int i) {
  for (int j = 0; j < 2 * L + 1; ++j)
    if (xEntry<L, Transposed>(i, j) != 0.0) return j;
  return -1;
}

template <int L, bool Tr, int I, int First, int J, class S, class V>
[[gnu::always_inline]] inline void xTerm(V& acc, const V* in) {
  constexpr double value = xEntry<L, Tr>(I, J);
  if constexpr (J > First && value != 0.0) acc += in[J] * S(value);
}
template <int L, bool Tr, int I, class S, class V, int... J>
[[gnu::always_inline]] inline V xRow(const V* in, std::integer_sequence<int, J...>) {
  constexpr int first = firstNonZero<L, Tr>(I);
  static_assert(first >= 0, "a rotation block has no zero row");
  V acc = in[first] * S(xEntry<L, Tr>(I, first));
  (xTerm<L, Tr, I, first, J, S>(acc, in), ...);
  return acc;
}
// out = X in (or X^T in) for band L, every zero of X skipped at compile time.
template <int L, bool Tr, class S, class V, int... I>
[[gnu::always_inline]] inline void xApply(const V* in, V* out, std::integer_sequence<int, I...>) {
  ((out[I] = xRow<L, Tr, I, S>(in, std::make_integer_sequence<int, 2 * L + 1>{})), ...);
}

// cos/sin of m*angle, m = 0 .. N-1, for the three zyz Euler angles.
template <class S, int N> struct EulerTrig { S cA[N], sA[N], cB[N], sB[N], cG[N], sG[N]; };

template <int L, class S, class V, int N>
[[gnu::always_inline]] inline void zBandFixed(const S* c, const S* s, V* v) {
  for (int m = 1; m <= L; ++m) {
    const V a = v[L + m], b = v[L - m]; // cos-type (+m) and sin-type (-m)
    v[L + m] = a * c[m] - b * s[m];
    v[L - m] = a * s[m] + b * c[m];
  }
}

// Band L >= 3 by zxzxz: Rz(alpha) X^T Rz(beta) X Rz(gamma).
template <int L, class S, class V, int N>
[[gnu::always_inline]] inline void rotateBandZxzxz(const EulerTrig<S, N>& t, const V* in, V* out) {
  constexpr auto rows = std::make_integer_sequence<int, 2 * L + 1>{};
  V a[2 * L + 1], b[2 * L + 1];
  for (int i = 0; i < 2 * L + 1; ++i) a[i] = in[i];
  zBandFixed<L, S, V, N>(t.cG, t.sG, a);
  xApply<L, false, S>(a, b, rows);
  zBandFixed<L, S, V, N>(t.cB, t.sB, b);
  xApply<L, true, S>(b, a, rows);
  zBandFixed<L, S, V, N>(t.cA, t.sA, a);
  for (int i = 0; i < 2 * L + 1; ++i) out[i] = a[i];
}

// zyz Euler angles of R = Rz(alpha) Ry(beta) Rz(gamma), as cos/sin of their multiples.
template <class S, int N>
[[gnu::always_inline]] inline EulerTrig<S, N> eulerTrig(const glm::mat<3, 3, S>& R) {
  const detail::EulerCosSin<S> e = detail::eulerCosSin(R);
  const S ca = e.ca, sa = e.sa, cb = e.cb, sbn = e.sb, cg = e.cg, sg = e.sg;
  EulerTrig<S, N> t;
  t.cA[0] = t.cB[0] = t.cG[0] = 1;
  t.sA[0] = t.sB[0] = t.sG[0] = 0;
  for (int m = 1; m < N; ++m) {
    t.cA[m] = t.cA[m - 1] * ca - t.sA[m - 1] * sa;
    t.sA[m] = t.sA[m - 1] * ca + t.cA[m - 1] * sa;
    t.cB[m] = t.cB[m - 1] * cb - t.sB[m - 1] * sbn;
    t.sB[m] = t.sB[m - 1] * cb + t.cB[m - 1] * sbn;
    t.cG[m] = t.cG[m - 1] * cg - t.sG[m - 1] * sg;
    t.sG[m] = t.sG[m - 1] * cg + t.cG[m - 1] * sg;
  }
  return t;
}

// Bands 0-2 in closed form, value type V (a scalar, or glm::vec3/dvec3 for fused RGB).
template <class S, class V>
[[gnu::always_inline]] inline void rotateBand1(const glm::mat<3, 3, S>& R, const V* in, V* out) {
  // f_1(w) = k v.w with v = (-c_{1,1}, -c_{1,-1}, c_{1,0}) (band1() in sh_bands.hpp): rotating f
  // rotates v. glm is column-major: (R v)_i = sum_j R[j][i] v_j.
  const V v0 = -in[3], v1 = -in[1], v2 = in[2];
  // always_inline: a -march=native build left these lambdas as calls (rotate(ShRgb) order 3
  // 1.15x slower than the default build).
  auto row = [&](int i) __attribute__((always_inline)) {
    return v0 * R[0][i] + v1 * R[1][i] + v2 * R[2][i];
  };
  out[1] = -row(1);
  out[2] = row(2);
  out[3] = -row(0);
}
template <class S, class V>
[[gnu::always_inline]] inline void rotateBand2(const glm::mat<3, 3, S>& R, const V* c, V* o) {
  // f_2(w) = w^T Q w with Q symmetric and traceless (band 2 of evalUnrolled): rotating f gives
  // Q' = R Q R^T, of which only the six distinct entries are formed.
  constexpr S kA = S(1.0925484305920792 / 2), kC = S(0.31539156525252005),
              kD = S(0.5462742152960396);
  constexpr S kInvA = S(1) / kA, kInv2C = S(1) / (S(2) * kC), kInv2D = S(1) / (S(2) * kD);
  const V qxy = c[0] * kA, qyz = -(c[1] * kA), qxz = -(c[3] * kA);
  const V a = c[2] * kC, b = c[4] * kD;
  const V Q[3][3] = {{b - a, qxy, qxz}, {qxy, -a - b, qyz}, {qxz, qyz, a * S(2)}};
  // P = Q R^T: P[k][j] = sum_l Q[k][l] R_jl, with R_jl = R[l][j].
  V P[3][3];
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) P[k][j] = Q[k][0] * R[0][j] + Q[k][1] * R[1][j] + Q[k][2] * R[2][j];
  // Q'_ij = sum_k R_ik P[k][j].
  auto entry = [&](int i, int j) __attribute__((always_inline)) {
    return P[0][j] * R[0][i] + P[1][j] * R[1][i] + P[2][j] * R[2][i];
  };
  o[0] = entry(0, 1) * kInvA;
  o[1] = -(entry(1, 2) * kInvA);
  o[2] = entry(2, 2) * kInv2C;
  o[3] = -(entry(0, 2) * kInvA);
  o[4] = (entry(0, 0) - entry(1, 1)) * kInv2D;
}

template <int Order, class S, class V, int... L>
[[gnu::always_inline]] inline void rotateHighBands(const EulerTrig<S, Order>& t, const V* in,
                                                   V* out, std::integer_sequence<int, L...>) {
  (rotateBandZxzxz<L + 3, S, V, Order>(t, in + (L + 3) * (L + 3), out + (L + 3) * (L + 3)), ...);
}

template <int Order, class S, class V>
[[gnu::always_inline]] inline void rotateFixed(const glm::mat<3, 3, S>& R, const V* in, V* out) {
  out[0] = in[0];
  if constexpr (Order >= 2) rotateBand1<S, V>(R, in, out);
  if constexpr (Order >= 3) rotateBand2<S, V>(R, in + 4, out + 4);
  if constexpr (Order >= 4) {
    const EulerTrig<S, Order> t = eulerTrig<S, Order>(R);
    rotateHighBands<Order, S, V>(t, in, out, std::make_integer_sequence<int, Order - 3>{});
  }
}

template <class S, class V>
[[gnu::always_inline]] inline bool rotateUnrolled(int order, const glm::mat<3, 3, S>& R,
                                                  const V* in, V* out) {
  switch (order) {
  case 1:
    rotateFixed<1, S, V>(R, in, out);
    return true;
  case 2:
    rotateFixed<2, S, V>(R, in, out);
    return true;
  case 3:
    rotateFixed<3, S, V>(R, in, out);
    return true;
  case 4:
    rotateFixed<4, S, V>(R, in, out);
    return true;
  case 5:
    rotateFixed<5, S, V>(R, in, out);
    return true;
  case 6:
    rotateFixed<6, S, V>(R, in, out);
    return true;
  case 7:
    rotateFixed<7, S, V>(R, in, out);
    return true;
  case 8:
    rotateFixed<8, S, V>(R, in, out);
    return true;
  default:
    return false;
  }
}
static_assert(kUnrolledMaxOrder == 8, "rotateUnrolled's cases cover the unrolled orders");

// ---- The general path (any order): the same factorisation with run-time band sizes -----------

template <class T>
void rotateCoeffsGeneral(int order, const glm::mat<3, 3, T>& R, const T* in, T* out) {
  rotateFixed<4, T, T>(R, in, out); // bands 0-3
  constexpr int kMaxBand = kMaxOrder;
  const EulerTrig<T, kMaxBand> t = eulerTrig<T, kMaxBand>(R);
  const SparseEntry<T>*X = xEntries<T>(false), *Xt = xEntries<T>(true);
  const int *rows = xQuarterTurn().rowStart.data(), *rowsT = xQuarterTurn().rowStartT.data();
  T tmp[2 * kMaxBand + 1], tmp2[2 * kMaxBand + 1];
  for (int l = 4; l < order; ++l) {
    const int n = 2 * l + 1;
    for (int i = 0; i < n; ++i) tmp[i] = in[l * l + i];
    zBand(l, t.cG, t.sG, tmp);
    xBandSparse(X, rows + l * l + l, n, tmp, tmp2);
    zBand(l, t.cB, t.sB, tmp2);
    xBandSparse(Xt, rowsT + l * l + l, n, tmp2, tmp);
    zBand(l, t.cA, t.sA, tmp);
    for (int i = 0; i < n; ++i) out[l * l + i] = tmp[i];
  }
}

template <class T>
[[gnu::always_inline]] inline void rotateCoeffsImpl(int order, const glm::mat<3, 3, T>& R,
                                                    const T* in, T* out) {
  if (!rotateUnrolled<T, T>(order, R, in, out)) rotateCoeffsGeneral(order, R, in, out);
}

} // namespace

void checkRotation(const glm::dmat3& R) {
  // One pass for the common case: the squared deviation of R^T R from I is NaN for any non-finite
  // entry, so a single comparison also rejects those.
  const glm::dvec3 c0 = R[0], c1 = R[1], c2 = R[2];
  auto sq = [](double v) { return v * v; };
  const double deviation = sq(glm::dot(c0, c0) - 1.0) + sq(glm::dot(c1, c1) - 1.0) +
                           sq(glm::dot(c2, c2) - 1.0) + 2.0 * sq(glm::dot(c0, c1)) +
                           2.0 * sq(glm::dot(c0, c2)) + 2.0 * sq(glm::dot(c1, c2));
  const double det = glm::dot(c0, glm::cross(c1, c2));
  if (deviation <= 1e-12 && det > 0.0) return;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(R[c][r])) throw Error("rotation matrix has a non-finite entry");
  const glm::dmat3 rtr = glm::transpose(R) * R;
  double err = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(rtr[c][r] - (c == r ? 1.0 : 0.0)));
  if (err > 1e-6)
    throw Error("matrix is not orthonormal (|R^T R - I| = " + std::to_string(err) + ")");
  if (det < 0.0) throw Error("matrix is a reflection (determinant -1), not a rotation");
}

ShRotation ShRotation::fromMatrix(int order, const glm::dmat3& R) {
  checkOrder(order);
  checkRotation(R);
  ShRotation rot;
  rot.order_ = order;
  rot.blocks_.resize(blockOffset(order));
  double r[3][3];
  toRows(R, r);
  buildBlocks(order, r, rot.blocks_.data());
  return rot;
}

ShRotation ShRotation::fromQuaternion(int order, const glm::dquat& q) {
  const double len = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!std::isfinite(len) || len < 1e-12) throw Error("quaternion must be finite and non-zero");
  return fromMatrix(order, glm::mat3_cast(q / len));
}

double ShRotation::element(int l, int m, int n) const {
  return blocks_[blockOffset(l) + (m + l) * (2 * l + 1) + (n + l)];
}

void ShRotation::apply(const double* in, double* out) const {
  for (int l = 0; l < order_; ++l) {
    const int n = 2 * l + 1;
    const double* B = blocks_.data() + blockOffset(l);
    for (int i = 0; i < n; ++i) {
      double acc = 0.0;
      for (int j = 0; j < n; ++j) acc += B[i * n + j] * in[l * l + j];
      out[l * l + i] = acc;
    }
  }
}

ShRgb ShRotation::apply(const ShRgb& in) const {
  if (in.order > order_) throw Error("rotation order is lower than the coefficient set's order");
  const ShRgb cs = toConvention(in, ShConvention::CondonShortley);
  ShRgb out(in.order);
  std::vector<double> a(coeffCount(in.order)), b(coeffCount(in.order));
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < coeffCount(in.order); ++i) a[i] = cs.coeffs[i][ch];
    for (int l = 0; l < in.order; ++l) {
      const int n = 2 * l + 1;
      const double* B = blocks_.data() + blockOffset(l);
      for (int i = 0; i < n; ++i) {
        double acc = 0.0;
        for (int j = 0; j < n; ++j) acc += B[i * n + j] * a[l * l + j];
        b[l * l + i] = acc;
      }
    }
    for (int i = 0; i < coeffCount(in.order); ++i) out.coeffs[i][ch] = b[i];
  }
  return toConvention(out, in.convention);
}

void rotateCoeffs(int order, const glm::dmat3& R, const double* in, double* out) {
  rotateCoeffsImpl(order, R, in, out);
}
namespace detail {

void rotateCoeffsPortable(int order, const glm::mat3& R, const float* in, float* out) {
  rotateCoeffsImpl(order, R, in, out);
}

void rotateCoeffsPortableRgb(int order, const glm::mat3& R, const glm::vec3* in, glm::vec3* out) {
  if (rotateUnrolled<float, glm::vec3>(order, R, in, out)) return;
  std::vector<float> a(coeffCount(order)), b(coeffCount(order));
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < coeffCount(order); ++i) a[i] = in[i][ch];
    rotateCoeffsGeneral(order, R, a.data(), b.data());
    for (int i = 0; i < coeffCount(order); ++i) out[i][ch] = b[i];
  }
}

} // namespace detail

void rotateCoeffs(int order, const glm::mat3& R, const float* in, float* out) {
  if (!detail::rotateAvx512(order, R, in, out)) detail::rotateCoeffsPortable(order, R, in, out);
}

void rotateCoeffs(int order, const glm::mat3& R, const glm::vec3* in, glm::vec3* out) {
  static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 is three packed floats");
  if (!detail::rotateAvx512Rgb(order, R, &in[0].x, &out[0].x))
    detail::rotateCoeffsPortableRgb(order, R, in, out);
}

void rotateZ(int order, double angle, double* coeffs) {
  const double c1 = std::cos(angle), s1 = std::sin(angle);
  double c = 1.0, s = 0.0;
  for (int m = 1; m < order; ++m) {
    const double cn = c * c1 - s * s1;
    s = s * c1 + c * s1;
    c = cn;
    for (int l = m; l < order; ++l) {
      double& a = coeffs[shIndex(l, m)];
      double& b = coeffs[shIndex(l, -m)];
      const double na = a * c - b * s;
      b = a * s + b * c;
      a = na;
    }
  }
}

ShRgb rotate(const ShRgb& in, const glm::dmat3& R) {
  checkRotation(R);
  ShRgb out(in.order, in.convention);
  // The rotation of the no-CS coefficients is S M S with S = diag((-1)^m): flip, rotate, flip.
  const bool flip = in.convention != ShConvention::CondonShortley;
  const ShRgb flipped = flip ? toConvention(in, ShConvention::CondonShortley) : ShRgb();
  const glm::dvec3* src = flip ? flipped.coeffs.data() : in.coeffs.data();
  if (!rotateUnrolled<double, glm::dvec3>(in.order, R, src, out.coeffs.data())) {
    std::vector<double> a(coeffCount(in.order)), b(coeffCount(in.order));
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 0; i < coeffCount(in.order); ++i) a[i] = src[i][ch];
      rotateCoeffsGeneral(in.order, R, a.data(), b.data());
      for (int i = 0; i < coeffCount(in.order); ++i) out.coeffs[i][ch] = b[i];
    }
  }
  if (flip)
    for (int l = 1; l < in.order; ++l)
      for (int m = 1; m <= l; m += 2) {
        out.coeffs[shIndex(l, m)] = -out.coeffs[shIndex(l, m)];
        out.coeffs[shIndex(l, -m)] = -out.coeffs[shIndex(l, -m)];
      }
  return out;
}

ShRgb mirrorX(const ShRgb& in) {
  ShRgb out = in;
  for (int l = 0; l < in.order; ++l)
    for (int m = -l; m <= l; ++m) {
      const bool flips = m > 0 ? (m % 2 == 1) : m < 0 ? (-m % 2 == 0) : false;
      if (flips) out.coeffs[std::size_t(l * (l + 1) + m)] *= -1.0;
    }
  return out;
}

} // namespace prtlight
