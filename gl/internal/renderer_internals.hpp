#pragma once
// What the layout tests and the benchmarks reach inside gl::Renderer; not installed.
#include <string>
#include <vector>

#include <prtlight/gl/renderer.hpp>
#include <prtlight/gpu/shading_blocks.hpp>

namespace prtlight::gl {

class RendererInternals {
public:
  // The per-frame upload of the three uniform blocks.
  static void uploadBlocks(Renderer& r, const ShadingBlocks& blocks) { r.uploadBlocks(blocks); }
  // GL_UNIFORM_OFFSET of each named block member in the mesh program of the given SH order (-1
  // for a name GL does not know).
  static std::vector<int> uniformOffsets(Renderer& r, int shOrder,
                                         const std::vector<std::string>& names) {
    return r.uniformOffsets(shOrder, names);
  }
};

} // namespace prtlight::gl
