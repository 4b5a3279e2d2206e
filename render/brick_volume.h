// SPDX-License-Identifier: LGPL-2.1-or-later
// The GL textures of a bricked volume (render/bricks.h): per brick an R32F
// texture of its core and overlap (trilinear, clamped to edge) and, made on
// demand, its gradient volume (render/gradient_volume.h, computed from the
// brick's own texels: the ones its outer layer gets wrong are never read).
// The min/max grid and skip map stay whole-volume (render/skip_map.h: a few
// MiB at 1024^3), since the leaps work in the whole volume's coordinates.
// Every method needs the owning context current.  The bricks' textures may be
// shared between sessions (render/volume_texture_cache.h); the gradient
// volumes are each raycaster's own.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "render/bricks.h"
#include "render/gl_objects.h"
#include "render/gradient_volume.h"
#include "render/volume_texture_cache.h"

namespace balance {

struct Volume;

class BrickVolume {
 public:
  // Uploads every brick of `layout` from `volume`, for this raycaster alone.
  // Throws GlError naming the brick and its size when GL cannot allocate one
  // (then nothing is kept).
  void upload(const Volume &volume, const BrickLayout &layout);
  // Takes bricks made already (VolumeTextureCache::get_bricks: shared with
  // the other sessions that show the volume).
  void use(std::shared_ptr<const BrickTextures> bricks);
  void reset();
  explicit operator bool() const { return textures_ && !textures_->bricks.empty(); }
  const BrickLayout &layout() const { return layout_; }
  GLuint texture(int brick) const { return textures_->bricks[brick]->name(); }

  // Makes every brick's gradient volume (throws GlError when one cannot be
  // made; then none is kept).
  void compute_gradients(bool float32);
  void reset_gradients() { gradients_.clear(); }
  bool has_gradients() const { return !gradients_.empty(); }
  bool gradients_float32() const { return !gradients_.empty() && gradients_[0].float32(); }
  GLuint gradient(int brick) const { return gradients_[brick].texture(); }

  size_t volume_bytes() const { return textures_ ? layout_.texels() * sizeof(float) : 0; }
  size_t gradient_bytes() const;

 private:
  BrickLayout layout_;
  std::shared_ptr<const BrickTextures> textures_;  // shared or this raycaster's own
  std::vector<GradientVolume> gradients_;
};

}  // namespace balance
