#include <prtlight/sh/rotation.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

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

template <class T>
void rotateCoeffsImpl(int order, const glm::mat<3, 3, T>& R, const T* in, T* out) {
  out[0] = in[0];
  if (order < 2) return;
  // Band 1: f_1(w) = k v.w with v = (-c_{1,1}, -c_{1,-1}, c_{1,0}) (band1() in sh_bands.hpp), so
  // rotating f rotates v.
  {
    const glm::vec<3, T> v(-in[3], -in[1], in[2]);
    const glm::vec<3, T> rv = R * v;
    out[1] = -rv.y;
    out[2] = rv.z;
    out[3] = -rv.x;
  }
  if (order < 3) return;
  // Band 2 as f_2(w) = w^T Q w with Q symmetric and traceless (from band2()): rotating f gives
  // Q' = R Q R^T, of which only the six distinct entries are formed.
  {
    constexpr T kA = T(1.0925484305920792 / 2), kC = T(0.31539156525252005),
                kD = T(0.5462742152960396);
    constexpr T kInvA = T(1) / kA, kInv2C = T(1) / (T(2) * kC), kInv2D = T(1) / (T(2) * kD);
    const T* c = in + 4;
    const T qxy = kA * c[0], qyz = -kA * c[1], qxz = -kA * c[3];
    const T a = kC * c[2], b = kD * c[4];
    const glm::mat<3, 3, T> Q(-a + b, qxy, qxz, // column 0
                              qxy, -a - b, qyz, // column 1
                              qxz, qyz, T(2) * a);
    const glm::mat<3, 3, T> QRt = Q * glm::transpose(R);
    // Entry (i, j) of R (Q R^T): row i of R dotted with column j of QRt.
    auto entry = [&](int i, int j) {
      return R[0][i] * QRt[j][0] + R[1][i] * QRt[j][1] + R[2][i] * QRt[j][2];
    };
    T* o = out + 4;
    o[0] = entry(0, 1) * kInvA;
    o[1] = -entry(1, 2) * kInvA;
    o[2] = entry(2, 2) * kInv2C;
    o[3] = -entry(0, 2) * kInvA;
    o[4] = (entry(0, 0) - entry(1, 1)) * kInv2D;
  }
  if (order < 4) return;
  // Bands >= 3: zyz Euler angles R = Rz(alpha) Ry(beta) Rz(gamma), Ry(beta) = Rx(-90) Rz(beta)
  // Rx(90).
  const T r02 = R[2][0], r12 = R[2][1], r22 = R[2][2], r20 = R[0][2], r21 = R[1][2];
  const T sb = std::sqrt(r02 * r02 + r12 * r12);
  T ca, sa, cb = r22, cg, sg;
  if (sb > T(8) * std::numeric_limits<T>::epsilon()) {
    ca = r02 / sb;
    sa = r12 / sb;
    cg = -r20 / sb;
    sg = r21 / sb;
  } else {
    // beta is 0 or pi: put the whole z-rotation into alpha (gamma = 0).
    cg = 1;
    sg = 0;
    const T sign = r22 >= 0 ? T(1) : T(-1);
    ca = R[0][0] * sign;
    sa = R[0][1] * sign;
    const T n = std::sqrt(ca * ca + sa * sa);
    ca /= n;
    sa /= n;
  }
  const T cbn = cb / std::sqrt(cb * cb + sb * sb), sbn = sb / std::sqrt(cb * cb + sb * sb);
  constexpr int kMaxBand = kMaxOrder;
  T cA[kMaxBand], sA[kMaxBand], cB[kMaxBand], sB[kMaxBand], cG[kMaxBand], sG[kMaxBand];
  cA[0] = cB[0] = cG[0] = 1;
  sA[0] = sB[0] = sG[0] = 0;
  for (int m = 1; m < order; ++m) {
    cA[m] = cA[m - 1] * ca - sA[m - 1] * sa;
    sA[m] = sA[m - 1] * ca + cA[m - 1] * sa;
    cB[m] = cB[m - 1] * cbn - sB[m - 1] * sbn;
    sB[m] = sB[m - 1] * cbn + cB[m - 1] * sbn;
    cG[m] = cG[m - 1] * cg - sG[m - 1] * sg;
    sG[m] = sG[m - 1] * cg + cG[m - 1] * sg;
  }
  const SparseEntry<T>*X = xEntries<T>(false), *Xt = xEntries<T>(true);
  const int *rows = xQuarterTurn().rowStart.data(), *rowsT = xQuarterTurn().rowStartT.data();
  T tmp[2 * kMaxBand + 1], tmp2[2 * kMaxBand + 1];
  for (int l = 3; l < order; ++l) {
    const int n = 2 * l + 1;

    for (int i = 0; i < n; ++i) tmp[i] = in[l * l + i];
    zBand(l, cG, sG, tmp);
    xBandSparse(X, rows + l * l + l, n, tmp, tmp2);
    zBand(l, cB, sB, tmp2);
    xBandSparse(Xt, rowsT + l * l + l, n, tmp2, tmp);
    zBand(l, cA, sA, tmp);
    for (int i = 0; i < n; ++i) out[l * l + i] = tmp[i];
  }
}

} // namespace

void checkRotation(const glm::dmat3& R) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(R[c][r])) throw Error("rotation matrix has a non-finite entry");
  const glm::dmat3 rtr = glm::transpose(R) * R;
  double err = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(rtr[c][r] - (c == r ? 1.0 : 0.0)));
  if (err > 1e-6)
    throw Error("matrix is not orthonormal (|R^T R - I| = " + std::to_string(err) + ")");
  if (glm::determinant(R) < 0.0)
    throw Error("matrix is a reflection (determinant -1), not a rotation");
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
void rotateCoeffs(int order, const glm::mat3& R, const float* in, float* out) {
  rotateCoeffsImpl(order, R, in, out);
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
  const ShRgb cs = toConvention(in, ShConvention::CondonShortley);
  ShRgb out(in.order);
  std::vector<double> a(coeffCount(in.order)), b(coeffCount(in.order));
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < coeffCount(in.order); ++i) a[i] = cs.coeffs[i][ch];
    rotateCoeffs(in.order, R, a.data(), b.data());
    for (int i = 0; i < coeffCount(in.order); ++i) out.coeffs[i][ch] = b[i];
  }
  return toConvention(out, in.convention);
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
