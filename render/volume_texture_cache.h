// SPDX-License-Identifier: LGPL-2.1-or-later
// Volume textures shared between the GL contexts of a process.  EglContext puts
// every context on one EGL display into one share group (render/egl_context.h),
// so a texture uploaded in one volraysrc session's context can be sampled in
// another's: sessions showing the same volume (the same loaded Volume, which
// render/volume_cache.h already shares in system memory) hold one 3D texture of
// it instead of one each.  At 192^3 voxels that is 28 MB of GPU (on llvmpipe:
// system) memory per further session; at 512^3, 512 MB.
//
// A bricked volume (render/bricks.h) is shared the same way, as the set of its
// bricks' textures for one layout: a session whose brick limits give another
// layout uploads its own.
//
// A context outside the share group (a driver that refused a shared context:
// EglContext::shares_objects() false) gets textures of its own: the key's group
// is then the context itself.
//
// Entries are weak, as in VolumeCache: a texture lives while a Raycaster holds
// it and is deleted with the last holder (then with that holder's context
// current -- the Raycaster is destroyed with its context current -- or, when
// none is, with the display's share root made current for the call).  The key
// is the display of the current context and the Volume object itself (its
// shared_ptr's owner, so a new Volume at a freed one's address is another
// key).  Thread safe; the upload runs under the cache's lock in the asking
// thread's context, followed by glFinish, so the texture is complete before any
// other context of the group binds it (GL 4.5 core, section 5.3: changes to a
// shared object are visible to other contexts once the changing context has
// finished them and the object is bound again; the Raycaster binds per cast).
#pragma once

#include <EGL/egl.h>

#include <cstddef>
#include <memory>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <glm/vec3.hpp>

#include "render/bricks.h"
#include "render/io/volume.h"

namespace balance {

class VolumeTexture {
 public:
  // `shared`: made in a context of the display's share group (else only its
  // own context may use and delete it).
  VolumeTexture(EGLDisplay display, bool shared, GLuint name, glm::ivec3 dims)
      : display_(display), shared_(shared), name_(name), dims_(dims) {}
  ~VolumeTexture();
  VolumeTexture(const VolumeTexture &) = delete;
  VolumeTexture &operator=(const VolumeTexture &) = delete;
  GLuint name() const { return name_; }
  glm::ivec3 dims() const { return dims_; }
  size_t bytes() const { return static_cast<size_t>(dims_.x) * dims_.y * dims_.z * sizeof(float); }

 private:
  EGLDisplay display_;
  bool shared_;
  GLuint name_;
  glm::ivec3 dims_;
};

// The textures of a bricked volume, brick by brick (R32F, trilinear, clamped to
// edge: render/brick_volume.h), with the layout they were made for.
struct BrickTextures {
  BrickLayout layout;
  std::vector<std::unique_ptr<VolumeTexture>> bricks;
  size_t bytes() const;
};

// Uploads every brick of `layout` from `volume` in the current context
// (`shared`: a context of the display's share group).  Throws GlError naming
// the brick GL cannot make, or for a layout that does not match the volume;
// then nothing is kept.
std::shared_ptr<const BrickTextures> upload_bricks(const Volume &volume, const BrickLayout &layout, bool shared);

// Throws GlError for a volume whose dimensions do not match its data or exceed
// GL_MAX_3D_TEXTURE_SIZE of the current context (every volume upload checks).
// (Raycaster::set_volume holds a volume over that limit, or over the
// per-texture byte cap, as bricks of its own instead: render/bricks.h.)
void check_volume_texture(const Volume &volume);

class VolumeTextureCache {
 public:
  // The R32F texture of `volume` (trilinear, clamped to edge) for the share
  // group of the current context: shared when a context of the group made it
  // already, else uploaded now.  A context must be current.  Throws GlError
  // (render/egl_context.h) for a volume whose dimensions do not match its
  // data or exceed GL_MAX_3D_TEXTURE_SIZE, or when no context is current.
  static std::shared_ptr<const VolumeTexture> get(const std::shared_ptr<const Volume> &volume);
  // The same for `volume` held as the bricks of `layout`: shared when a
  // context of the group made them already for an equal layout, else uploaded
  // now (upload_bricks).  Counted in the stats as one texture of their bytes.
  static std::shared_ptr<const BrickTextures> get_bricks(const std::shared_ptr<const Volume> &volume,
                                                         const BrickLayout &layout);

  struct Stats {
    size_t live = 0;        // textures held by someone now
    size_t live_bytes = 0;  // their texel bytes
    size_t uploads = 0;     // textures made since the start of the process
    size_t hits = 0;        // requests answered with a live texture
  };
  static Stats stats();
};

}  // namespace balance
