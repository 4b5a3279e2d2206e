// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/raycaster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "codec/block_levels.h"
#include "render/egl_context.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/reconstruction.h"
#include "render/shader_sources.h"

namespace balance {

namespace {

std::string stage(const char *name) {
  const char *s = shader_source(name);
  if (!s) throw GlError(std::string("shader stage missing from the build: ") + name);
  return std::string("// ---- ") + name + "\n" + s + "\n";
}

int feature_key(const RenderFeatures &f, bool shown, bool skip, bool gradient_volume, int squarings, int cell_voxels,
                bool all_passes, bool value_in_gradient, bool bricked) {
  return (bricked ? 1 << 16 : 0) | (all_passes ? 1 << 14 : 0) | (value_in_gradient ? 1 << 15 : 0) |
         (f.shading ? 1 : 0) | (f.jitter ? 2 : 0) | (f.clip ? 4 : 0) | (shown ? 8 : 0) | (skip ? 16 : 0) |
         (f.shading && gradient_volume ? 32 : 0) | ((squarings + 1) << 6) | (skip ? cell_voxels << 9 : 0);
}

void check_gl(const char *what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x in %s", e, what);
    throw GlError(buf);
  }
}

}  // namespace

std::string Raycaster::variant_source(const RenderFeatures &features, bool shown) {
  return variant_source(features, shown, false, false);
}

int Raycaster::pass_squarings(double step_voxels) {
  for (int k = 0; k <= 3; ++k)
    if (4.0 * step_voxels == static_cast<double>(1 << k)) return k;
  return -1;
}

std::string Raycaster::variant_source(const RenderFeatures &features, bool shown, bool skip, bool gradient_volume,
                                      int squarings, int cell_voxels, bool all_passes, bool value_in_gradient,
                                      bool bricked) {
  // Each effect is a stage file of its own; the variant is their concatenation,
  // so the hot loop holds no branch on a feature the scene does not use.
  std::string src = "#version 430 core\n";
  if (squarings >= 0) src += "#define PASS_SQUARINGS " + std::to_string(squarings) + "\n";
  if (features.shading && gradient_volume && value_in_gradient) src += "#define VALUE_IN_GRADIENT 1\n";
  src += stage("common.glsl");
  if (bricked) src += stage("brick_sample.glsl");
  src += stage(features.clip ? "ray_bounds_clip.glsl" : "ray_bounds_box.glsl");
  src += stage(features.jitter ? "ray_offset_jitter.glsl" : "ray_offset_none.glsl");
  if (skip) src += "const float kCellVoxels = " + std::to_string(cell_voxels) + ".0;\n";
  src += stage(skip ? "skip_cells.glsl" : "skip_none.glsl");
  src += stage("classify.glsl");
  if (features.shading) {
    src += stage(gradient_volume ? "gradient_volume.glsl" : "gradient_differences.glsl");
    src += stage("shade_phong.glsl");
  } else {
    src += stage("shade_none.glsl");
  }
  src += stage(bricked ? "brick_output.glsl"
               : shown ? "output_displayed.glsl"
                       : (all_passes ? "output_image.glsl" : "output_passes.glsl"));
  src += stage("ray_sample.glsl");
  // One march (raycast_core or, over every pass of its pixels, raycast_all_passes)
  // over one scope: the whole volume in one texture, or one brick's share.
  src += stage(bricked ? "ray_scope_brick.glsl" : "ray_scope_volume.glsl");
  src += stage(all_passes ? "raycast_all_passes.glsl" : "raycast_core.glsl");
  if (bricked) {
    // The stages' reads of the volume and the gradient volume go to the
    // brick's texture (brick_sample.glsl).
    for (const std::string from : {"texture(u_volume, ", "texture(u_gradient, "}) {
      const std::string to = "brick_" + from;
      for (size_t at = src.find(from); at != std::string::npos; at = src.find(from, at + to.size()))
        if (at == 0 || src[at - 1] != '_') src.replace(at, from.size(), to);
    }
  }
  return src;
}

