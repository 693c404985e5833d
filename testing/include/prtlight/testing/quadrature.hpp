#pragma once
// Independent numerical references for the tests: Gauss-Legendre nodes by Newton iteration on
// P_n (not using the library), and product quadrature over the sphere.
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace prtlight::test {

struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(n), w(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
  // integral over [a, b]
  double integrate(double a, double b, const std::function<double(double)>& f) const {
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) s += w[i] * f(0.5 * (b - a) * x[i] + 0.5 * (b + a));
    return 0.5 * (b - a) * s;
  }
};

// Product rule on the sphere: Gauss-Legendre in cos(theta) about +z, uniform in phi. Exact for
// polynomials of degree < 2n in z and < m in the azimuthal frequency.
inline void sphereQuadrature(int n, int m,
                             const std::function<void(const glm::dvec3&, double)>& f) {
  GaussLegendre gl(n);
  for (int i = 0; i < n; ++i) {
    const double z = gl.x[i], s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < m; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j + 0.5) / m;
      f(glm::dvec3(s * std::cos(phi), s * std::sin(phi), z), gl.w[i] * 2.0 * std::numbers::pi / m);
    }
  }
}

// Reference real SH from the C++17 special functions: std::sph_legendre includes (-1)^m.
inline double referenceSh(int l, int m, const glm::dvec3& d) {
  const double theta = std::acos(std::max(-1.0, std::min(1.0, d.z)));
  const double phi = std::atan2(d.y, d.x);
  const int am = std::abs(m);
  const double p = std::sph_legendre(unsigned(l), unsigned(am), theta);
  if (m == 0) return p;
  return std::numbers::sqrt2 * p * (m > 0 ? std::cos(am * phi) : std::sin(am * phi));
}

inline glm::dvec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (;;) {
    glm::dvec3 v(n(rng), n(rng), n(rng));
    const double len = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (len > 1e-6) return v / len;
  }
}

} // namespace prtlight::test
