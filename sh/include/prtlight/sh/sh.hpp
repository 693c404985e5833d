#pragma once
// Real spherical harmonics: orthonormal over the sphere, index i = l(l+1)+m, Condon-Shortley phase
// (Sloan08 "Stupid Spherical Harmonics Tricks", DirectXMath). "Order N" means bands l < N, N^2
// coefficients. Directions are unit vectors in world coordinates; the SH pole is +z.
#include <cstddef>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace prtlight {

// Highest order accepted. The normalised Legendre recurrence is stable far beyond this; the cap
// keeps every table (rotation blocks are O(N^3)) within a few megabytes.
inline constexpr int kMaxOrder = 64;

constexpr int coeffCount(int order) {
  return order * order;
}
constexpr int shIndex(int l, int m) {
  return l * (l + 1) + m;
}

// Throws Error unless 1 <= order <= kMaxOrder.
void checkOrder(int order);

// Normalises dir; throws Error for a zero, NaN or infinite vector.
glm::dvec3 unitDirection(const glm::dvec3& dir, const char* what = "direction");

// General path, any order: fills out[0 .. order^2) with y_i(dir). dir must be unit length.
// Uses the fully normalised associated Legendre recurrence, which has no factorials and stays
// accurate at high order (no overflow in float up to kMaxOrder).
void evalBasis(int order, const glm::dvec3& dir, double* out);
void evalBasis(int order, const glm::vec3& dir, float* out);

// Hand-unrolled polynomial forms for orders 2-5 (float), the orders games use.
void evalBasis2(const glm::vec3& d, float* out);
void evalBasis3(const glm::vec3& d, float* out);
void evalBasis4(const glm::vec3& d, float* out);
void evalBasis5(const glm::vec3& d, float* out);
// Dispatches to the unrolled form for orders 2-5 and to the general path otherwise.
void evalBasisFast(int order, const glm::vec3& d, float* out);

// Batched evaluation in structure-of-arrays form: directions (x[i], y[i], z[i]), i < count, and
// out[k * count + i] = y_k(direction i). Vectorised with runtime dispatch (AVX2/FMA when present).
void evalBasisBatch(int order, std::size_t count, const float* x, const float* y, const float* z,
                    float* out);

// Legendre polynomials P_0..P_{n-1} at x, by Bonnet's recurrence.
void legendreP(int n, double x, double* out);

// y_i(dir) and its gradient on the sphere, (I - w w^T) grad y_i (orders 1..5, from the unrolled
// polynomials by forward-mode differentiation). For analytic SH gradients (Annen04): the
// derivative of y_i(w(p)) along dp is grad[i] . dw.
void evalBasisGradient(int order, const glm::dvec3& dir, double* y, glm::dvec3* grad);

} // namespace prtlight