Raycaster::Raycaster() {
  for (int list = 0; list < 2; ++list)
    for (int samples = 0; samples < 2; ++samples)
      resolve_programs_[list][samples] = build_compute_program(
          std::string("#version 430 core\n") + (list ? "#define RESOLVE_BLOCK_LIST 1\n" : "") +
              (samples ? "#define RESOLVE_SAMPLES_ONLY 1\n" : "") + stage("resolve.comp.glsl"),
          std::string("resolve") + (list ? " (block list)" : "") + (samples ? " (samples only)" : ""));
  for (int i = 0; i < 64; ++i) rank_[level_pixel_order()[i]] = i;
  resolve_pixels_program_ =
      build_compute_program(std::string("#version 430 core\n") + stage("resolve_pixels.comp.glsl"), "resolve pixels");
  list_buf_ = make_buffer();
  list_out_buf_ = make_buffer();
  task_buf_ = make_buffer();
  counter_buf_ = make_buffer();
  glNamedBufferData(counter_buf_.get(), 2 * sizeof(GLuint), nullptr, GL_DYNAMIC_READ);
  level_buf_ = make_buffer();
  out_buf_ = make_buffer();
  shown_buf_ = make_buffer();
  pending_buf_ = make_buffer();

  // Reconstruction table: per level 0..4 the sample pixels, then R_l.
  std::vector<float> table;
  const auto &order = level_pixel_order();
  for (int l = 0; l < 5; ++l) {
    recon_offsets_[l] = static_cast<int>(table.size());
    const int n = level_sample_count(l);
    for (int i = 0; i < n; ++i) table.push_back(static_cast<float>(order[i]));
    const std::vector<float> r = reconstruction_matrix(l);
    table.insert(table.end(), r.begin(), r.end());
  }
  recon_buf_ = make_buffer();
  glNamedBufferStorage(recon_buf_.get(), static_cast<GLsizeiptr>(table.size() * sizeof(float)), table.data(), 0);
  check_gl("Raycaster()");
}

