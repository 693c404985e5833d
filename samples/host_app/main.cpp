// "Link it into your GL app": this program owns its window, context and shaders. prtlight gives it
// the GLSL (included into its own fragment shader) and the lighting on the GPU (gl::Lighting: the
// std140 uniform buffers, updated every frame with only what changed): two spherical lights, one
// of them moving, and one probe sample at the sphere's centre with its gradient. The program's own
// GL calls go straight to the system's libOpenGL; prtlight loads its entry points through GLFW.
//   host_app [--frames N]   (prints the centre pixel of the last frame)
#include <prtlight/gl/context.hpp>
#include <prtlight/gl/lighting.hpp>
#include <prtlight/gl/program.hpp>
#include <prtlight/scene/scene.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#define GL_GLEXT_PROTOTYPES
#define GLFW_INCLUDE_NONE // GL comes from glcorearb.h
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

namespace {

const char* kVertex = R"(#version 450 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
uniform mat4 uClipFromWorld;
out vec3 vPosition;
out vec3 vNormal;
void main() {
  vPosition = aPosition;
  vNormal = aNormal;
  gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
)";

// The application's own shader; prtlight's functions come in through #include, in the order
// common, blocks, sh_basis, then the shading pieces (docs/gl.md).
const char* kFragment = R"(
#include "common.glsl"
#include "blocks.glsl"
#include "sh_basis.glsl"
#include "spherical_light.glsl"
#include "probe_sample.glsl"
in vec3 vPosition;
in vec3 vNormal;
out vec4 fragColor;
void main() {
  vec3 n = normalize(vNormal);
  vec3 e = prtShadeSphericalLights(vPosition, n) + prtShadeProbeSamples(vPosition, n);
  vec3 c = vec3(0.8) / PRT_PI * e;
  fragColor = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0); // display gamma
}
)";

GLuint compile(GLenum type, const std::string& source) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "host_app: shader error: %s\n", log);
    std::exit(1);
  }
  return s;
}

} // namespace

int main(int argc, char** argv) {
  int frames = 0;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--frames") frames = std::atoi(argv[i + 1]);
  if (!glfwInit()) {
    std::fprintf(stderr, "host_app: error: cannot open a display\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(320, 240, "prtlight host app", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "host_app: error: no GL 4.5 core context\n");
    return 1;
  }
  glfwMakeContextCurrent(window);

  // A fixed scene description, GL-free: prtlight turns it into the uniform blocks.
  prtlight::Scene scene;
  scene.shOrder = 3;
  scene.camera.position = {0, 0, 3};
  scene.sphericalLights = {
      {{1.5f, 1.0f, 1.5f}, 0.2f, {12, 6, 3}, true},
      {{-1.5f, 0.5f, 1.0f}, 0.3f, {2, 4, 9}, false}}; // reaches us via the sample
  const prtlight::Mesh sphere = prtlight::makeSphere({0, 0, 0}, 1.0f, 48);

  const prtlight::gl::Defines defines = {{"PRT_SH_ORDER", "3"}};
  const GLuint program = glCreateProgram();
  glAttachShader(program, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(program,
                 compile(GL_FRAGMENT_SHADER, prtlight::gl::expandShader(kFragment, defines)));
  glLinkProgram(program);

  GLuint vao, buffers[3];
  glCreateVertexArrays(1, &vao);
  glCreateBuffers(3, buffers);
  glNamedBufferStorage(buffers[0], GLsizeiptr(sphere.positions.size() * 12),
                       sphere.positions.data(), 0);
  glNamedBufferStorage(buffers[1], GLsizeiptr(sphere.normals.size() * 12), sphere.normals.data(),
                       0);
  glNamedBufferStorage(buffers[2], GLsizeiptr(sphere.indices.size() * 4), sphere.indices.data(), 0);
  for (GLuint a = 0; a < 2; ++a) {
    glVertexArrayVertexBuffer(vao, a, buffers[a], 0, 12);
    glVertexArrayAttribFormat(vao, a, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, a, a);
    glEnableVertexArrayAttrib(vao, a);
  }
  glVertexArrayElementBuffer(vao, buffers[2]);
  // prtlight works in this window's context: it creates no context, only loads its entry points.
  auto context = prtlight::gl::useHostContext(
      reinterpret_cast<prtlight::gl::ProcAddressFn>(glfwGetProcAddress));
  // The lighting's buffers live in this context: binding points 0, 1, 2 as blocks.glsl declares.
  auto lighting = std::make_unique<prtlight::gl::Lighting>(*context);

  float centre[4] = {};
  for (int frame = 0; !glfwWindowShouldClose(window) && (frames == 0 || frame < frames); ++frame) {
    glfwPollEvents();
    // Per frame: move the second light, take a probe sample at the sphere's centre from the
    // lights (exact SH + gradient), fill the three blocks.
    const float t = float(frame) * 0.05f;
    scene.sphericalLights[1].position = {-1.5f * std::cos(t), 0.5f, 1.5f * std::sin(t) + 0.5f};
    scene.probeSamples = {prtlight::probeSampleFromLights(scene, {0, 0, 0})};
    lighting->update(scene); // only the blocks that changed go to the GPU

    int w, h;
    glfwGetFramebufferSize(window, &w, &h);
    glViewport(0, 0, w, h);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glClearColor(0.05f, 0.05f, 0.08f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(program);
    lighting->bind(program);
    const glm::mat4 clip = scene.camera.clipFromWorld(float(w) / float(h));
    glUniformMatrix4fv(glGetUniformLocation(program, "uClipFromWorld"), 1, GL_FALSE, &clip[0][0]);
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, GLsizei(sphere.indices.size()), GL_UNSIGNED_INT, nullptr);
    glReadPixels(w / 2, h / 2, 1, 1, GL_RGBA, GL_FLOAT, centre);
    glfwSwapBuffers(window);
  }
  std::printf("centre pixel %.3f %.3f %.3f\n", centre[0], centre[1], centre[2]);
  lighting.reset(); // before the context goes
  glfwDestroyWindow(window);
  glfwTerminate();
  return 0;
}
