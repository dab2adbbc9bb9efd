#include "renderer/gpu/gl_context.h"

#include <map>
#include <mutex>
#include <vector>

#include "renderer/core/log.h"
#include "renderer/gpu/gl.h"

namespace trc::gpu {

namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return "EGL error " + std::to_string(e);
  }
}

bool has_extension(const char* list, const std::string& name) {
  if (!list) return false;
  std::string s = std::string(" ") + list + " ";
  return s.find(" " + name + " ") != std::string::npos;
}

// eglTerminate is not counted: two contexts on one display (a GlSplat and a
// test's context) must not end each other's. Initialization is counted here.
std::mutex display_mutex;
std::map<EGLDisplay, int> display_users;

bool acquire_display(EGLDisplay d, std::string& why) {
  std::lock_guard<std::mutex> lock(display_mutex);
  if (display_users[d]++ > 0) return true;
  EGLint major = 0, minor = 0;
  if (eglInitialize(d, &major, &minor)) return true;
  display_users.erase(d);
  why += "eglInitialize: " + egl_error_name(eglGetError());
  return false;
}

void release_display(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(display_mutex);
  auto it = display_users.find(d);
  if (it == display_users.end() || --it->second > 0) return;
  display_users.erase(it);
  eglTerminate(d);
}

// A display to try, and how it was found (for the log and the error).
struct Candidate {
  EGLDisplay display;
  std::string name;
  bool software;
};

std::vector<Candidate> candidates(std::string& why) {
  std::vector<Candidate> out, soft;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (has_extension(client, "EGL_EXT_device_enumeration") &&
      has_extension(client, "EGL_EXT_platform_device") && get_display) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices && query_devices(16, devices, &count) && count > 0) {
      for (EGLint i = 0; i < count; ++i) {
        const char* ext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
        bool software = has_extension(ext, "EGL_MESA_device_software");
        EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d == EGL_NO_DISPLAY) continue;
        Candidate c{d, "EGL device " + std::to_string(i) + (software ? " (software)" : ""),
                    software};
        (software ? soft : out).push_back(c);
      }
    } else {
      why += "EGL_EXT_device_enumeration lists no device; ";
    }
  } else {
    why += "no EGL_EXT_device_enumeration/EGL_EXT_platform_device; ";
  }
  out.insert(out.end(), soft.begin(), soft.end());  // hardware first
  if (has_extension(client, "EGL_MESA_platform_surfaceless") && get_display) {
    EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) out.push_back({d, "Mesa surfaceless platform", true});
  }
  EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (d != EGL_NO_DISPLAY) out.push_back({d, "EGL default display", false});
  return out;
}

// A GL 4.5 core context on `d`, without a surface; null (and why) where it fails.
EGLContext make_context(EGLDisplay d, std::string& why) {
  if (!acquire_display(d, why)) return EGL_NO_CONTEXT;
  const char* ext = eglQueryString(d, EGL_EXTENSIONS);
  if (!has_extension(ext, "EGL_KHR_surfaceless_context")) {
    why += "no EGL_KHR_surfaceless_context";
    release_display(d);
    return EGL_NO_CONTEXT;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why += "eglBindAPI(EGL_OPENGL_API): " + egl_error_name(eglGetError());
    release_display(d);
    return EGL_NO_CONTEXT;
  }
  EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR where the display allows it
  if (!has_extension(ext, "EGL_KHR_no_config_context")) {
    const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                           EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(d, want, &config, 1, &n) || n < 1) {
      why += "no EGL config with EGL_OPENGL_BIT";
      release_display(d);
      return EGL_NO_CONTEXT;
    }
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  EGLContext c = eglCreateContext(d, config, EGL_NO_CONTEXT, attributes);
  if (c == EGL_NO_CONTEXT) {
    why += "no OpenGL 4.5 core context: " + egl_error_name(eglGetError());
    release_display(d);
  }
  return c;
}

}  // namespace

std::unique_ptr<Context> Context::create(const std::function<void()>& accept) {
  std::string why;
  for (const Candidate& cand : candidates(why)) {
    std::string failed;
    EGLContext c = make_context(cand.display, failed);
    if (c == EGL_NO_CONTEXT) {
      why += cand.name + ": " + failed + "; ";
      continue;
    }
    std::unique_ptr<Context> out(new Context());
    out->display_ = cand.display;
    out->context_ = c;
    try {
      Scope scope(*out);
      const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
      out->renderer_ = std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
      if (accept) accept();
    } catch (const GlError& e) {  // this device cannot: the next one may
      why += cand.name + " (" + out->renderer_ + "): " + e.what() + "; ";
      continue;
    }
    out->software_ = cand.software || out->renderer_.find("llvmpipe") != std::string::npos;
    log::info("GPU: " + out->renderer_ + " (" + cand.name + ")");
    return out;
  }
  if (why.empty()) why = "no EGL display at all";
  throw Unavailable("no headless OpenGL 4.5 context through EGL (" + why +
                    "install libegl1, libegl-mesa0 and libgl1-mesa-dri, or an NVIDIA driver)");
}

Context::~Context() {
  if (context_) eglDestroyContext(display_, context_);
  if (display_) release_display(display_);
}

// eglBindAPI is per thread (OpenGL ES by default): bound here, so that any
// thread may use the context; whatever was current before is restored after.
Context::Scope::Scope(const Context& c) : c_(c) {
  api_ = eglQueryAPI();
  display_ = eglGetCurrentDisplay();
  context_ = eglGetCurrentContext();
  draw_ = eglGetCurrentSurface(EGL_DRAW);
  read_ = eglGetCurrentSurface(EGL_READ);
  eglBindAPI(EGL_OPENGL_API);
  if (!eglMakeCurrent(c.display_, EGL_NO_SURFACE, EGL_NO_SURFACE, c.context_)) {
    EGLint e = eglGetError();
    eglBindAPI(EGLenum(api_));
    throw GlError("eglMakeCurrent: " + egl_error_name(e) +
                  " (is the GPU context current on another thread?)");
  }
}

Context::Scope::~Scope() {
  if (context_ != EGL_NO_CONTEXT && display_ != EGL_NO_DISPLAY)
    eglMakeCurrent(display_, draw_, read_, context_);
  else
    eglMakeCurrent(c_.display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglBindAPI(EGLenum(api_));
}

std::string describe() {
  // The context's own "GPU: ..." line would say it twice.
  log::Level was = log::level();
  if (was < log::Level::Warn) log::set_level(log::Level::Warn);
  std::string out;
  try {
    std::unique_ptr<Context> c = Context::create();
    out = "yes: " + c->renderer();
  } catch (const std::exception& e) {
    out = std::string("no: ") + e.what();
  }
  log::set_level(was);
  return out;
}

}  // namespace trc::gpu