void Raycaster::set_volume(const Volume &v) {
  if (set_bricked_volume(v)) return;
  check_volume_texture(v);
  const glm::ivec3 dims(v.nx, v.ny, v.nz);
  bool half = half_volume_;
  for (size_t i = 0; half && i < v.data.size(); ++i)
    half = glm::unpackHalf1x16(glm::packHalf1x16(v.data[i])) == v.data[i];
  if (!volume_tex_ || dims != dims_ || half != half_in_use_) {
    volume_tex_ = make_texture(GL_TEXTURE_3D);
    half_in_use_ = half;
    glTextureStorage3D(volume_tex_.get(), 1, half ? GL_R16F : GL_R32F, v.nx, v.ny, v.nz);
    glTextureParameteri(volume_tex_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(volume_tex_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      glTextureParameteri(volume_tex_.get(), w, GL_CLAMP_TO_EDGE);
    dims_ = dims;
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage3D(volume_tex_.get(), 0, 0, 0, 0, v.nx, v.ny, v.nz, GL_RED, GL_FLOAT, v.data.data());
  shared_tex_.reset();
  set_geometry(v);
  check_gl("set_volume");
}

void Raycaster::set_volume(const std::shared_ptr<const Volume> &volume) {
  if (volume && set_bricked_volume(*volume, volume)) return;
  half_in_use_ = false;
  shared_tex_ = VolumeTextureCache::get(volume);  // throws GlError as set_volume(const Volume &)
  volume_tex_.reset();                            // a private texture of an earlier volume
  dims_ = shared_tex_->dims();
  set_geometry(*volume);
  check_gl("set_volume (shared)");
}

void Raycaster::set_geometry(const Volume &v) {
  // The volume's derived data: its min/max grid now, its gradients at the
  // first shaded cast.
  skip_.set_volume(v, cell_voxels_ ? cell_voxels_ : skip_cell_voxels_for(glm::ivec3(v.nx, v.ny, v.nz)));
  // The RGBA16F gradient volume carries the values too where they are half
  // floats exactly (NaN stays NaN in both formats).
  values_half_exact_ = std::all_of(v.data.begin(), v.data.end(), [](float s) {
    return std::isnan(s) || glm::unpackHalf1x16(glm::packHalf1x16(s)) == s;
  });
  gradient_.reset();
  gradient_failed_ = false;
  const glm::ivec3 dims(v.nx, v.ny, v.nz);
  // World box: physical extent (dims x spacing) scaled so the largest side is 1.
  const glm::vec3 extent = glm::vec3(dims) * glm::max(v.spacing, glm::vec3(1e-12f));
  const float largest = std::max(extent.x, std::max(extent.y, extent.z));
  box_half_ = 0.5f * extent / largest;
  const glm::vec3 voxel = 2.0f * box_half_ / glm::vec3(dims);
  voxel_world_ = std::min(voxel.x, std::min(voxel.y, voxel.z));
}

void Raycaster::set_transfer_function(const TransferFunction &tf) {
  if (!tf_tex_) {
    tf_tex_ = make_texture(GL_TEXTURE_1D);
    glTextureStorage1D(tf_tex_.get(), 1, GL_RGBA32F, 256);
    glTextureParameteri(tf_tex_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(tf_tex_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(tf_tex_.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  }
  glTextureSubImage1D(tf_tex_.get(), 0, 0, 256, GL_RGBA, GL_FLOAT, tf.table.data());
  skip_.set_transfer_function(tf);
  check_gl("set_transfer_function");
}

void Raycaster::resize(int width, int height) {
  if (width == width_ && height == height_ && accum_buf_) return;
  if (width < 1 || height < 1 || width > 0x7fff || height > 0x7fff)
    throw GlError("image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range (1..32767)");
  width_ = width;
  height_ = height;
  bx_ = (width + 7) / 8;
  by_ = (height + 7) / 8;
  image_current_ = false;
  accum_buf_ = make_buffer();
  glNamedBufferData(accum_buf_.get(), static_cast<GLsizeiptr>(bx_) * by_ * kRayPasses * 64 * 4 * sizeof(float), nullptr,
                    GL_DYNAMIC_COPY);
  const float zero = 0.0f;
  glClearNamedBufferData(accum_buf_.get(), GL_R32F, GL_RED, GL_FLOAT, &zero);
  glNamedBufferData(level_buf_.get(), static_cast<GLsizeiptr>(bx_) * by_ * sizeof(GLuint), nullptr, GL_DYNAMIC_DRAW);
  glNamedBufferData(out_buf_.get(), static_cast<GLsizeiptr>(width) * height * 4, nullptr, GL_DYNAMIC_READ);
  glNamedBufferData(pending_buf_.get(), static_cast<GLsizeiptr>(bx_) * by_ * 64 * sizeof(GLuint), nullptr,
                    GL_DYNAMIC_COPY);
  const GLuint none = 0;
  glClearNamedBufferData(pending_buf_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &none);
  check_gl("resize");
}

GLuint Raycaster::program_for(const RenderFeatures &features, bool shown, bool skip, bool gradient_volume,
                              int squarings, bool all_passes, bool value_in_gradient, bool bricked) {
  const int cells = skip_.cell_voxels();
  const int key = feature_key(features, shown, skip, gradient_volume, squarings, cells, all_passes,
                              features.shading && gradient_volume && value_in_gradient, bricked);
  auto it = programs_.find(key);
  if (it == programs_.end()) {
    std::string src = variant_source(features, shown, skip, gradient_volume, squarings, cells, all_passes,
                                     value_in_gradient, bricked);
    if (cast_group_ != 64) src.insert(src.find('\n') + 1, "#define CAST_GROUP " + std::to_string(cast_group_) + "\n");
    if (variant_edit_) src = variant_edit_(src);
    it = programs_.emplace(key, build_compute_program(src, "raycast variant " + std::to_string(key))).first;
  }
  return it->second.get();
}

void Raycaster::set_gradient_budget(size_t bytes) {
  gradient_budget_ = bytes;
  if (!gradient_volume_fits(dims_, bytes)) {
    gradient_.reset();
    bricks_.reset_gradients();
  }
  gradient_failed_ = false;
}

// Shaded scenes of a volume whose gradients fit the budget read the gradient
// volume, made here on first use.
bool Raycaster::use_gradient_volume(const Scene &scene) {
  if (!scene.features.shading || gradient_failed_ || !gradient_volume_fits(dims_, gradient_budget_)) return false;
  if (bricks_ && !bricks_.has_gradients()) {
    try {
      bricks_.compute_gradients(gradient_float32_);
    } catch (const GlError &) {
      gradient_failed_ = true;
      return false;
    }
  }
  if (!bricks_ && !gradient_) {
    try {
      gradient_.compute(volume_texture(), dims_, gradient_float32_);
    } catch (const GlError &) {
      gradient_failed_ = true;  // out of memory for it: differences on the fly
      return false;
    }
  }
  return true;
}

// Whether the pixel tasks name every pixel of the padded image once.
bool Raycaster::covers_every_pixel(const std::vector<uint32_t> &pixels) {
  const size_t w = static_cast<size_t>(bx_) * 8, n = w * static_cast<size_t>(by_) * 8;
  if (pixels.size() != n) return false;
  covered_.assign(n, 0);
  for (uint32_t t : pixels) {
    const size_t x = t & 0x7fffu, y = (t >> 15) & 0x7fffu;
    if (x >= w || y * w + x >= n || covered_[y * w + x]) return false;
    covered_[y * w + x] = 1;
  }
  return true;
}

bool Raycaster::is_all_passes(const std::vector<uint32_t> &tasks) {
  if (tasks.empty() || tasks.size() % kRayPasses != 0) return false;
  for (size_t i = 0; i < tasks.size(); i += kRayPasses) {
    if (tasks[i] >> 30 != 0) return false;
    for (uint32_t p = 1; p < kRayPasses; ++p)
      if (tasks[i + p] != (tasks[i] | p << 30)) return false;
  }
  return true;
}

CastStats Raycaster::cast(const std::vector<uint32_t> &tasks, const Scene &scene) {
  return run_cast(tasks, scene, nullptr, false);
}

CastStats Raycaster::cast_pixels(const std::vector<uint32_t> &pixels, const Scene &scene) {
  if (merge_passes_) return run_cast(pixels, scene, nullptr, true);
  std::vector<uint32_t> tasks;  // one invocation per pass (tests compare the two)
  tasks.reserve(pixels.size() * kRayPasses);
  for (uint32_t t : pixels)
    for (uint32_t p = 0; p < kRayPasses; ++p) tasks.push_back((t & 0x3fffffffu) | p << 30);
  return run_cast(tasks, scene, nullptr, false);
}

CastStats Raycaster::cast_shown(const std::vector<uint32_t> &tasks, const Scene &scene,
                                const std::vector<int8_t> &levels, std::vector<uint32_t> &shown) {
  if (tasks.empty()) return CastStats{};
  const size_t first = shown.size();
  shown.resize(first + tasks.size());
  upload_levels(levels);
  // Grown, not reallocated per cast (a new buffer store per iteration costs
  // more than the copy on llvmpipe).
  if (tasks.size() > shown_capacity_) {
    shown_capacity_ = std::max(tasks.size(), 2 * shown_capacity_);
    glNamedBufferData(shown_buf_.get(), static_cast<GLsizeiptr>(shown_capacity_ * sizeof(GLuint)), nullptr,
                      GL_DYNAMIC_READ);
  }
  return run_cast(tasks, scene, shown.data() + first, false);
}

CastStats Raycaster::run_cast(const std::vector<uint32_t> &tasks, const Scene &scene, uint32_t *shown, bool pixels) {
  CastStats stats;
  stats.rays = pixels ? tasks.size() * kRayPasses : tasks.size();
  if (tasks.empty()) return stats;
  if ((!volume_texture() && !bricks_) || !tf_tex_ || !accum_buf_) throw GlError("raycaster used before setup");
  const auto start = std::chrono::steady_clock::now();
  const bool skip = skipping_ && skip_.update(scene.window_low, scene.window_high);
  const bool gradient_volume = use_gradient_volume(scene);
  const bool value_in_gradient = gradient_volume && value_in_gradient_ &&
                                 (values_half_exact_ || (bricks_ ? bricks_.gradients_float32() : gradient_.float32()));
  value_in_gradient_used_ = value_in_gradient;
  // A list of whole pixels (a full render) runs one invocation per pixel:
  // the same samples and sums per pass (raycast_all_passes.glsl).
  const bool all_passes = pixels || (merge_passes_ && !shown && is_all_passes(tasks));
  const std::vector<uint32_t> *dispatched = &tasks;
  if (pixels) {
    ++all_pass_casts_;
  } else if (all_passes) {
    pixel_tasks_.resize(tasks.size() / kRayPasses);
    for (size_t i = 0; i < pixel_tasks_.size(); ++i) pixel_tasks_[i] = tasks[i * kRayPasses];
    dispatched = &pixel_tasks_;
    ++all_pass_casts_;
  }
  const bool bricked = bool(bricks_);  // its march stores passes only; the shown values after it
  // An all-passes cast of one texture writes its pixels' level-7 values into
  // the image too (output_image.glsl); when it casts every pixel, resolve()
  // only reads back.  A bricked march leaves the image to the resolve.
  image_current_ = !bricked && all_passes && covers_every_pixel(*dispatched);
  image_background_ = scene.background;
  const GLuint prog = program_for(scene.features, shown != nullptr && !bricked, skip, gradient_volume,
                                  squaring_ ? pass_squarings(std::max(scene.step_voxels, 1e-3)) : -1, all_passes,
                                  value_in_gradient, bricked);
  glUseProgram(prog);
  if (all_passes) {
    glUniform3fv(glGetUniformLocation(prog, "u_background"), 1, &scene.background.x);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, out_buf_.get());
  }
  if (shown) {
    glUniform3fv(glGetUniformLocation(prog, "u_background"), 1, &scene.background.x);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, level_buf_.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, pending_buf_.get());
  }
  const CameraFrame cam = camera_frame(scene.camera, width_, height_);
  const float h = static_cast<float>(std::max(scene.step_voxels, 1e-3)) * voxel_world_;
  const float span = scene.window_high - scene.window_low;
  glUniform3fv(glGetUniformLocation(prog, "u_eye"), 1, &cam.eye.x);
  glUniformMatrix3fv(glGetUniformLocation(prog, "u_cam_rot"), 1, GL_FALSE, &cam.rotation[0][0]);
  glUniform2fv(glGetUniformLocation(prog, "u_tan_half_fov"), 1, &cam.tan_half_fov.x);
  glUniform2f(glGetUniformLocation(prog, "u_image_size"), static_cast<float>(width_), static_cast<float>(height_));
  glUniform3fv(glGetUniformLocation(prog, "u_box_half"), 1, &box_half_.x);
  glUniform1f(glGetUniformLocation(prog, "u_step"), h);
  glUniform1f(glGetUniformLocation(prog, "u_pass_voxels"), 4.0f * h / voxel_world_);
  glUniform2f(glGetUniformLocation(prog, "u_window"), scene.window_low, span > 0.0f ? 1.0f / span : 1e30f);
  glUniform1f(glGetUniformLocation(prog, "u_termination"), scene.termination);
  if (scene.features.shading && !gradient_volume) {
    const glm::vec3 voxel = 1.0f / glm::vec3(dims_);
    glUniform3fv(glGetUniformLocation(prog, "u_voxel"), 1, &voxel.x);
  }
  if (gradient_volume) glBindTextureUnit(3, gradient_.texture());
  if (skip) {
    const glm::vec3 voxels(dims_);
    const glm::ivec3 cells = skip_.cells();
    glUniform3fv(glGetUniformLocation(prog, "u_voxels"), 1, &voxels.x);
    glUniform3i(glGetUniformLocation(prog, "u_cells"), cells.x, cells.y, cells.z);
    // The occupied cells' box in voxel coordinates; where it holds a face's
    // cells, past that face (those cells hold the samples beyond the outer
    // voxel centres); none occupied: a box outside the volume.
    const CellBox &box = skip_.occupied_box();
    const float b = static_cast<float>(skip_.cell_voxels());
    glm::vec3 lo(-4.0f), hi(-4.0f);
    if (!box.empty()) {
      lo = glm::vec3(box.lo) * b;
      hi = glm::vec3(box.hi) * b;
      for (int a = 0; a < 3; ++a) {
        if (box.lo[a] == 0) lo[a] = -1.0f;
        if (box.hi[a] == cells[a]) hi[a] = voxels[a] + 1.0f;
      }
    }
    glUniform3fv(glGetUniformLocation(prog, "u_occupied_lo"), 1, &lo.x);
    glUniform3fv(glGetUniformLocation(prog, "u_occupied_hi"), 1, &hi.x);
    glBindTextureUnit(2, skip_.texture());
  }
  if (scene.features.clip) {
    glUniform3fv(glGetUniformLocation(prog, "u_clip_lo"), 1, &scene.clip_lo.x);
    glUniform3fv(glGetUniformLocation(prog, "u_clip_hi"), 1, &scene.clip_hi.x);
  }
  glBindTextureUnit(0, volume_texture());
  glBindTextureUnit(1, tf_tex_.get());
  glUniform1i(glGetUniformLocation(prog, "u_blocks_x"), bx_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, accum_buf_.get());
  glNamedBufferData(task_buf_.get(), static_cast<GLsizeiptr>(dispatched->size() * sizeof(uint32_t)), dispatched->data(),
                    GL_STREAM_DRAW);
  const GLuint zero[2] = {0, 0};
  glNamedBufferSubData(counter_buf_.get(), 0, sizeof zero, zero);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, task_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, counter_buf_.get());

  // Dispatches within GL's guaranteed 65535 workgroups (65472 = 1023 x 64, so
  // each range's offset stays a multiple of 256 bytes), without a wait between
  // them: on llvmpipe each wait hands the CPU back to the scheduler, which on a
  // loaded machine costs more than the tail of a dispatch.  The sample count
  // is read once, after the last dispatch (of the last brick).
  const auto dispatch = [&](GLuint p, const std::vector<uint32_t> &list) {  // list: what task_buf_ holds
    // The bricked cast's emit program keeps common.glsl's 64 invocations.
    const size_t group = p == prog ? static_cast<size_t>(cast_group_) : 64;
    const size_t chunk = static_cast<size_t>(65472) * group;
    for (size_t first = 0; first < list.size(); first += chunk) {
      const size_t count = std::min(chunk, list.size() - first);
      glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 0, task_buf_.get(), static_cast<GLintptr>(first * sizeof(uint32_t)),
                        static_cast<GLsizeiptr>(count * sizeof(uint32_t)));
      if (shown)
        glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 4, shown_buf_.get(), static_cast<GLintptr>(first * sizeof(GLuint)),
                          static_cast<GLsizeiptr>(count * sizeof(GLuint)));
      glUniform1ui(glGetUniformLocation(p, "u_task_count"), static_cast<GLuint>(count));
      glDispatchCompute(static_cast<GLuint>((count + group - 1) / group), 1, 1);
    }
  };
  if (bricked)
    march_bricks(prog, scene, gradient_volume, shown != nullptr, *dispatched, dispatch);
  else
    dispatch(prog, *dispatched);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  GLuint n[2] = {0, 0};
  glGetNamedBufferSubData(counter_buf_.get(), 0, sizeof n, n);
  stats.samples = static_cast<uint64_t>(n[1]) << 32 | n[0];
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  if (shown)  // after the buffer-update barrier above
    glGetNamedBufferSubData(shown_buf_.get(), 0, static_cast<GLsizeiptr>(tasks.size() * sizeof(GLuint)), shown);
  glFinish();
  check_gl("cast");
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

// Uploads the level map and binds what both resolve programs read.
void Raycaster::upload_levels(const std::vector<int8_t> &levels) {
  if (!accum_buf_) throw GlError("raycaster used before resize");
  if (levels.size() != static_cast<size_t>(bx_) * by_) throw GlError("level map size mismatch");
  level_upload_.resize(levels.size());
  for (size_t i = 0; i < levels.size(); ++i) level_upload_[i] = levels[i] < 0 ? 255u : static_cast<GLuint>(levels[i]);
  glNamedBufferSubData(level_buf_.get(), 0, static_cast<GLsizeiptr>(level_upload_.size() * sizeof(GLuint)),
                       level_upload_.data());
}

void Raycaster::bind_resolve(GLuint prog, const std::vector<int8_t> &levels, const Scene &scene) {
  upload_levels(levels);
  glUseProgram(prog);
  glUniform2i(glGetUniformLocation(prog, "u_blocks"), bx_, by_);
  glUniform2i(glGetUniformLocation(prog, "u_size"), width_, height_);
  glUniform3fv(glGetUniformLocation(prog, "u_background"), 1, &scene.background.x);
  glUniform1iv(glGetUniformLocation(prog, "u_recon_offset"), 5, recon_offsets_);
  if (samples_only_) glUniform1iv(glGetUniformLocation(prog, "u_rank"), 64, rank_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, accum_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, level_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, recon_buf_.get());
}

void Raycaster::resolve(const std::vector<int8_t> &levels, const Scene &scene, uint8_t *rgba) {
  // Every block at level 5..7 (a finished frame): the two variants compute the
  // same means, and the samples-only one has no barrier and no shared-memory
  // staging, which cost on llvmpipe (a workgroup with a barrier runs as
  // coroutines).
  const bool passes_only =
      !levels.empty() && std::all_of(levels.begin(), levels.end(), [](int8_t l) { return l >= 5 && l <= 7; });
  // The last cast cast every pixel's four passes and wrote the image as this
  // dispatch would (output_image.glsl): every block at level 7 is that image.
  const bool image_ready = image_current_ && image_background_ == scene.background &&
                           levels.size() == static_cast<size_t>(bx_) * by_ &&
                           std::all_of(levels.begin(), levels.end(), [](int8_t l) { return l == 7; });
  if (!image_ready) {
    const GLuint prog = resolve_programs_[0][samples_only_ || passes_only].get();
    bind_resolve(prog, levels, scene);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, out_buf_.get());
    glDispatchCompute(static_cast<GLuint>(bx_), static_cast<GLuint>(by_), 1);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(out_buf_.get(), 0, static_cast<GLsizeiptr>(width_) * height_ * 4, rgba);
  check_gl("resolve");
}

void Raycaster::resolve_blocks(const std::vector<int8_t> &levels, const std::vector<uint32_t> &blocks,
                               const Scene &scene, uint8_t *rgba) {
  if (blocks.empty()) return;
  const size_t n = blocks.size();
  for (uint32_t b : blocks)
    if (b >= static_cast<uint32_t>(bx_ * by_)) throw GlError("resolve_blocks: block index out of range");
  const GLuint prog = resolve_programs_[1][samples_only_].get();
  bind_resolve(prog, levels, scene);
  glNamedBufferData(list_buf_.get(), static_cast<GLsizeiptr>(n * sizeof(uint32_t)), blocks.data(), GL_STREAM_DRAW);
  glNamedBufferData(list_out_buf_.get(), static_cast<GLsizeiptr>(n * 64 * sizeof(uint32_t)), nullptr, GL_STREAM_READ);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, list_out_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, list_buf_.get());
  // Workgroup counts stay within GL's guaranteed 65535 per dispatch; the output
  // index restarts per dispatch, so each chunk has its own output range.
  constexpr size_t kChunk = 65535;
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t count = std::min(kChunk, n - first);
    glUniform1ui(glGetUniformLocation(prog, "u_list_offset"), static_cast<GLuint>(first));
    glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 4, list_out_buf_.get(),
                      static_cast<GLintptr>(first * 64 * sizeof(uint32_t)),
                      static_cast<GLsizeiptr>(count * 64 * sizeof(uint32_t)));
    glDispatchCompute(static_cast<GLuint>(count), 1, 1);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  list_pixels_.resize(n * 64);
  glGetNamedBufferSubData(list_out_buf_.get(), 0, static_cast<GLsizeiptr>(n * 64 * sizeof(uint32_t)),
                          list_pixels_.data());
  check_gl("resolve_blocks");
  // Scatter the blocks' rows into the image, clipped at its right and bottom edge.
  for (size_t i = 0; i < n; ++i) {
    const int bx = static_cast<int>(blocks[i]) % bx_, by = static_cast<int>(blocks[i]) / bx_;
    const int w = std::min(8, width_ - bx * 8), h = std::min(8, height_ - by * 8);
    for (int y = 0; y < h; ++y)
      std::memcpy(rgba + (static_cast<size_t>(by * 8 + y) * width_ + bx * 8) * 4, &list_pixels_[i * 64 + y * 8],
                  static_cast<size_t>(w) * 4);
  }
}

