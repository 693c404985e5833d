#include <prtlight/gl/program.hpp>

#include <prtlight/core/error.hpp>

#include <map>
#include <set>
#include <sstream>

#include <glad/gl.h>

#include "gpu/internal/embedded_shaders.hpp"

namespace prtlight::gl {

namespace {

const std::string& embedded(const std::string& name) {
  const auto& all = gpu::embeddedShaders();
  const auto it = all.find(name);
  if (it == all.end()) throw Error("no embedded shader named \"" + name + "\"");
  return it->second;
}

void expandText(const std::string& text, std::set<std::string>& seen, std::string& out);

void expand(const std::string& name, std::set<std::string>& seen, std::string& out) {
  if (!seen.insert(name).second) return;
  expandText(embedded(name), seen, out);
}

void expandText(const std::string& text, std::set<std::string>& seen, std::string& out) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto pos = line.find("#include \"");
    if (pos != std::string::npos && line.find_first_not_of(" \t") == pos) {
      const auto end = line.find('"', pos + 10);
      expand(line.substr(pos + 10, end - pos - 10), seen, out);
    } else {
      out += line;
      out += '\n';
    }
  }
}

unsigned compile(GLenum type, const std::string& source, const std::string& name) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw Error("GLSL compile error in " + name + ": " + log);
  }
  return s;
}

} // namespace

std::vector<std::string> shaderNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : gpu::embeddedShaders()) names.push_back(name);
  return names;
}

std::string shaderSource(const std::string& name, const Defines& defines) {
  std::string out = "#version 450 core\n";
  for (const auto& [key, value] : defines) out += "#define " + key + " " + value + "\n";
  std::set<std::string> seen;
  expand(name, seen, out);
  return out;
}

std::string expandShader(const std::string& source, const Defines& defines) {
  std::string out = "#version 450 core\n";
  for (const auto& [key, value] : defines) out += "#define " + key + " " + value + "\n";
  std::set<std::string> seen;
  expandText(source, seen, out);
  return out;
}

unsigned buildComputeProgram(const std::string& name, const Defines& defines) {
  const GLuint cs = compile(GL_COMPUTE_SHADER, shaderSource(name, defines), name);
  const GLuint p = glCreateProgram();
  glAttachShader(p, cs);
  glLinkProgram(p);
  glDeleteShader(cs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw Error("GLSL link error in " + name + ": " + log);
  }
  return p;
}

unsigned buildProgram(const std::string& vertexName, const std::string& fragmentName,
                      const Defines& defines) {
  const GLuint vs = compile(GL_VERTEX_SHADER, shaderSource(vertexName, defines), vertexName);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, shaderSource(fragmentName, defines), fragmentName);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(program, len, nullptr, log.data());
    glDeleteProgram(program);
    throw Error("GLSL link error (" + vertexName + ", " + fragmentName + "): " + log);
  }
  return program;
}

} // namespace prtlight::gl
