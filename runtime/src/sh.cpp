#include <prtlight/sh.hpp>

#include <prtlight/error.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

namespace prtlight {

void checkOrder(int order) {
  if (order < 1 || order > kMaxOrder)
    throw Error("SH order " + std::to_string(order) + " is out of range (1.." +
                std::to_string(kMaxOrder) + ")");
}

glm::dvec3 unitDirection(const glm::dvec3& dir, const char* what) {
  const double len = glm::length(dir);
  if (!std::isfinite(len) || len < 1e-300)
    throw Error(std::string(what) + " must be a finite, non-zero vector");
  return dir / len;
}

namespace {

// Recurrence constants for the normalised associated Legendre functions, with the s^m factor
// taken out (Q_l^m = Pbar_l^m / sin^m theta) so that no trigonometry or division is needed:
//   Q_m^m     = -sqrt((2m+1)/(2m)) Q_{m-1}^{m-1},  Q_0^0 = 1/sqrt(4 pi)
//   Q_{m+1}^m = sqrt(2m+3) z Q_m^m
//   Q_l^m     = a_lm (z Q_{l-1}^m - b_lm Q_{l-2}^m)
//   a_lm = sqrt((4l^2-1)/(l^2-m^2)),  b_lm = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1))
// and y_lm = sqrt2 Q_l^m Re((x+iy)^m), y_l,-m = sqrt2 Q_l^m Im((x+iy)^m), y_l0 = Q_l^0.
struct LegendreTable {
  double diag[kMaxOrder];                       // Q_m^m
  double a[kMaxOrder * kMaxOrder];              // indexed l*kMaxOrder+m
  double b[kMaxOrder * kMaxOrder];
  LegendreTable() {
    diag[0] = 0.5 / std::sqrt(std::numbers::pi);
    for (int m = 1; m < kMaxOrder; ++m)
      diag[m] = -std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * diag[m - 1];
    for (int l = 0; l < kMaxOrder; ++l)
      for (int m = 0; m < l; ++m) {
        const double l2 = double(l) * l, m2 = double(m) * m, lm1 = double(l - 1) * (l - 1);
        a[l * kMaxOrder + m] = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        b[l * kMaxOrder + m] = l >= 2 ? std::sqrt((lm1 - m2) / (4.0 * lm1 - 1.0)) : 0.0;
      }
  }
};

const LegendreTable& legendreTable() {
  static const LegendreTable table;
  return table;
}

template <class T> void evalBasisGeneral(int order, const glm::vec<3, T>& d, T* out) {
  const LegendreTable& t = legendreTable();
  const T sqrt2 = T(std::numbers::sqrt2);
  T re = 1, im = 0; // (x + i y)^m
  for (int m = 0; m < order; ++m) {
    auto store = [&](int l, T q) {
      if (m == 0) {
        out[shIndex(l, 0)] = q;
      } else {
        out[shIndex(l, m)] = sqrt2 * q * re;
        out[shIndex(l, -m)] = sqrt2 * q * im;
      }
    };
    T q2 = 0, q1 = T(t.diag[m]); // Q_{l-2}^m, Q_{l-1}^m
    store(m, q1);
    if (m + 1 < order) {
      const T q = T(std::sqrt(2.0 * m + 3.0)) * d.z * q1;
      store(m + 1, q);
      q2 = q1;
      q1 = q;
    }
    for (int l = m + 2; l < order; ++l) {
      const T q = T(t.a[l * kMaxOrder + m]) * (d.z * q1 - T(t.b[l * kMaxOrder + m]) * q2);
      store(l, q);
      q2 = q1;
      q1 = q;
    }
    const T nre = re * d.x - im * d.y;
    im = re * d.y + im * d.x;
    re = nre;
  }
}

// Hand-unrolled bands. Constants with their closed forms (CS phase: odd m negative).
template <class T> inline void band0(T* o) {
  o[0] = T(0.28209479177387814); // 1/(2 sqrt(pi))
}
template <class T> inline void band1(T x, T y, T z, T* o) {
  o[1] = T(-0.4886025119029199) * y; // -sqrt(3/(4pi)) y
  o[2] = T(0.4886025119029199) * z;
  o[3] = T(-0.4886025119029199) * x;
}
template <class T> inline void band2(T x, T y, T z, T* o) {
  const T z2 = z * z;
  o[4] = T(1.0925484305920792) * x * y;                     // sqrt(15/(4pi)) xy
  o[5] = T(-1.0925484305920792) * y * z;                    // -sqrt(15/(4pi)) yz
  o[6] = T(0.9461746957575601) * z2 - T(0.31539156525252005); // sqrt(5/(16pi)) (3z^2-1)
  o[7] = T(-1.0925484305920792) * x * z;                    // -sqrt(15/(4pi)) xz
  o[8] = T(0.5462742152960396) * (x * x - y * y);           // sqrt(15/(16pi)) (x^2-y^2)
}
template <class T> inline void band3(T x, T y, T z, T* o) {
  const T x2 = x * x, y2 = y * y, z2 = z * z;
  o[9] = T(-0.5900435899266435) * y * (T(3) * x2 - y2);   // -sqrt(35/(32pi)) y(3x^2-y^2)
  o[10] = T(2.890611442640554) * x * y * z;               // sqrt(105/(4pi)) xyz
  o[11] = T(-0.4570457994644658) * y * (T(5) * z2 - T(1)); // -sqrt(21/(32pi)) y(5z^2-1)
  o[12] = T(0.3731763325901154) * z * (T(5) * z2 - T(3)); // sqrt(7/(16pi)) z(5z^2-3)
  o[13] = T(-0.4570457994644658) * x * (T(5) * z2 - T(1));
  o[14] = T(1.445305721320277) * z * (x2 - y2);           // sqrt(105/(16pi)) z(x^2-y^2)
  o[15] = T(-0.5900435899266435) * x * (x2 - T(3) * y2);
}
template <class T> inline void band4(T x, T y, T z, T* o) {
  const T x2 = x * x, y2 = y * y, z2 = z * z;
  o[16] = T(2.5033429417967046) * x * y * (x2 - y2);           // 3/4 sqrt(35/pi)
  o[17] = T(-1.7701307697799304) * y * z * (T(3) * x2 - y2);   // -3/4 sqrt(35/(2pi))
  o[18] = T(0.9461746957575601) * x * y * (T(7) * z2 - T(1));  // 3/4 sqrt(5/pi)
  o[19] = T(-0.6690465435572892) * y * z * (T(7) * z2 - T(3)); // -3/4 sqrt(5/(2pi))
  o[20] = T(0.10578554691520431) * (T(35) * z2 * z2 - T(30) * z2 + T(3)); // 3/16 sqrt(1/pi)
  o[21] = T(-0.6690465435572892) * x * z * (T(7) * z2 - T(3));
  o[22] = T(0.47308734787878004) * (x2 - y2) * (T(7) * z2 - T(1)); // 3/8 sqrt(5/pi)
  o[23] = T(-1.7701307697799304) * x * z * (x2 - T(3) * y2);
  o[24] = T(0.6258357354491761) * (x2 * (x2 - T(3) * y2) - y2 * (T(3) * x2 - y2)); // 3/16 sqrt(35/pi)
}

template <int Order, class T> inline void evalUnrolled(T x, T y, T z, T* o) {
  band0(o);
  if constexpr (Order > 1) band1(x, y, z, o);
  if constexpr (Order > 2) band2(x, y, z, o);
  if constexpr (Order > 3) band3(x, y, z, o);
  if constexpr (Order > 4) band4(x, y, z, o);
}

// One lane of the batch: the same polynomials, written to SoA output. Kept as a plain loop so the
// compiler vectorises it in each target_clones variant.
template <int Order>
inline void batchUnrolled(std::size_t n, const float* __restrict x, const float* __restrict y,
                          const float* __restrict z, float* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) {
    float o[Order * Order];
    evalUnrolled<Order>(x[i], y[i], z[i], o);
    for (int k = 0; k < Order * Order; ++k) out[k * n + i] = o[k];
  }
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void
batchDispatch(int order, std::size_t n, const float* x, const float* y, const float* z, float* out) {
  switch (order) {
  case 2: batchUnrolled<2>(n, x, y, z, out); return;
  case 3: batchUnrolled<3>(n, x, y, z, out); return;
  case 4: batchUnrolled<4>(n, x, y, z, out); return;
  case 5: batchUnrolled<5>(n, x, y, z, out); return;
  default: break;
  }
}

} // namespace

void evalBasis(int order, const glm::dvec3& dir, double* out) { evalBasisGeneral(order, dir, out); }
void evalBasis(int order, const glm::vec3& dir, float* out) { evalBasisGeneral(order, dir, out); }

void evalBasis2(const glm::vec3& d, float* out) { evalUnrolled<2>(d.x, d.y, d.z, out); }
void evalBasis3(const glm::vec3& d, float* out) { evalUnrolled<3>(d.x, d.y, d.z, out); }
void evalBasis4(const glm::vec3& d, float* out) { evalUnrolled<4>(d.x, d.y, d.z, out); }
void evalBasis5(const glm::vec3& d, float* out) { evalUnrolled<5>(d.x, d.y, d.z, out); }

void evalBasisFast(int order, const glm::vec3& d, float* out) {
  switch (order) {
  case 1: out[0] = 0.28209479177387814f; return;
  case 2: evalBasis2(d, out); return;
  case 3: evalBasis3(d, out); return;
  case 4: evalBasis4(d, out); return;
  case 5: evalBasis5(d, out); return;
  default: evalBasis(order, d, out);
  }
}

void evalBasisBatch(int order, std::size_t count, const float* x, const float* y, const float* z,
                    float* out) {
  if (order >= 2 && order <= 5) {
    batchDispatch(order, count, x, y, z, out);
    return;
  }
  std::vector<float> tmp(coeffCount(order));
  for (std::size_t i = 0; i < count; ++i) {
    evalBasisFast(order, glm::vec3(x[i], y[i], z[i]), tmp.data());
    for (int k = 0; k < coeffCount(order); ++k) out[k * count + i] = tmp[k];
  }
}

void legendreP(int n, double x, double* out) {
  if (n <= 0) return;
  out[0] = 1.0;
  if (n > 1) out[1] = x;
  for (int l = 2; l < n; ++l) out[l] = ((2 * l - 1) * x * out[l - 1] - (l - 1) * out[l - 2]) / l;
}

} // namespace prtlight
