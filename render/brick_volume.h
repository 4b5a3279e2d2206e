// SPDX-License-Identifier: LGPL-2.1-or-later
// The GL textures of a bricked volume (render/bricks.h): per brick an R32F
// texture of its core and overlap (trilinear, clamped to edge) and, made on
// demand, its gradient volume (render/gradient_volume.h, computed from the
// brick's own texels: the ones its outer layer gets wrong are never read).
// The min/max grid and skip map stay whole-volume (render/skip_map.h: a few
// MiB at 1024^3), since the leaps work in the whole volume's coordinates.
// Every method needs the owning context current.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "render/bricks.h"
#include "render/gl_objects.h"
#include "render/gradient_volume.h"

namespace balance {

struct Volume;

class BrickVolume {
 public:
  // Uploads every brick of `layout` from `volume`.  Throws GlError naming the
  // brick and its size when GL cannot allocate one (then nothing is kept).
  void upload(const Volume &volume, const BrickLayout &layout);
  void reset();
  explicit operator bool() const { return !textures_.empty(); }
  const BrickLayout &layout() const { return layout_; }
  GLuint texture(int brick) const { return textures_[brick].get(); }

  // Makes every brick's gradient volume (throws GlError when one cannot be
  // made; then none is kept).
  void compute_gradients(bool float32);
  void reset_gradients() { gradients_.clear(); }
  bool has_gradients() const { return !gradients_.empty(); }
  bool gradients_float32() const { return !gradients_.empty() && gradients_[0].float32(); }
  GLuint gradient(int brick) const { return gradients_[brick].texture(); }

  size_t volume_bytes() const { return layout_.texels() * sizeof(float) * (textures_.empty() ? 0 : 1); }
  size_t gradient_bytes() const;

 private:
  BrickLayout layout_;
  std::vector<GlTexture> textures_;
  std::vector<GradientVolume> gradients_;
};

}  // namespace balance
