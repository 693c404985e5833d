#include "common.glsl"
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aRadiance; // precomputed exit radiance; 0 when the mesh has none
layout(location = 3) in vec2 aTexcoord; // Mesh::texcoords; (0, 0) when the mesh has none
uniform mat4 uClipFromWorld;
out vec3 vWorldPosition;
out vec3 vNormal;
out vec3 vRadiance;
out vec2 vTexcoord;
void main() {
  vWorldPosition = aPosition;
  vNormal = aNormal;
  vRadiance = aRadiance;
  vTexcoord = aTexcoord;
  gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
