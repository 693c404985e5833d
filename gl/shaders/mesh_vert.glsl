#include "common.glsl"
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
uniform mat4 uClipFromWorld;
out vec3 vWorldPosition;
out vec3 vNormal;
void main() {
  vWorldPosition = aPosition;
  vNormal = aNormal;
  gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
