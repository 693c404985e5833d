#include "common.glsl"
// Relights a transfer volume into the lighting volume's 3D texture (docs/relighting.md): each
// texel is K + sum_j T_j sky_j, with K and T_j the texel as packVolumeTexture packs column 0 and
// column j + 1 (the packing is linear in the probes). A texel holds 4 consecutive floats of its
// probe's record, whose channels cycle r, g, b from the slab's first float, so sky_j is swizzled
// to match: the record's float e has channel e % 3, and slab s starts at e = 4 s.
layout(local_size_x = 64) in;
// The columns in PRT_PARTS buffers of PRT_COLUMNS_PER_PART columns each (a GL caps one storage
// block, at 128 MiB on llvmpipe): column c is part c / PRT_COLUMNS_PER_PART.
layout(std430, binding = 0) readonly buffer Columns {
  vec4 texel[]; // [column][texel], texels x fastest as in VolumeTexture::texels
} part[PRT_PARTS];
layout(rgba32f, binding = 0) writeonly uniform image3D uVolumeOut;
uniform ivec3 uTextureSize; // dims.x, dims.y, dims.z * slabs
uniform int uProbesZ;       // dims.z: slab s of probe k is at z = s * dims.z + k
uniform vec3 uSky[PRT_SKY_COEFFS];

void main() {
  int texels = uTextureSize.x * uTextureSize.y * uTextureSize.z;
  int t = int(gl_GlobalInvocationID.x);
  if (t >= texels) return;
  ivec3 xyz = ivec3(t % uTextureSize.x, (t / uTextureSize.x) % uTextureSize.y,
                    t / (uTextureSize.x * uTextureSize.y));
  int phase = ((xyz.z / uProbesZ) * 4) % 3;
  vec4 acc = part[0].texel[t];
  for (int j = 0; j < PRT_SKY_COEFFS; ++j) {
    vec3 s = uSky[j];
    vec4 w = phase == 0 ? s.rgbr : (phase == 1 ? s.gbrg : s.brgb);
    int c = j + 1;
    acc += part[c / PRT_COLUMNS_PER_PART].texel[(c % PRT_COLUMNS_PER_PART) * texels + t] * w;
  }
  imageStore(uVolumeOut, xyz, acc);
}
