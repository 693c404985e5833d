#pragma once
// One GL error check for gl/'s sources: glGetError after a step, as an Error naming the step.
#include <string>

#include <glad/gl.h>

#include <prtlight/core/error.hpp>

namespace prtlight::gl::detail {

inline void check(const char* step) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw Error(std::string("GL error 0x") + std::to_string(e) + " after " + step);
}

} // namespace prtlight::gl::detail
