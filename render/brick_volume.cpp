// SPDX-License-Identifier: LGPL-2.1-or-later
// See brick_volume.h.
#include "render/brick_volume.h"

#include <utility>

#include "render/egl_context.h"
#include "render/io/volume.h"

namespace balance {

void BrickVolume::reset() {
  gradients_.clear();
  textures_.reset();
  layout_ = BrickLayout{};
}

void BrickVolume::upload(const Volume &v, const BrickLayout &layout) {
  reset();
  textures_ = upload_bricks(v, layout, EglContext::in_share_group(eglGetCurrentContext()));
  layout_ = layout;
}

void BrickVolume::use(std::shared_ptr<const BrickTextures> bricks) {
  reset();
  if (!bricks) return;
  layout_ = bricks->layout;
  textures_ = std::move(bricks);
}

void BrickVolume::compute_gradients(bool float32) {
  const size_t n = textures_ ? textures_->bricks.size() : 0;
  std::vector<GradientVolume> g(n);
  for (size_t i = 0; i < n; ++i) g[i].compute(texture(static_cast<int>(i)), layout_.bricks[i].tex_dims, float32);
  gradients_ = std::move(g);
}

size_t BrickVolume::gradient_bytes() const {
  if (gradients_.empty()) return 0;
  return layout_.texels() * (gradients_[0].float32() ? 16 : kGradientBytesPerVoxel);
}

}  // namespace balance
