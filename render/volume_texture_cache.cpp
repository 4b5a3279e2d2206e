// SPDX-License-Identifier: LGPL-2.1-or-later
// See volume_texture_cache.h.
#include "render/volume_texture_cache.h"

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "render/egl_context.h"

namespace balance {

namespace {

struct Entry {
  EGLDisplay display;
  EGLContext group;                    // the display's share root, or the context itself outside the group
  std::weak_ptr<const Volume> volume;  // compared by owner, not by address
  std::weak_ptr<const VolumeTexture> texture;
};

struct State {
  std::mutex lock;
  std::vector<Entry> entries;
  size_t uploads = 0, hits = 0;
};

State &state() {
  static State s;
  return s;
}

bool same_owner(const std::weak_ptr<const Volume> &a, const std::shared_ptr<const Volume> &b) {
  return !a.owner_before(b) && !b.owner_before(a);
}

}  // namespace

void check_volume_texture(const Volume &v) {
  if (v.nx < 1 || v.ny < 1 || v.nz < 1 || v.data.size() != static_cast<size_t>(v.nx) * v.ny * v.nz)
    throw GlError("volume has inconsistent dimensions");
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  if (v.nx > max3d || v.ny > max3d || v.nz > max3d)
    throw GlError("volume " + std::to_string(v.nx) + "x" + std::to_string(v.ny) + "x" + std::to_string(v.nz) +
                  " exceeds the GL 3D texture limit of " + std::to_string(max3d));
}

VolumeTexture::~VolumeTexture() {
  // With the holder's context current (the Raycaster's destructor), or with
  // the share root made current for this call.
  if (!shared_) {
    // Only its own context can delete it; with none current it is left.
    if (eglGetCurrentContext() != EGL_NO_CONTEXT) glDeleteTextures(1, &name_);
    return;
  }
  EglContext::RootScope scope(display_);
  if (scope.current()) glDeleteTextures(1, &name_);
}

std::shared_ptr<const VolumeTexture> VolumeTextureCache::get(const std::shared_ptr<const Volume> &volume) {
  if (!volume) throw GlError("VolumeTextureCache::get: no volume");
  const Volume &v = *volume;
  check_volume_texture(v);
  const EGLDisplay display = eglGetCurrentDisplay();
  if (display == EGL_NO_DISPLAY || eglGetCurrentContext() == EGL_NO_CONTEXT)
    throw GlError("VolumeTextureCache::get: no current GL context");
  const EGLContext current = eglGetCurrentContext();
  const bool shared = EglContext::in_share_group(current);
  const EGLContext group = shared ? EglContext::share_root(display) : current;
  State &s = state();
  std::lock_guard<std::mutex> lock(s.lock);
  s.entries.erase(std::remove_if(s.entries.begin(), s.entries.end(),
                                 [](const Entry &e) { return e.texture.expired() || e.volume.expired(); }),
                  s.entries.end());
  for (const Entry &e : s.entries)
    if (e.display == display && e.group == group && same_owner(e.volume, volume))
      if (auto t = e.texture.lock()) {
        ++s.hits;
        return t;
      }
  GLuint name = 0;
  glCreateTextures(GL_TEXTURE_3D, 1, &name);
  auto texture = std::make_shared<const VolumeTexture>(display, shared, name, glm::ivec3(v.nx, v.ny, v.nz));
  glTextureStorage3D(name, 1, GL_R32F, v.nx, v.ny, v.nz);
  glTextureParameteri(name, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(name, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTextureParameteri(name, w, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage3D(name, 0, 0, 0, 0, v.nx, v.ny, v.nz, GL_RED, GL_FLOAT, v.data.data());
  // Complete before another context of the group binds it.
  glFinish();
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "uploading a %dx%dx%d volume texture: GL error 0x%04x", v.nx, v.ny, v.nz, err);
    throw GlError(buf);  // the texture is deleted with `texture`
  }
  ++s.uploads;
  s.entries.push_back({display, group, volume, texture});
  return texture;
}

VolumeTextureCache::Stats VolumeTextureCache::stats() {
  State &s = state();
  std::lock_guard<std::mutex> lock(s.lock);
  Stats st;
  st.uploads = s.uploads;
  st.hits = s.hits;
  for (const Entry &e : s.entries)
    if (auto t = e.texture.lock()) {
      ++st.live;
      st.live_bytes += t->bytes();
    }
  return st;
}

}  // namespace balance