void Raycaster::resolve_pixels(const std::vector<int8_t> &levels, const std::vector<uint32_t> &pixels,
                               const Scene &scene, uint8_t *rgba) {
  if (pixels.empty()) return;
  upload_levels(levels);
  const size_t n = pixels.size();
  const GLuint prog = resolve_pixels_program_.get();
  glUseProgram(prog);
  glUniform2i(glGetUniformLocation(prog, "u_blocks"), bx_, by_);
  glUniform3fv(glGetUniformLocation(prog, "u_background"), 1, &scene.background.x);
  glUniform1ui(glGetUniformLocation(prog, "u_count"), static_cast<GLuint>(n));
  glNamedBufferData(list_buf_.get(), static_cast<GLsizeiptr>(n * sizeof(uint32_t)), pixels.data(), GL_STREAM_DRAW);
  glNamedBufferData(list_out_buf_.get(), static_cast<GLsizeiptr>(n * sizeof(uint32_t)), nullptr, GL_STREAM_READ);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, level_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, list_out_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, list_buf_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, accum_buf_.get());
  // One pixel per invocation, in dispatches of at most 65535 workgroups.
  constexpr size_t kChunk = 65535 * 64;
  for (size_t first = 0; first < n; first += kChunk) {
    glUniform1ui(glGetUniformLocation(prog, "u_first"), static_cast<GLuint>(first));
    glDispatchCompute(static_cast<GLuint>((std::min(kChunk, n - first) + 63) / 64), 1, 1);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  list_pixels_.resize(n);
  glGetNamedBufferSubData(list_out_buf_.get(), 0, static_cast<GLsizeiptr>(n * sizeof(uint32_t)), list_pixels_.data());
  check_gl("resolve_pixels");
  for (size_t i = 0; i < n; ++i) {
    const uint32_t x = pixels[i] & 0x7fffu, y = (pixels[i] >> 15) & 0x7fffu;
    if (x < static_cast<uint32_t>(width_) && y < static_cast<uint32_t>(height_))
      std::memcpy(rgba + (static_cast<size_t>(y) * width_ + x) * 4, &list_pixels_[i], 4);
  }
}

}  // namespace balance
