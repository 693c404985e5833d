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
in vec2 vTexcoord;
uniform vec3 uAlbedo;
// Material::albedoTexture: linear RGBA, trilinear (cpu_ref mirrors the footprint by the uv step to
// the next pixel, Material::albedoAt).
uniform sampler2D uAlbedoTexture;
uniform bool uAlbedoTextured = false;
// Material::emissionTexture, sampled as the albedo's.
uniform sampler2D uEmissionTexture;
uniform bool uEmissionTextured = false;
// Material::alphaMask: fragments whose alpha (uAlpha x the texture's) is below the cutoff are cut.
uniform bool uAlphaMask = false;
// Mesh::vertexRadiancePerAlbedo: vRadiance is per unit albedo, multiplied by the albedo here.
uniform bool uRadiancePerAlbedo = false;
uniform float uAlpha = 1.0;
uniform float uAlphaCutoff = 0.5;
// Material::doubleSided: the side facing the eye is shaded (a test in world space, which holds in
// the captures' mirrored face maps too, where gl_FrontFacing does not).
uniform bool uDoubleSided = false;
uniform vec3 uEyePosition;
uniform vec3 uEmission;
// Output transform for drawing straight into a window (Renderer::draw): radiance times
// 2^exposure, then the sRGB curve. The defaults leave linear radiance, as the tests compare it.
uniform float uOutputScale = 1.0;
uniform bool uOutputSrgb = false;
out vec4 fragColor;
vec3 prtEncodeSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(4.045e-2 / 12.92, c));
}
// Diffuse exit radiance albedo/pi * E; mirrors cpu_ref's shadePixel().
void main() {
  vec3 n = normalize(vNormal);
  if (uDoubleSided && dot(n, uEyePosition - vWorldPosition) < 0.0) n = -n;
  vec3 e = prtShadeEnvironment(n) + prtShadeSphericalLights(vWorldPosition, n);
#ifdef PRT_PROBE_SAMPLES // defined when the scene has probe samples (Renderer::program)
  e += prtShadeProbeSamples(vWorldPosition, n);
#endif
#ifdef PRT_VOLUME
  e += prtShadeVolume(vWorldPosition, n);
#endif
  vec4 texel = uAlbedoTextured ? texture(uAlbedoTexture, vTexcoord) : vec4(1.0);
  if (uAlphaMask && uAlpha * texel.a < uAlphaCutoff) discard;
  vec3 albedo = uAlbedo * texel.rgb;
  vec3 emission = uEmission;
  if (uEmissionTextured) emission *= texture(uEmissionTexture, vTexcoord).rgb;
  vec3 c = albedo * (1.0 / PRT_PI) * e + (uRadiancePerAlbedo ? albedo : vec3(1.0)) * vRadiance +
           emission;
  if (uOutputSrgb) c = prtEncodeSrgb(uOutputScale * c);
  fragColor = vec4(c, 1.0);
}
