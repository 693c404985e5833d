#pragma once
// The std140 uniform blocks shared with gpu/shaders/blocks.glsl, as plain C++ (no GL here): gl/
// uploads them as they are. Mirrored by hand member for member; tests compare offsetof() with
// the std140 rules applied to blocks.glsl (GL-free) and with the offsets
// glGetActiveUniformsiv(GL_UNIFORM_OFFSET) reports for the linked program. Every member has a
// constexpr default, and the setters below (constexpr too, so a block can be built at compile
// time) check their index, so that no caller writes padding or past the fixed arrays.
#include <cstddef>
#include <cstdint>

#include <glm/vec3.hpp>

#include <prtlight/core/error.hpp>

namespace prtlight {

inline constexpr int kMaxSphericalLights = 16; // PRT_MAX_SPHERICAL_LIGHTS in GLSL
inline constexpr int kMaxProbeSamples = 8;     // PRT_MAX_PROBE_SAMPLES
inline constexpr int kBlockCoeffs = 25;        // room for order 5; the shader reads PRT_SH_ORDER^2

struct Std140Vec4 {
  float x = 0, y = 0, z = 0, w = 0;
  static constexpr Std140Vec4 from(const glm::vec3& v, float w = 0.0f) {
    return {v.x, v.y, v.z, w};
  }
};

// struct SphericalLight { vec4 positionRadius; vec4 radiance; };
struct Std140SphericalLight {
  Std140Vec4 positionRadius; // xyz centre, w radius
  Std140Vec4 radiance;       // rgb, w unused
};

// uniform SphericalLights { int count; SphericalLight lights[PRT_MAX_SPHERICAL_LIGHTS]; };
struct SphericalLightsBlock {
  std::int32_t count = 0;
  std::int32_t pad0[3] = {}; // an array of structs starts on a 16-byte boundary
  Std140SphericalLight lights[kMaxSphericalLights];

  // Appends a light; throws Error when the block is full.
  constexpr void add(const glm::vec3& centre, float radius, const glm::vec3& radiance) {
    if (count < 0 || count >= kMaxSphericalLights)
      throw Error("the spherical-light block holds at most 16 lights");
    lights[count].positionRadius = Std140Vec4::from(centre, radius);
    lights[count].radiance = Std140Vec4::from(radiance);
    ++count;
  }
};

// uniform EnvironmentSh { vec4 irradiance[25]; }: irradiance SH (already convolved with A_l), rgb.
struct EnvironmentShBlock {
  Std140Vec4 irradiance[kBlockCoeffs];

  // Coefficient i (index l(l+1)+m, i < 25) of the irradiance SH; throws Error out of range.
  constexpr void set(int i, const glm::vec3& rgb) {
    if (i < 0 || i >= kBlockCoeffs) throw Error("environment block coefficient out of range");
    irradiance[i] = Std140Vec4::from(rgb);
  }
};

// struct ProbeSample { vec4 position; vec4 coeffs[25]; vec4 gradX[25]; vec4 gradY[25]; vec4
// gradZ[25]; }; Coefficients and gradients are irradiance SH (convolved with A_l), so that
// extrapolation and blending happen on what the shader sums directly: the convolution is linear.
struct Std140ProbeSample {
  Std140Vec4 position; // xyz, w unused
  Std140Vec4 coeffs[kBlockCoeffs];
  Std140Vec4 gradX[kBlockCoeffs];
  Std140Vec4 gradY[kBlockCoeffs];
  Std140Vec4 gradZ[kBlockCoeffs];
};

// uniform ProbeSamples { int count; ProbeSample samples[PRT_MAX_PROBE_SAMPLES]; };
struct ProbeSamplesBlock {
  std::int32_t count = 0;
  std::int32_t pad0[3] = {};
  Std140ProbeSample samples[kMaxProbeSamples];

  // Appends a sample at position and returns it for its coefficients and gradients; throws Error
  // when the block is full.
  constexpr Std140ProbeSample& add(const glm::vec3& position) {
    if (count < 0 || count >= kMaxProbeSamples)
      throw Error("the probe-sample block holds at most 8 samples");
    samples[count] = Std140ProbeSample{};
    samples[count].position = Std140Vec4::from(position);
    return samples[count++];
  }
};

static_assert(sizeof(Std140Vec4) == 16);
static_assert(sizeof(Std140SphericalLight) == 32);
static_assert(offsetof(SphericalLightsBlock, lights) == 16);
static_assert(sizeof(SphericalLightsBlock) == 16 + 32 * kMaxSphericalLights);
static_assert(sizeof(EnvironmentShBlock) == 16 * kBlockCoeffs);
static_assert(sizeof(Std140ProbeSample) == 16 * (1 + 4 * kBlockCoeffs));
static_assert(offsetof(ProbeSamplesBlock, samples) == 16);
static_assert(sizeof(ProbeSamplesBlock) <= 16384, "GL guarantees 16 KiB per uniform block");
static_assert(kMaxSphericalLights == 16 && kMaxProbeSamples == 8, "the setters' messages say so");

} // namespace prtlight
