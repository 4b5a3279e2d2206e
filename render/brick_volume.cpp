// SPDX-License-Identifier: LGPL-2.1-or-later
// See brick_volume.h.
#include "render/brick_volume.h"

#include <cstdio>
#include <string>

#include "render/egl_context.h"
#include "render/io/volume.h"

namespace balance {

void BrickVolume::reset() {
  gradients_.clear();
  textures_.clear();
  layout_ = BrickLayout{};
}

void BrickVolume::upload(const Volume &v, const BrickLayout &layout) {
  reset();
  if (layout.dims != glm::ivec3(v.nx, v.ny, v.nz) || v.data.size() != v.voxel_count())
    throw GlError("bricking: layout does not match the volume");
  while (glGetError() != GL_NO_ERROR) {
  }
  std::vector<GlTexture> textures;
  // Each brick straight from the volume's array: the unpack state picks its
  // sub-box, no copy.
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, v.nx);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, v.ny);
  for (const Brick &b : layout.bricks) {
    GlTexture t = make_texture(GL_TEXTURE_3D);
    glTextureStorage3D(t.get(), 1, GL_R32F, b.tex_dims.x, b.tex_dims.y, b.tex_dims.z);
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) {
      glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(t.get(), w, GL_CLAMP_TO_EDGE);
      glPixelStorei(GL_UNPACK_SKIP_PIXELS, b.tex_lo.x);
      glPixelStorei(GL_UNPACK_SKIP_ROWS, b.tex_lo.y);
      glPixelStorei(GL_UNPACK_SKIP_IMAGES, b.tex_lo.z);
      glTextureSubImage3D(t.get(), 0, 0, 0, 0, b.tex_dims.x, b.tex_dims.y, b.tex_dims.z, GL_RED, GL_FLOAT,
                          v.data.data());
      e = glGetError();
    }
    if (e != GL_NO_ERROR) {
      for (GLenum p : {GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS,
                       GL_UNPACK_SKIP_IMAGES})
        glPixelStorei(p, 0);
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "volume brick %d,%d,%d (%dx%dx%d texels, %.0f MiB) could not be made: GL error 0x%04x", b.index.x,
                    b.index.y, b.index.z, b.tex_dims.x, b.tex_dims.y, b.tex_dims.z, b.texels() * 4.0 / (1 << 20), e);
      throw GlError(buf);
    }
    textures.push_back(std::move(t));
  }
  for (GLenum p : {GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS,
                   GL_UNPACK_SKIP_IMAGES})
    glPixelStorei(p, 0);
  glFinish();
  textures_ = std::move(textures);
  layout_ = layout;
}

void BrickVolume::compute_gradients(bool float32) {
  std::vector<GradientVolume> g(textures_.size());
  for (size_t i = 0; i < textures_.size(); ++i) g[i].compute(textures_[i].get(), layout_.bricks[i].tex_dims, float32);
  gradients_ = std::move(g);
}

size_t BrickVolume::gradient_bytes() const {
  if (gradients_.empty()) return 0;
  return layout_.texels() * (gradients_[0].float32() ? 16 : kGradientBytesPerVoxel);
}

}  // namespace balance
