#include "common.glsl"
#include "sh_basis.glsl"
// The distant environment behind a cube-capture face: radiance SH evaluated in the direction of
// each texel, d = uFaceMap * (sc, tc, 1) with sc, tc the texel centre on the face (rows from the
// top, as CubeMap stores them; cubeTexelDirection on the CPU).
uniform mat3 uFaceMap;
uniform float uFaceSize;
uniform vec4 uSkyRadiance[PRT_SH_COEFFS];
out vec4 fragColor;
void main() {
  float sc = 2.0 * gl_FragCoord.x / uFaceSize - 1.0;
  float tc = 1.0 - 2.0 * gl_FragCoord.y / uFaceSize;
  vec3 d = normalize(uFaceMap * vec3(sc, tc, 1.0));
  float y[PRT_SH_COEFFS];
  prtShBasis(d, y);
  vec3 l = vec3(0.0);
  for (int i = 0; i < PRT_SH_COEFFS; ++i) l += y[i] * uSkyRadiance[i].rgb;
  fragColor = vec4(l, 1.0);
}
