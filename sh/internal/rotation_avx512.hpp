#pragma once
// Private to prtlight::sh: the AVX-512 rotation kernel (rotation_avx512.cpp). Each returns false,
// doing nothing, when the CPU lacks AVX-512 or the order is outside 2..8; the caller then takes the
// portable path.
#include <glm/mat3x3.hpp>

namespace prtlight::detail {

extern const bool kHasAvx512;

// out = rotation of in (order^2 floats; no aliasing).
bool rotateAvx512(int order, const glm::mat3& R, const float* in, float* out);
// The same for three planar channels at once, sharing the angle set-up.
bool rotateAvx512Planar(int order, const glm::mat3& R, const float* const in[3],
                        float* const out[3]);

} // namespace prtlight::detail
