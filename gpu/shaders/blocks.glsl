// The std140 uniform blocks; gpu/include/prtlight/gpu/blocks.hpp mirrors them member for member
// (tests compare the offsets). Binding points: 0 lights, 1 environment, 2 probe samples.
struct SphericalLight {
  vec4 positionRadius; // xyz centre, w radius
  vec4 radiance;       // rgb
};
layout(std140, binding = 0) uniform SphericalLights {
  int count;
  SphericalLight lights[PRT_MAX_SPHERICAL_LIGHTS];
} uSphericalLights;

layout(std140, binding = 1) uniform EnvironmentSh {
  vec4 irradiance[PRT_BLOCK_COEFFS]; // irradiance SH (convolved with A_l), rgb; PRT_SH_COEFFS are read
} uEnvironmentSh;

struct ProbeSample {
  vec4 position;
  vec4 coeffs[PRT_BLOCK_COEFFS]; // irradiance SH and its gradient along x, y, z
  vec4 gradX[PRT_BLOCK_COEFFS];
  vec4 gradY[PRT_BLOCK_COEFFS];
  vec4 gradZ[PRT_BLOCK_COEFFS];
};
layout(std140, binding = 2) uniform ProbeSamples {
  int count;
  ProbeSample samples[PRT_MAX_PROBE_SAMPLES];
} uProbeSamples;
