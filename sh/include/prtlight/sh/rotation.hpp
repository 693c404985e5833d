#pragma once
// SH rotation. All rotations are active: rotating lighting by R moves a light at d to R d, i.e.
// f'(w) = f(R^T w), and the coefficient matrix M satisfies y(R w) = M y(w). M is block diagonal
// with one (2l+1)x(2l+1) block per band.
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

// Throws Error unless R is finite, orthonormal to 1e-6 and has determinant +1.
void checkRotation(const glm::dmat3& R);

class ShRotation {
public:
  // Band 1 is the permuted matrix itself; bands >= 2 use the Ivanic-Ruedenberg recurrence
  // (Ivanic96, with the 1998 errata), each band from band 1 and the previous band.
  static ShRotation fromMatrix(int order, const glm::dmat3& R);
  static ShRotation fromQuaternion(int order, const glm::dquat& q); // q is normalised first

  int order() const { return order_; }
  // Element (m, n) of band l, with -l <= m, n <= l.
  double element(int l, int m, int n) const;
  // out = M in, for order() bands; in and out hold order()^2 values and must not alias.
  void apply(const double* in, double* out) const;
  // Applies to the first order() bands of `in`; higher bands of a larger set are rotated too
  // only if order() covers them, so this requires in.order <= order().
  ShRgb apply(const ShRgb& in) const;

private:
  int order_ = 0;
  std::vector<double> blocks_; // band l block starts at sum_{k<l} (2k+1)^2, row-major (m, n)
  static std::size_t blockOffset(int l) { return std::size_t(l) * (2 * l - 1) * (2 * l + 1) / 3; }
};

// Fast apply without forming the matrix (float or double). Band 1 rotates as a vector, band 2 as
// the symmetric traceless quadratic form Q' = R Q R^T, and bands >= 3 by the zxzxz factorisation
// R = Rz(a) Rx(-90) Rz(b) Rx(90) Rz(g) (Kautz02). The x-rotation blocks are compile-time constants
// up to order 8, so their zeros (about three quarters) cost nothing; higher orders use cached
// sparse tables. R must be a rotation (not checked here; see checkRotation).
void rotateCoeffs(int order, const glm::dmat3& R, const double* in, double* out);
void rotateCoeffs(int order, const glm::mat3& R, const float* in, float* out);
// The same for RGB in one pass (in[i] = coefficient i), no allocation up to order 8.
void rotateCoeffs(int order, const glm::mat3& R, const glm::vec3* in, glm::vec3* out);

// Rotation about +z by angle (radians), in place: a cheap O(N^2) operation.
void rotateZ(int order, double angle, double* coeffs);

// Convenience: rotate an RGB set (any convention) with the fast path.
ShRgb rotate(const ShRgb& in, const glm::dmat3& R);

// The mirror image in x: the SH of f'(x, y, z) = f(-x, y, z), any convention. x -> -x is
// phi -> pi - phi, so cos(m phi) terms (m > 0) take (-1)^m and sin(|m| phi) terms (m < 0)
// (-1)^(|m|+1): at order 3, coefficients 3 (x), 4 (xy) and 7 (xz) change sign. three.js samples
// cube textures mirrored in x (docs/conventions.md, "Cube faces").
ShRgb mirrorX(const ShRgb& in);

} // namespace prtlight
