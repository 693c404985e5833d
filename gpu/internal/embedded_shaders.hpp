#pragma once
// Every GLSL file of the GPU contract by name: gpu/shaders/*.glsl and the files gpu/generator
// prints from the C++ headers, embedded at build time. gl/ compiles them; not installed.
#include <map>
#include <string>

namespace prtlight::gpu {

const std::map<std::string, std::string>& embeddedShaders();

} // namespace prtlight::gpu
