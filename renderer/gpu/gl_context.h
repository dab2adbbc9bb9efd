// A headless OpenGL 4.5 core context made through EGL: no window, no X
// server. The device is chosen through EGL_EXT_device_enumeration and
// EGL_EXT_platform_device, hardware before software (Mesa's llvmpipe), then
// Mesa's surfaceless platform and the default display. This header has no GL
// type: code outside renderer/gpu and cache/gl_splat never sees a GL call.
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace trc::gpu {

// No context can be made here; what() names what was missing, per attempt.
class Unavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A GL failure inside a made context: a shader that does not compile (with
// the driver's log), a buffer the driver refuses, a GL error after a call.
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Context {
 public:
  // Throws Unavailable. Logs the renderer it picked. `accept` (may be empty)
  // runs with each candidate's context current; where it throws GlError (a
  // program the driver cannot link), the next candidate is tried.
  static std::unique_ptr<Context> create(const std::function<void()>& accept = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6"
  const std::string& renderer() const { return renderer_; }
  bool software() const { return software_; }

  // Makes the context current on the calling thread while it lives, and
  // releases it after, so that any one thread at a time may use the context.
  class Scope {
   public:
    explicit Scope(const Context& c);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    const Context& c_;
    unsigned api_ = 0;  // what was bound and current before (EGL handles)
    void *display_ = nullptr, *context_ = nullptr, *draw_ = nullptr, *read_ = nullptr;
  };

 private:
  Context() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string renderer_;
  bool software_ = false;
};

// One line for `trc info`: "yes: <renderer>" or "no: <why>".
std::string describe();

}  // namespace trc::gpu
