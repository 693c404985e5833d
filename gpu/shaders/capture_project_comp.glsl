#include "common.glsl"
#include "sh_basis.glsl"
// Projects the six faces of a cube capture to SH on the GPU: every texel's radiance times its
// exact solid angle (the corner-area formula of cubeTexelSolidAngle) times the basis in its
// direction, summed per 8 x 8 work group in shared memory; the CPU adds the groups' sums.
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2DArray uFaces; // layer = face, GL rows (bottom first)
uniform mat3 uFaceMaps[6];                         // d = M (sc, tc, 1), as cubeFaceDirection
uniform int uFaceSize;
layout(std430, binding = 0) buffer Partials {
  float partial[]; // [group][3 * PRT_SH_COEFFS]
};
const int kValues = 3 * PRT_SH_COEFFS;
shared float sums[64][kValues];

float cornerArea(float x, float y) {
  return atan(x * y, sqrt(x * x + y * y + 1.0));
}

void main() {
  uint lid = gl_LocalInvocationIndex;
  ivec2 xy = ivec2(gl_GlobalInvocationID.xy);
  int face = int(gl_GlobalInvocationID.z);
  for (int e = 0; e < kValues; ++e) sums[lid][e] = 0.0;
  if (xy.x < uFaceSize && xy.y < uFaceSize) {
    int i = xy.x, j = uFaceSize - 1 - xy.y; // CubeMap rows start at the top
    float size = float(uFaceSize);
    float sc = 2.0 * (float(i) + 0.5) / size - 1.0, tc = 2.0 * (float(j) + 0.5) / size - 1.0;
    vec3 d = normalize(uFaceMaps[face] * vec3(sc, tc, 1.0));
    float x0 = 2.0 * float(i) / size - 1.0, x1 = 2.0 * float(i + 1) / size - 1.0;
    float y0 = 2.0 * float(j) / size - 1.0, y1 = 2.0 * float(j + 1) / size - 1.0;
    float omega = cornerArea(x0, y0) - cornerArea(x0, y1) - cornerArea(x1, y0) + cornerArea(x1, y1);
    vec3 l = texelFetch(uFaces, ivec3(xy, face), 0).rgb * omega;
    float y[PRT_SH_COEFFS];
    prtShBasis(d, y);
    for (int k = 0; k < PRT_SH_COEFFS; ++k) {
      sums[lid][3 * k] = y[k] * l.r;
      sums[lid][3 * k + 1] = y[k] * l.g;
      sums[lid][3 * k + 2] = y[k] * l.b;
    }
  }
  barrier();
  for (uint s = 32u; s > 0u; s >>= 1u) {
    if (lid < s)
      for (int e = 0; e < kValues; ++e) sums[lid][e] += sums[lid + s][e];
    barrier();
  }
  if (lid == 0u) {
    uint g = (gl_WorkGroupID.z * gl_NumWorkGroups.y + gl_WorkGroupID.y) * gl_NumWorkGroups.x +
             gl_WorkGroupID.x;
    for (int e = 0; e < kValues; ++e) partial[g * uint(kValues) + uint(e)] = sums[0][e];
  }
}
