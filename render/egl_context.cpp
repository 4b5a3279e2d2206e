// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/egl_context.h"

#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <vector>

namespace balance {

namespace {

bool has_extension(const char *list, const char *name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char *p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

template <typename T>
T egl_proc(const char *name) {
  return reinterpret_cast<T>(eglGetProcAddress(name));
}

// The share roots, per display; created under the lock, never destroyed.
std::mutex &roots_lock() {
  static std::mutex m;
  return m;
}
std::map<EGLDisplay, EGLContext> &roots() {
  static std::map<EGLDisplay, EGLContext> r;
  return r;
}
// The live contexts made in a share group (under roots_lock).
std::set<EGLContext> &grouped() {
  static std::set<EGLContext> g;
  return g;
}
// Serializes the use of a root as a current context.
std::mutex &root_current_lock() {
  static std::mutex m;
  return m;
}

std::string egl_error_string(EGLint e) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
  return buf;
}

// Leaves this thread with no context current and no EGL thread state.  The
// thread state matters at exit: libglvnd frees it in a thread-exit destructor,
// and a streaming thread of GStreamer's pool that exits while the process runs
// its exit handlers (libEGL's own teardown among them) crashed there in that
// destructor (check_volraysrc, about 1 run in 6).  Released here, nothing is
// left for it; eglReleaseThread costs well under a microsecond on Mesa, and the
// next eglMakeCurrent makes the state again.
void unbind_thread(EGLDisplay display) {
  eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglReleaseThread();
}

}  // namespace

EglContext::EglContext(int device) {
  const char *client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!client_ext || !get_platform_display)
    throw GlError(
        "EGL has no client extensions (EGL_EXT_platform_base): cannot open a headless "
        "display. Install Mesa's EGL (libegl-mesa0) or an NVIDIA driver with EGL.");

  std::string why;
  // 1. EGL devices (NVIDIA's headless path; Mesa lists its software device too).
  if (has_extension(client_ext, "EGL_EXT_platform_device") && has_extension(client_ext, "EGL_EXT_device_enumeration")) {
    auto query_devices = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    auto query_device_string = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    EGLint n = 0;
    if (query_devices && query_devices(0, nullptr, &n) && n > 0) {
      std::vector<EGLDeviceEXT> devices(n);
      query_devices(n, devices.data(), &n);
      if (device >= n)
        throw GlError("EGL device " + std::to_string(device) + " requested but only " + std::to_string(n) +
                      " device(s) exist (indices 0.." + std::to_string(n - 1) + ").");
      // Hardware devices first: Mesa's software device reports the extension
      // EGL_MESA_device_software.
      std::vector<int> order;
      if (device >= 0) {
        order.push_back(device);
      } else {
        for (int pass = 0; pass < 2; ++pass)
          for (int i = 0; i < n; ++i) {
            const char *ext = query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS) : nullptr;
            const bool software = has_extension(ext, "EGL_MESA_device_software");
            if ((pass == 0) != software) order.push_back(i);
          }
      }
      for (int i : order) {
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d != EGL_NO_DISPLAY && try_display(d, "device " + std::to_string(i), why)) return;
      }
      if (device >= 0) throw GlError("EGL device " + std::to_string(device) + ": " + why);
    }
  }
  // 2. Mesa's surfaceless platform.
  if (has_extension(client_ext, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && try_display(d, "surfaceless", why)) return;
  }
  throw GlError("No EGL display could give an OpenGL 4.3 core context" + (why.empty() ? std::string(".") : ": " + why) +
                " Check the GPU driver (NVIDIA: EGL device platform) or Mesa (libegl-mesa0, "
                "libgl1-mesa-dri).");
}

