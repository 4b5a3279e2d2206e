// SPDX-License-Identifier: LGPL-2.1-or-later
// Gradients fetched once: the per-voxel central differences of a volume as an
// RGBA16F 3D texture (render/shaders/gradient.comp.glsl), computed on the GPU
// from the volume texture, so that a shaded sample reads one texel instead of
// six (render/shaders/gradient_volume.glsl).
//
// The rule: a volume gets a gradient volume when its 8 bytes per voxel fit the
// raycaster's gradient budget (kDefaultGradientBudget, 512 MiB: up to 67.1 M
// voxels, 406^3), else shaded samples difference on the fly.  It is made at the
// first shaded cast of a volume, so a scene without shading never has one.
// Why 512 MiB: a real 301x370x316 MRI (35.2 M voxels) was just over the 256 MiB
// this once was, and with its gradient volume (269 MiB, made in 1.0 s) a
// shaded 1024x600 frame renders in 129 ms instead of 232 ms on llvmpipe
// (docs/results/render.md).  Each raycaster (each server session) makes its own.
#pragma once

#include <cstddef>
#include <glm/vec3.hpp>

#include "render/gl_objects.h"

namespace balance {

constexpr size_t kGradientBytesPerVoxel = 8;  // RGBA16F
constexpr size_t kDefaultGradientBudget = size_t(512) << 20;

// Whether a dims volume gets a gradient volume under `budget_bytes`.
bool gradient_volume_fits(glm::ivec3 dims, size_t budget_bytes);

class GradientVolume {
 public:
  // Computes the gradient volume of the R32F texture `volume` (dims voxels).
  // Needs a current context; throws GlError when the texture cannot be made.
  // `float32`: RGBA32F instead of RGBA16F (for measurements).
  void compute(GLuint volume, glm::ivec3 dims, bool float32 = false);
  void reset() { tex_.reset(); }
  GLuint texture() const { return tex_.get(); }
  bool float32() const { return float32_; }  // of the texture made last
  // Its w is the voxel value, xyz the differences.
  explicit operator bool() const { return bool(tex_); }

 private:
  GlTexture tex_;
  bool float32_ = false;
  GlProgram program_[2];  // [float32]
};

}  // namespace balance
