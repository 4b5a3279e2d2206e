// SPDX-License-Identifier: LGPL-2.1-or-later
// The Raycaster's bricked volumes (render/bricks.h, render/brick_volume.h):
// the layout rule, the upload, and a cast's march over the bricks.
#include <algorithm>
#include <string>

#include "render/egl_context.h"
#include "render/io/volume.h"
#include "render/raycaster.h"
#include "render/shader_sources.h"

namespace balance {

BrickLayout Raycaster::brick_layout_for(glm::ivec3 dims) const {
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  const int max_edge = brick_max_edge_ > 0 ? std::min(brick_max_edge_, int(max3d)) : int(max3d);
  return plan_bricks(dims, max_edge, brick_max_bytes_ ? brick_max_bytes_ : brick_byte_cap());
}

bool Raycaster::set_bricked_volume(const Volume &v) {
  if (v.nx < 1 || v.ny < 1 || v.nz < 1 || v.data.size() != v.voxel_count())
    throw GlError("volume has inconsistent dimensions");
  const BrickLayout layout = brick_layout_for(glm::ivec3(v.nx, v.ny, v.nz));  // throws for one no layout holds
  if (layout.count() == 1) {
    bricks_.reset();
    return false;
  }
  // The one-texture state goes first: its memory may be what the bricks need.
  volume_tex_.reset();
  shared_tex_.reset();
  gradient_.reset();
  half_in_use_ = false;
  dims_ = glm::ivec3(0);
  bricks_.upload(v, layout);  // throws GlError naming the brick GL could not make
  dims_ = layout.dims;
  set_geometry(v);
  return true;
}

RaycasterMemory Raycaster::memory() const {
  RaycasterMemory m;
  const size_t voxels = size_t(dims_.x) * dims_.y * dims_.z;
  if (bricks_) {
    m.volume_bytes = bricks_.volume_bytes();
    m.gradient_bytes = bricks_.gradient_bytes();
  } else if (volume_texture()) {
    m.volume_bytes = voxels * (half_in_use_ ? 2 : 4);
    if (gradient_) m.gradient_bytes = voxels * (gradient_.float32() ? 16 : kGradientBytesPerVoxel);
  }
  const glm::ivec3 c = skip_.cells();
  m.skip_bytes = size_t(c.x) * c.y * c.z;
  return m;
}

void Raycaster::march_bricks(GLuint prog, const Scene &scene, bool gradient_volume, bool shown,
                             const std::function<void(GLuint)> &dispatch) {
  const BrickLayout &layout = bricks_.layout();
  const glm::vec3 n(dims_);
  // World position w and voxel coordinate x = tex n: w = (x / n - 0.5) 2 box_half.
  const auto world = [&](glm::vec3 x) { return (x / n - 0.5f) * 2.0f * box_half_; };
  const CameraFrame cam = camera_frame(scene.camera, width_, height_);
  const std::vector<int> order = layout.order((cam.eye / (2.0f * box_half_) + 0.5f) * n);
  glUniform3fv(glGetUniformLocation(prog, "u_volume_voxels"), 1, &n.x);
  bool first = true;
  for (int i : order) {
    const Brick &b = layout.bricks[i];
    // Cores on the volume's faces reach beyond them (the sampler clamps
    // there, as one texture's does).
    glm::vec3 lo(b.lo), hi(b.hi), march_lo, march_hi;
    for (int a = 0; a < 3; ++a) {
      if (b.lo[a] == 0) lo[a] = -1e30f;
      if (b.hi[a] == layout.dims[a]) hi[a] = 1e30f;
      march_lo[a] = b.lo[a] == 0 ? -1e30f : world(glm::vec3(b.lo[a] - 1))[a];
      march_hi[a] = b.hi[a] == layout.dims[a] ? 1e30f : world(glm::vec3(b.hi[a] + 1))[a];
    }
    const glm::vec3 scale = n / glm::vec3(b.tex_dims), offset = -glm::vec3(b.tex_lo) / glm::vec3(b.tex_dims);
    glUseProgram(prog);
    glUniform3fv(glGetUniformLocation(prog, "u_core_lo"), 1, &lo.x);
    glUniform3fv(glGetUniformLocation(prog, "u_core_hi"), 1, &hi.x);
    glUniform3fv(glGetUniformLocation(prog, "u_march_lo"), 1, &march_lo.x);
    glUniform3fv(glGetUniformLocation(prog, "u_march_hi"), 1, &march_hi.x);
    glUniform3fv(glGetUniformLocation(prog, "u_brick_scale"), 1, &scale.x);
    glUniform3fv(glGetUniformLocation(prog, "u_brick_offset"), 1, &offset.x);
    glUniform1ui(glGetUniformLocation(prog, "u_first_brick"), first ? 1u : 0u);
    glBindTextureUnit(0, bricks_.texture(i));
    if (gradient_volume) glBindTextureUnit(3, bricks_.gradient(i));
    dispatch(prog);
    // The next brick reads the passes this one wrote.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    first = false;
  }
  if (!shown) return;
  if (!brick_emit_program_) {
    const char *common = shader_source("common.glsl"), *out = shader_source("output_displayed.glsl"),
               *emit = shader_source("brick_emit.glsl");
    if (!common || !out || !emit) throw GlError("shader stage missing from the build: brick_emit.glsl");
    brick_emit_program_ = build_compute_program(
        std::string("#version 430 core\n") + common + "\n" + out + "\n" + emit + "\n", "bricked cast: shown values");
  }
  const GLuint e = brick_emit_program_.get();
  glUseProgram(e);
  glUniform3fv(glGetUniformLocation(e, "u_background"), 1, &scene.background.x);
  glUniform1i(glGetUniformLocation(e, "u_blocks_x"), bx_);
  dispatch(e);
}

}  // namespace balance
