#include "common.glsl"
#include "blocks.glsl"
#include "sh_basis.glsl"
#include "irradiance.glsl"
#include "spherical_light.glsl"
#include "probe_sample.glsl"
#include "volume.glsl"
in vec3 vWorldPosition;
in vec3 vNormal;
in vec3 vRadiance;
uniform vec3 uAlbedo;
uniform vec3 uEmission;
out vec4 fragColor;
// Diffuse exit radiance albedo/pi * E; mirrors cpu_ref's shadePixel().
void main() {
  vec3 n = normalize(vNormal);
  vec3 e = prtShadeEnvironment(n) + prtShadeSphericalLights(vWorldPosition, n) +
           prtShadeProbeSamples(vWorldPosition, n);
#ifdef PRT_VOLUME
  e += prtShadeVolume(vWorldPosition, n);
#endif
  fragColor = vec4(uAlbedo * (1.0 / PRT_PI) * e + vRadiance + uEmission, 1.0);
}
