#pragma once
// The GLSL library in gpu/shaders/*.glsl, embedded at build time. A GL application can use the
// pieces in its own shaders: take shaderSource("spherical_light.glsl", ...) (includes resolved)
// or concatenate the files it needs in the order common, blocks, sh_basis, then any of
// irradiance, spherical_light, probe_sample (docs/gl.md).
#include <string>
#include <utility>
#include <vector>

namespace prtlight::gl {

using Defines = std::vector<std::pair<std::string, std::string>>;

// Names of the embedded files ("common.glsl", ...).
std::vector<std::string> shaderNames();
// The file with every `#include "x.glsl"` replaced by that file (each at most once), prefixed by
// `#version 450 core` and one `#define NAME VALUE` line per define. Throws Error for an unknown
// name.
std::string shaderSource(const std::string& name, const Defines& defines);

// The application's own GLSL (no #version line) with each `#include "x.glsl"` of prtlight's
// library expanded as shaderSource does: the way to call prtShadeSphericalLights() and friends
// from a host shader (samples/host_app, docs/host-app.md).
std::string expandShader(const std::string& source, const Defines& defines);

// Compiles and links a compute program from one embedded file (throws Error with the log).
unsigned buildComputeProgram(const std::string& name, const Defines& defines);

// Compiles and links a program from two embedded files; throws Error with the info log. The
// returned name is a GL program object owned by the caller. Needs a current context.
unsigned buildProgram(const std::string& vertexName, const std::string& fragmentName,
                      const Defines& defines);

} // namespace prtlight::gl
