// A headless OpenGL 4.3 core context through EGL, RAII-owned.
//
// Platforms, in the order tried when no device is named:
//   1. EGL_EXT_platform_device: each EGL device; hardware devices (NVIDIA) first.
//   2. EGL_MESA_platform_surfaceless: Mesa (llvmpipe on machines without a GPU).
// The context has no surface (EGL_KHR_surfaceless_context): all rendering goes to
// textures and buffers.  A context is current in at most one thread at a time;
// ScopedCurrent binds it for a scope (the streaming thread binds it per buffer).
#pragma once

#include <EGL/egl.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace balance {

class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class EglContext {
 public:
  // device < 0: automatic choice; otherwise the index into the EGL device list.
  explicit EglContext(int device = -1);
  ~EglContext();
  EglContext(const EglContext &) = delete;
  EglContext &operator=(const EglContext &) = delete;

  void make_current();
  void release_current();
  // A one-line description: platform, vendor, renderer, GL version.
  const std::string &description() const { return description_; }
  bool is_software() const { return software_; }

  class ScopedCurrent {
   public:
    explicit ScopedCurrent(EglContext &c) : c_(c) { c_.make_current(); }
    ~ScopedCurrent() { c_.release_current(); }
    ScopedCurrent(const ScopedCurrent &) = delete;
    ScopedCurrent &operator=(const ScopedCurrent &) = delete;

   private:
    EglContext &c_;
  };

 private:
  bool try_display(EGLDisplay display, const std::string &platform, std::string &why);

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string description_;
  bool software_ = false;
};

}  // namespace balance
