#pragma once
// OpenGL contexts behind one interface: EGL headless (a GPU through EGL_EXT_platform_device, or
// Mesa's surfaceless platform with llvmpipe), OSMesa as the software fallback, or the host
// application's own current context. Rendering always goes to FBOs, so no surface is needed.
// GL entry points come from a glad 2 loader through the context's own GetProcAddress.
#include <memory>
#include <string>

namespace prtlight::gl {

enum class Backend {
  Auto,   // EGL on a GPU, then EGL with llvmpipe, then OSMesa (PRTLIGHT_GL=egl|osmesa overrides)
  Egl,    // EGL: a GPU device if there is one, else the surfaceless platform
  EglGpu, // EGL on a hardware device only
  OSMesa,
};
// "auto", "egl", "egl-gpu", "osmesa"; throws prtlight::Error otherwise.
Backend parseBackend(const std::string& name);

class Context {
public:
  virtual ~Context() = default;
  // Makes this context current on the calling thread and loads GL entry points for it.
  virtual void makeCurrent() = 0;
  // Backend, GL_RENDERER and GL_VERSION, for messages and test logs.
  virtual std::string description() const = 0;
  virtual bool isHardware() const = 0;
};

using ProcAddressFn = void (*(*)(const char*))();

// Throws prtlight::Error with the reason when the backend cannot give a GL 4.5 core context. Auto
// falls back in order and writes one line per failed backend to `log` (if given).
std::unique_ptr<Context> createContext(Backend backend, std::string* log = nullptr);

// The plugin case: the host application's context is current; prtlight creates nothing and
// only loads entry points through `getProcAddress`.
std::unique_ptr<Context> useHostContext(ProcAddressFn getProcAddress);

} // namespace prtlight::gl
