#pragma once
// Private to prtlight::lighting: the portable float cap-light paths that discLightFast and
// sphereLightFast take without AVX-512 or at orders other than 3 (lights.cpp), for the tests to
// check on any machine.
#include <glm/vec3.hpp>

namespace prtlight::detail {

// discLightFast's contract, orders 1..5 (the caller has checked the order).
void discLightFastPortable(int order, const glm::vec3& dir, float halfAngle, const glm::vec3& color,
                           glm::vec3* out);
// sphereLightFast's contract, orders 1..5 (the caller has checked the order).
void sphereLightFastPortable(int order, const glm::vec3& center, float radius, const glm::vec3& at,
                             const glm::vec3& color, glm::vec3* out);

} // namespace prtlight::detail
