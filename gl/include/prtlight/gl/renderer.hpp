#pragma once
// Draws a fixed scene offscreen (FBO, RGBA32F colour, 24-bit depth) with diffuse shading from the
// SH irradiance of spherical lights, the environment and probe samples, and reads it back.
#include <map>
#include <string>
#include <vector>

#include <prtlight/gl/context.hpp>
#include <prtlight/image.hpp>
#include <prtlight/scene.hpp>

namespace prtlight::gl {

class Renderer {
public:
  explicit Renderer(Context& context);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Linear RGB, first row on top. Throws Error for invalid scenes or GL failures.
  Image render(const Scene& scene, int width, int height);

  // GL_UNIFORM_OFFSET of each named block member in the mesh program of the given SH order
  // (-1 for a name GL does not know). For the layout tests.
  std::vector<int> uniformOffsets(int shOrder, const std::vector<std::string>& names);

private:
  unsigned program(int shOrder);
  Context& context_;
  std::map<int, unsigned> programs_;
  unsigned ubos_[3] = {};
};

} // namespace prtlight::gl
