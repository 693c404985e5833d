// Per-pixel lookup in a baked radiance volume (Greger98/Mantiuk02 with Annen04 gradients) through
// one RGBA32F 3D texture with hardware trilinear filtering. Each probe stores
// c = l - g . (p - uVolumeMin) and g = half grad l (irradiance SH; volume.hpp), so the blend
// sum_k w_k (l_k + g_k . (q - p_k)) is c(q) + g(q) . (q - uVolumeMin) with c and g
// filtered by the same weights; relative to the corner, so nothing cancels far from the origin. Slab s of every probe
// sits at z = s * dims.z + k, so z filtering stays inside a slab. Mirrors shadeVolumeTexture().
#ifdef PRT_VOLUME
layout(binding = 0) uniform sampler3D uVolume;
uniform vec3 uVolumeMin;
uniform vec3 uVolumeMax;
uniform vec3 uVolumeInvSpacing;
uniform vec3 uVolumeDims;
const int kVolumeSlabs = 3 * PRT_SH_COEFFS;

vec3 prtShadeVolume(vec3 qIn, vec3 n) {
  vec3 q = clamp(qIn, uVolumeMin, uVolumeMax);
  float y[PRT_SH_COEFFS];
  prtShBasis(n, y);
  vec3 local = q - uVolumeMin;
  vec3 f = clamp(local * uVolumeInvSpacing, vec3(0.0), uVolumeDims - 1.0);
  float tx = (f.x + 0.5) / uVolumeDims.x, ty = (f.y + 0.5) / uVolumeDims.y;
  float rec[12 * PRT_SH_COEFFS];
  for (int s = 0; s < kVolumeSlabs; ++s) {
    float tz = (float(s) * uVolumeDims.z + f.z + 0.5) / (uVolumeDims.z * float(kVolumeSlabs));
    vec4 t = texture(uVolume, vec3(tx, ty, tz));
    rec[4 * s] = t.x;
    rec[4 * s + 1] = t.y;
    rec[4 * s + 2] = t.z;
    rec[4 * s + 3] = t.w;
  }
  const int n3 = 3 * PRT_SH_COEFFS;
  vec3 e = vec3(0.0);
  for (int i = 0; i < PRT_SH_COEFFS; ++i) {
    vec3 c = vec3(rec[3 * i], rec[3 * i + 1], rec[3 * i + 2]);
    vec3 gx = vec3(rec[n3 + 3 * i], rec[n3 + 3 * i + 1], rec[n3 + 3 * i + 2]);
    vec3 gy = vec3(rec[2 * n3 + 3 * i], rec[2 * n3 + 3 * i + 1], rec[2 * n3 + 3 * i + 2]);
    vec3 gz = vec3(rec[3 * n3 + 3 * i], rec[3 * n3 + 3 * i + 1], rec[3 * n3 + 3 * i + 2]);
    e += y[i] * (c + local.x * gx + local.y * gy + local.z * gz);
  }
  return e;
}
#endif