bool EglContext::try_display(EGLDisplay display, const std::string &platform, std::string &why) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    why = platform + ": eglInitialize failed (" + egl_error_string(eglGetError()) + ")";
    return false;
  }
  const char *ext = eglQueryString(display, EGL_EXTENSIONS);
  if (!has_extension(ext, "EGL_KHR_surfaceless_context") || !eglBindAPI(EGL_OPENGL_API)) {
    why = platform + ": no surfaceless desktop OpenGL";
    eglTerminate(display);
    return false;
  }
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  const bool no_config = has_extension(ext, "EGL_KHR_no_config_context");
  if (!no_config && (!eglChooseConfig(display, config_attribs, &config, 1, &n) || n < 1)) {
    why = platform + ": no OpenGL-capable EGLConfig";
    eglTerminate(display);
    return false;
  }
  const EGLint ctx_attribs[] = {
      EGL_CONTEXT_MAJOR_VERSION,           4,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  const EGLConfig cfg = no_config ? EGL_NO_CONFIG_KHR : config;
  EGLContext ctx = EGL_NO_CONTEXT;
  {
    // Into the display's share group: the root first, made on first use.
    std::lock_guard<std::mutex> lock(roots_lock());
    EGLContext &root = roots()[display];
    if (root == EGL_NO_CONTEXT) root = eglCreateContext(display, cfg, EGL_NO_CONTEXT, ctx_attribs);
    if (root != EGL_NO_CONTEXT) ctx = eglCreateContext(display, cfg, root, ctx_attribs);
    shared_ = ctx != EGL_NO_CONTEXT;
    if (shared_) grouped().insert(ctx);
    if (root == EGL_NO_CONTEXT) roots().erase(display);
  }
  if (ctx == EGL_NO_CONTEXT) ctx = eglCreateContext(display, cfg, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) {
    why = platform + ": eglCreateContext(OpenGL 4.3 core) failed (" + egl_error_string(eglGetError()) + ")";
    eglTerminate(display);
    return false;
  }
  display_ = display;
  context_ = ctx;
  make_current();
  const char *vendor = reinterpret_cast<const char *>(glGetString(GL_VENDOR));
  const char *renderer = reinterpret_cast<const char *>(glGetString(GL_RENDERER));
  const char *version = reinterpret_cast<const char *>(glGetString(GL_VERSION));
  description_ = "EGL " + platform + ": " + (vendor ? vendor : "?") + ", " + (renderer ? renderer : "?") + ", GL " +
                 (version ? version : "?");
  software_ = renderer && (std::strstr(renderer, "llvmpipe") || std::strstr(renderer, "softpipe"));
  release_current();
  return true;
}

EglContext::~EglContext() {
  if (display_ != EGL_NO_DISPLAY) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) {
      {
        std::lock_guard<std::mutex> lock(roots_lock());
        grouped().erase(context_);
      }
      eglDestroyContext(display_, context_);
    }
    // Released after the last EGL call: libglvnd makes the thread state again
    // in any call that goes to a vendor (eglDestroyContext records it as the
    // thread's last vendor), and that state left on a thread of GStreamer's or
    // gst-rtsp-server's pool (a media's NULL state change ends volraysrc
    // there) crashed in its thread-exit destructor when the thread exited
    // during the exit handlers (rtsp_server, about 1 run in 8 under load).
    unbind_thread(display_);
    // Displays are shared per platform and device within a process; terminating
    // would pull the display from under other elements' contexts, so leave it.
  }
}

void EglContext::make_current() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw GlError("eglMakeCurrent failed (" + egl_error_string(eglGetError()) + ")");
}

void EglContext::release_current() { unbind_thread(display_); }

EGLContext EglContext::share_root(EGLDisplay display) {
  std::lock_guard<std::mutex> lock(roots_lock());
  auto it = roots().find(display);
  return it == roots().end() ? EGL_NO_CONTEXT : it->second;
}

bool EglContext::in_share_group(EGLContext context) {
  std::lock_guard<std::mutex> lock(roots_lock());
  return grouped().count(context) != 0;
}

EglContext::RootScope::RootScope(EGLDisplay display) : display_(display) {
  if (eglGetCurrentContext() != EGL_NO_CONTEXT) {
    current_ = true;
    return;
  }
  const EGLContext root = share_root(display);
  if (root == EGL_NO_CONTEXT) return;
  root_current_lock().lock();
  made_ = current_ = eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, root) == EGL_TRUE;
  if (!made_) root_current_lock().unlock();
}

EglContext::RootScope::~RootScope() {
  if (!made_) return;
  unbind_thread(display_);
  root_current_lock().unlock();
}

}  // namespace balance
