#include <prtlight/gl/context.hpp>

#include <prtlight/core/error.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

// glad first: it must see no other GL header before it.
#include <glad/gl.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

namespace prtlight::gl {

namespace {

int loadGl(GLADloadfunc load, const char* what) {
  const int version = gladLoadGL(load);
  if (!version) throw Error(std::string(what) + ": could not load OpenGL entry points");
  if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45)
    throw Error(std::string(what) + ": OpenGL 4.5 core is required, the context has " +
                std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                std::to_string(GLAD_VERSION_MINOR(version)));
  return version;
}

// glad's entry-point table is process-wide, so each makeCurrent loaded it again (about 65 us of
// GetProcAddress look-ups, the whole of Lighting::update's CPU cost when nothing changed). It is
// now loaded only when another context loaded it last. Contexts are told apart by an id, not an
// address, so a context made where a destroyed one lived loads its own.
std::uint64_t nextContextId = 1;
std::uint64_t loadedContextId = 0; // 0: none, or a load failed part-way

void loadGlFor(std::uint64_t id, GLADloadfunc load, const char* what) {
  if (loadedContextId == id) return;
  loadedContextId = 0;
  loadGl(load, what);
  loadedContextId = id;
}

std::string glStrings() {
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

class OSMesaBackend final : public Context {
public:
  OSMesaBackend() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           4,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           5,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_) throw Error("OSMesa: could not create a GL 4.5 core context");
    makeCurrent();
    description_ = "osmesa (" + glStrings() + ")";
  }
  ~OSMesaBackend() override { OSMesaDestroyContext(context_); }
  void makeCurrent() override {
    // OSMesa needs a colour buffer to be current; rendering itself goes to FBOs.
    if (!OSMesaMakeCurrent(context_, buffer_, GL_UNSIGNED_BYTE, 1, 1))
      throw Error("OSMesa: could not make the context current");
    loadGlFor(id_, reinterpret_cast<GLADloadfunc>(OSMesaGetProcAddress), "OSMesa");
  }
  std::string description() const override { return description_; }
  bool isHardware() const override { return false; }

private:
  const std::uint64_t id_ = nextContextId++;
  OSMesaContext context_ = nullptr;
  unsigned char buffer_[4] = {};
  std::string description_;
};

GLADapiproc eglLoad(const char* name) {
  return reinterpret_cast<GLADapiproc>(eglGetProcAddress(name));
}

class EglBackend final : public Context {
public:
  explicit EglBackend(bool requireHardware) {
    auto queryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay) throw Error("EGL: eglGetPlatformDisplayEXT is missing");
    // A hardware device: one whose extensions do not say EGL_MESA_device_software.
    if (queryDevices && queryDeviceString) {
      EGLint count = 0;
      queryDevices(0, nullptr, &count);
      std::vector<EGLDeviceEXT> devices(std::max<EGLint>(count, 0));
      if (count > 0 && queryDevices(count, devices.data(), &count)) {
        for (EGLDeviceEXT d : devices) {
          const char* ext = queryDeviceString(d, EGL_EXTENSIONS);
          if (ext && std::strstr(ext, "EGL_MESA_device_software")) continue;
          EGLDisplay dpy = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
          if (tryDisplay(dpy)) {
            hardware_ = true;
            break;
          }
        }
      }
    }
    if (!hardware_) {
      if (requireHardware) throw Error("EGL: no hardware GL device");
      EGLDisplay dpy =
          getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (!tryDisplay(dpy))
        throw Error("EGL: no display gives a GL 4.5 core context (surfaceless)");
    }
    makeCurrent();
    description_ = std::string(hardware_ ? "egl-gpu" : "egl") + " (" + glStrings() + ")";
  }
  ~EglBackend() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  void makeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw Error("EGL: could not make the context current");
    loadGlFor(id_, eglLoad, "EGL");
  }
  std::string description() const override { return description_; }
  bool isHardware() const override { return hardware_; }

private:
  bool tryDisplay(EGLDisplay dpy) {
    if (dpy == EGL_NO_DISPLAY) return false;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) return false;
    if (!eglBindAPI(EGL_OPENGL_API)) {
      eglTerminate(dpy);
      return false;
    }
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                    EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, configAttribs, &config, 1, &n) || n == 0) config = nullptr;
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     4,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, contextAttribs);
    if (ctx == EGL_NO_CONTEXT) {
      eglTerminate(dpy);
      return false;
    }
    display_ = dpy;
    context_ = ctx;
    return true;
  }
  const std::uint64_t id_ = nextContextId++;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  bool hardware_ = false;
  std::string description_;
};

class HostBackend final : public Context {
public:
  explicit HostBackend(ProcAddressFn fn) : fn_(fn) {
    if (!fn_) throw Error("host context: no GetProcAddress function given");
    makeCurrent();
    description_ = "host (" + glStrings() + ")";
  }
  void makeCurrent() override {
    loadGlFor(id_, reinterpret_cast<GLADloadfunc>(fn_), "host context");
  }
  std::string description() const override { return description_; }
  bool isHardware() const override { return true; }

private:
  const std::uint64_t id_ = nextContextId++;
  ProcAddressFn fn_;
  std::string description_;
};

} // namespace

Backend parseBackend(const std::string& name) {
  if (name == "auto") return Backend::Auto;
  if (name == "egl") return Backend::Egl;
  if (name == "egl-gpu") return Backend::EglGpu;
  if (name == "osmesa") return Backend::OSMesa;
  throw Error("unknown GL backend \"" + name + "\" (expected auto, egl, egl-gpu, osmesa)");
}

std::unique_ptr<Context> createContext(Backend backend, std::string* log) {
  if (backend == Backend::Auto)
    if (const char* env = std::getenv("PRTLIGHT_GL"); env && *env) backend = parseBackend(env);
  switch (backend) {
  case Backend::OSMesa:
    return std::make_unique<OSMesaBackend>();
  case Backend::Egl:
    return std::make_unique<EglBackend>(false);
  case Backend::EglGpu:
    return std::make_unique<EglBackend>(true);
  case Backend::Auto:
    break;
  }
  std::string why;
  try {
    return std::make_unique<EglBackend>(false);
  } catch (const Error& e) {
    why = e.what();
  }
  if (log) *log += std::string("prtlight: ") + why + "; falling back to OSMesa\n";
  return std::make_unique<OSMesaBackend>();
}

std::unique_ptr<Context> useHostContext(ProcAddressFn getProcAddress) {
  return std::make_unique<HostBackend>(getProcAddress);
}

} // namespace prtlight::gl
