// SPDX-License-Identifier: LGPL-2.1-or-later
// The Raycaster's bricked volumes (render/bricks.h, render/brick_volume.h):
// the layout rule, the upload, and a cast's march over the bricks.
#include <algorithm>

#include <glm/glm.hpp>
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

bool Raycaster::set_bricked_volume(const Volume &v, const std::shared_ptr<const Volume> &shared) {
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
  if (shared)
    bricks_.use(VolumeTextureCache::get_bricks(shared, layout));  // throws GlError as upload
  else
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

namespace {

// The pixels (x0, y0) .. (x1, y1) whose rays can cross the box [lo, hi]:
// the bounding rectangle of its corners' projections, a pixel wider; the
// every pixel when a corner is not in front of the eye.  Not clipped to the
// image: the blocks' padding pixels beyond its edges cast rays too.  A box is convex, so
// a ray through it passes through its projection's hull.
glm::ivec4 screen_rect(const CameraFrame &cam, glm::vec3 lo, glm::vec3 hi, int width, int height) {
  const glm::ivec4 all(0, 0, 0x7fff, 0x7fff);
  glm::vec2 a(1e30f), b(-1e30f);
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    const glm::vec3 q = glm::transpose(cam.rotation) * (p - cam.eye);  // camera space, looking along -z
    if (q.z > -1e-4f) return all;
    // Inverse of the pixel ray (ray_sample.glsl): ndc = (2 (x + 0.5) / w - 1) tan, y flipped.
    const glm::vec2 ndc(q.x / -q.z / cam.tan_half_fov.x, q.y / -q.z / cam.tan_half_fov.y);
    const glm::vec2 px((ndc.x + 1.0f) * 0.5f * width - 0.5f, (1.0f - ndc.y) * 0.5f * height - 0.5f);
    a = glm::min(a, px);
    b = glm::max(b, px);
  }
  a = glm::clamp(glm::floor(a) - 1.0f, glm::vec2(-1.0f), glm::vec2(32768.0f));
  b = glm::clamp(glm::ceil(b) + 1.0f, glm::vec2(-1.0f), glm::vec2(32768.0f));
  return glm::ivec4(int(a.x), int(a.y), int(b.x), int(b.y));
}

}  // namespace

void Raycaster::march_bricks(GLuint prog, const Scene &scene, bool gradient_volume, bool shown,
                             const std::vector<uint32_t> &tasks,
                             const std::function<void(GLuint, const std::vector<uint32_t> &)> &dispatch) {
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
    // there, as one texture's does); the march box is the core a voxel wider.
    glm::vec3 lo(b.lo), hi(b.hi), march_lo, march_hi;
    for (int a = 0; a < 3; ++a) {
      if (b.lo[a] == 0) lo[a] = -1e30f;
      if (b.hi[a] == layout.dims[a]) hi[a] = 1e30f;
      march_lo[a] = b.lo[a] == 0 ? -1e30f : world(glm::vec3(float(b.lo[a] - 1)))[a];
      march_hi[a] = b.hi[a] == layout.dims[a] ? 1e30f : world(glm::vec3(float(b.hi[a] + 1)))[a];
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
    if (first) {
      dispatch(prog, tasks);  // starts every pass, whether its ray meets this brick or not
    } else {
      // The samples lie in the volume's box: the face bricks' share of it,
      // a voxel wider.
      const glm::vec3 box_lo = world(glm::max(glm::vec3(b.lo), glm::vec3(0.0f)) - 1.0f),
                      box_hi = world(glm::min(glm::vec3(b.hi), n) + 1.0f);
      const glm::ivec4 r = screen_rect(cam, box_lo, box_hi, width_, height_);
      brick_tasks_.clear();
      for (uint32_t t : tasks) {
        const int x = int(t & 0x7fffu), y = int((t >> 15) & 0x7fffu);
        if (x >= r.x && x <= r.z && y >= r.y && y <= r.w) brick_tasks_.push_back(t);
      }
      if (!brick_tasks_.empty()) {
        glNamedBufferData(task_buf_.get(), static_cast<GLsizeiptr>(brick_tasks_.size() * sizeof(uint32_t)),
                          brick_tasks_.data(), GL_STREAM_DRAW);
        dispatch(prog, brick_tasks_);
      }
    }
    // The next brick reads the passes this one wrote.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    first = false;
  }
  if (!shown) return;
  glNamedBufferData(task_buf_.get(), static_cast<GLsizeiptr>(tasks.size() * sizeof(uint32_t)), tasks.data(),
                    GL_STREAM_DRAW);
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
  dispatch(e, tasks);
}

}  // namespace balance
