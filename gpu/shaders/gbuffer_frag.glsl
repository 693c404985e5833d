#include "common.glsl"
#include "blocks.glsl"
#include "sh_basis.glsl"
#include "irradiance.glsl"
#include "spherical_light.glsl"
#include "probe_sample.glsl"
// Shades a G-buffer (world position, normal, albedo; albedo.a = 0 marks background) with the same
// lighting terms as mesh_frag.glsl, so shading can be compared without rasterisation differences.
// The per-mesh terms (material emission, vertex radiance) and the lighting volume are not in a
// G-buffer and are left out here; cpu_ref::shade adds them, so compare scenes without them.
layout(binding = 0) uniform sampler2D uPosition;
layout(binding = 1) uniform sampler2D uNormal;
layout(binding = 2) uniform sampler2D uAlbedo;
out vec4 fragColor;
void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  vec4 albedo = texelFetch(uAlbedo, texel, 0);
  if (albedo.a == 0.0) {
    fragColor = vec4(0.0);
    return;
  }
  vec3 n = normalize(texelFetch(uNormal, texel, 0).xyz);
  vec3 p = texelFetch(uPosition, texel, 0).xyz;
  vec3 e = prtShadeEnvironment(n) + prtShadeSphericalLights(p, n) + prtShadeProbeSamples(p, n);
  fragColor = vec4(albedo.rgb * (1.0 / PRT_PI) * e, 1.0);
}
