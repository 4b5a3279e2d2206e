// SPDX-License-Identifier: LGPL-2.1-or-later
// See volume_texture_cache.h.
#include "render/volume_texture_cache.h"

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "render/egl_context.h"

namespace balance {

namespace {

struct Entry {
  EGLDisplay display;
  EGLContext group;                            // the display's share root, or the context itself outside the group
  std::weak_ptr<const Volume> volume;          // compared by owner, not by address
  std::weak_ptr<const VolumeTexture> texture;  // one texture, or
  std::weak_ptr<const BrickTextures> bricks;   // the bricks of one layout
  bool bricked = false;
  bool expired() const { return volume.expired() || (bricked ? bricks.expired() : texture.expired()); }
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

bool same_layout(const BrickLayout &a, const BrickLayout &b) {
  if (a.dims != b.dims || a.count() != b.count()) return false;
  for (size_t i = 0; i < a.count(); ++i)
    if (a.bricks[i].tex_lo != b.bricks[i].tex_lo || a.bricks[i].tex_dims != b.bricks[i].tex_dims) return false;
  return true;
}

// The current context's display and key group; throws GlError without one.
std::pair<EGLDisplay, EGLContext> current_group(const char *who, bool *shared) {
  const EGLDisplay display = eglGetCurrentDisplay();
  if (display == EGL_NO_DISPLAY || eglGetCurrentContext() == EGL_NO_CONTEXT)
    throw GlError(std::string(who) + ": no current GL context");
  const EGLContext current = eglGetCurrentContext();
  *shared = EglContext::in_share_group(current);
  return {display, *shared ? EglContext::share_root(display) : current};
}

// With s.lock held: drops the expired entries, then offers `accepts` the
// entries of `volume` for the display and group until it takes one.
template <class Accepts>
void find_live(State &s, EGLDisplay display, EGLContext group, const std::shared_ptr<const Volume> &volume,
               Accepts accepts) {
  s.entries.erase(std::remove_if(s.entries.begin(), s.entries.end(), [](const Entry &e) { return e.expired(); }),
                  s.entries.end());
  for (const Entry &e : s.entries)
    if (e.display == display && e.group == group && same_owner(e.volume, volume) && accepts(e)) return;
}

// The voxels [lo, lo + dims) of v into the texture `name` (R32F, trilinear,
// clamped to edge), straight from the volume's array (the unpack state picks
// the box, no copy): GL_NO_ERROR, or the error of its storage or upload.
GLenum upload_box(GLuint name, const Volume &v, glm::ivec3 lo, glm::ivec3 dims) {
  while (glGetError() != GL_NO_ERROR) {
  }
  glTextureStorage3D(name, 1, GL_R32F, dims.x, dims.y, dims.z);
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) return e;
  glTextureParameteri(name, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(name, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTextureParameteri(name, w, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, v.nx);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, v.ny);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, lo.x);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, lo.y);
  glPixelStorei(GL_UNPACK_SKIP_IMAGES, lo.z);
  glTextureSubImage3D(name, 0, 0, 0, 0, dims.x, dims.y, dims.z, GL_RED, GL_FLOAT, v.data.data());
  e = glGetError();
  for (GLenum p : {GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS,
                   GL_UNPACK_SKIP_IMAGES})
    glPixelStorei(p, 0);
  return e;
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
  bool shared = false;
  const auto [display, group] = current_group("VolumeTextureCache::get", &shared);
  State &s = state();
  std::lock_guard<std::mutex> lock(s.lock);
  std::shared_ptr<const VolumeTexture> found;
  find_live(s, display, group, volume, [&](const Entry &e) {
    if (!e.bricked) found = e.texture.lock();
    return found != nullptr;
  });
  if (found) {
    ++s.hits;
    return found;
  }
  GLuint name = 0;
  glCreateTextures(GL_TEXTURE_3D, 1, &name);
  auto texture = std::make_shared<const VolumeTexture>(display, shared, name, glm::ivec3(v.nx, v.ny, v.nz));
  GLenum err = upload_box(name, v, glm::ivec3(0), glm::ivec3(v.nx, v.ny, v.nz));
  // Complete before another context of the group binds it.
  glFinish();
  if (err == GL_NO_ERROR) err = glGetError();
  if (err != GL_NO_ERROR) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "uploading a %dx%dx%d volume texture: GL error 0x%04x", v.nx, v.ny, v.nz, err);
    throw GlError(buf);  // the texture is deleted with `texture`
  }
  ++s.uploads;
  s.entries.push_back({display, group, volume, texture, {}, false});
  return texture;
}

size_t BrickTextures::bytes() const {
  size_t n = 0;
  for (const auto &b : bricks) n += b->bytes();
  return n;
}

std::shared_ptr<const BrickTextures> upload_bricks(const Volume &v, const BrickLayout &layout, bool shared) {
  if (layout.dims != glm::ivec3(v.nx, v.ny, v.nz) || v.data.size() != v.voxel_count())
    throw GlError("bricking: layout does not match the volume");
  auto out = std::make_shared<BrickTextures>();
  out->layout = layout;
  const EGLDisplay display = eglGetCurrentDisplay();
  for (const Brick &b : layout.bricks) {
    GLuint name = 0;
    glCreateTextures(GL_TEXTURE_3D, 1, &name);
    out->bricks.push_back(std::make_unique<VolumeTexture>(display, shared, name, b.tex_dims));
    if (const GLenum e = upload_box(name, v, b.tex_lo, b.tex_dims); e != GL_NO_ERROR) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "volume brick %d,%d,%d (%dx%dx%d texels, %.0f MiB) could not be made: GL error 0x%04x", b.index.x,
                    b.index.y, b.index.z, b.tex_dims.x, b.tex_dims.y, b.tex_dims.z, b.texels() * 4.0 / (1 << 20), e);
      throw GlError(buf);  // the bricks made so far are deleted with `out`
    }
  }
  // Complete before another context of the group binds them.
  glFinish();
  return out;
}

std::shared_ptr<const BrickTextures> VolumeTextureCache::get_bricks(const std::shared_ptr<const Volume> &volume,
                                                                    const BrickLayout &layout) {
  if (!volume) throw GlError("VolumeTextureCache::get_bricks: no volume");
  bool shared = false;
  const auto [display, group] = current_group("VolumeTextureCache::get_bricks", &shared);
  State &s = state();
  std::lock_guard<std::mutex> lock(s.lock);
  std::shared_ptr<const BrickTextures> found;
  find_live(s, display, group, volume, [&](const Entry &e) {
    if (e.bricked)
      if (auto b = e.bricks.lock(); b && same_layout(b->layout, layout)) found = std::move(b);
    return found != nullptr;
  });
  if (found) {
    ++s.hits;
    return found;
  }
  auto bricks = upload_bricks(*volume, layout, shared);  // under the lock, as get()'s upload
  ++s.uploads;
  s.entries.push_back({display, group, volume, {}, bricks, true});
  return bricks;
}

VolumeTextureCache::Stats VolumeTextureCache::stats() {
  State &s = state();
  std::lock_guard<std::mutex> lock(s.lock);
  Stats st;
  st.uploads = s.uploads;
  st.hits = s.hits;
  for (const Entry &e : s.entries) {
    if (auto t = e.texture.lock()) {
      ++st.live;
      st.live_bytes += t->bytes();
    }
    if (auto b = e.bricks.lock()) {
      ++st.live;
      st.live_bytes += b->bytes();
    }
  }
  return st;
}

}  // namespace balance
