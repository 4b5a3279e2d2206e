// SPDX-License-Identifier: LGPL-2.1-or-later
// A headless OpenGL 4.3 core context through EGL, RAII-owned.
//
// Platforms, in the order tried when no device is named:
//   1. EGL_EXT_platform_device: each EGL device; hardware devices (NVIDIA) first.
//   2. EGL_MESA_platform_surfaceless: Mesa (llvmpipe on machines without a GPU).
// The context has no surface (EGL_KHR_surfaceless_context): all rendering goes to
// textures and buffers.  A context is current in at most one thread at a time;
// ScopedCurrent binds it for a scope (the streaming thread binds it per buffer).
//
// Share groups.  Every context of a process on one EGL display shares its
// objects (textures, buffers) with the others: each is created with
// share_context = the display's share root, a context made once per display
// and never made current except to delete a shared object that lost its last
// holder when no context is current (share_root_current).  So volraysrc
// sessions that show the same volume hold one texture of it
// (render/volume_texture_cache.h).  The root lives as long as the process, as
// the displays do (they are not terminated either).  A driver that refuses a
// shared context gets an unshared one (shares_objects() false).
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
  // Whether this context is in its display's share group (see above).
  bool shares_objects() const { return shared_; }
  EGLDisplay display() const { return display_; }

  // The share root of `display` (EGL_NO_CONTEXT before any EglContext was
  // made on it).
  static EGLContext share_root(EGLDisplay display);
  // Whether `context` is a live EglContext in its display's share group.
  static bool in_share_group(EGLContext context);
  // Makes the share root of `display` current in this thread for a scope
  // unless a context is current already; serialized process-wide (the root
  // may be current in one thread at a time).  For deleting shared objects.
  class RootScope {
   public:
    explicit RootScope(EGLDisplay display);
    ~RootScope();
    RootScope(const RootScope &) = delete;
    RootScope &operator=(const RootScope &) = delete;
    bool current() const { return current_; }  // some context of the group is current

   private:
    EGLDisplay display_;
    bool made_ = false, current_ = false;
  };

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
  bool shared_ = false;
};

}  // namespace balance
