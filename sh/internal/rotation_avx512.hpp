#pragma once
// Private to prtlight::sh: the AVX-512 rotation kernel (rotation_avx512.cpp). Each returns false,
// doing nothing, when the CPU lacks AVX-512 or the order is outside 2..8; the caller then takes the
// portable path.
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace prtlight::detail {

// out = rotation of in (order^2 floats; no aliasing).
bool rotateAvx512(int order, const glm::mat3& R, const float* in, float* out);
// The same for interleaved RGB (3 order^2 floats, r0 g0 b0 r1 ...), sharing the angle set-up.
bool rotateAvx512Rgb(int order, const glm::mat3& R, const float* in, float* out);

// The portable paths that rotateCoeffs takes without AVX-512 (rotation.cpp), for the tests to
// check on any machine.
void rotateCoeffsPortable(int order, const glm::mat3& R, const float* in, float* out);
void rotateCoeffsPortableRgb(int order, const glm::mat3& R, const glm::vec3* in, glm::vec3* out);

} // namespace prtlight::detail
