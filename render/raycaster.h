// SPDX-License-Identifier: LGPL-2.1-or-later
// The GPU half of volraysrc: casts ray-pass tasks into per-pass accumulation
// layers and resolves the block levels into an RGBA8 image.  Plain C++ over
// OpenGL 4.3 compute shaders; every method needs the owning EGL context current.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/brick_volume.h"
#include "render/gl_objects.h"
#include "render/gradient_volume.h"
#include "render/scene.h"
#include "render/skip_map.h"
#include "render/volume_texture_cache.h"

namespace balance {

struct Volume;
struct TransferFunction;

struct CastStats {
  uint64_t rays = 0;
  uint64_t samples = 0;
  double seconds = 0.0;  // wall time of the dispatch, GPU finished
};

// The texture bytes a raycaster holds for its volume (render-bench scale).
struct RaycasterMemory {
  size_t volume_bytes = 0;    // the volume texture, or its bricks with their overlap
  size_t gradient_bytes = 0;  // the gradient volume (or its bricks), 0 while none is made
  size_t skip_bytes = 0;      // the skip map's distance texture
};

class Raycaster {
 public:
  Raycaster();  // context must be current
  ~Raycaster() = default;
  Raycaster(const Raycaster &) = delete;
  Raycaster &operator=(const Raycaster &) = delete;

  // Uploads the volume as a 32-bit float 3D texture (trilinear, clamped) of
  // this raycaster's own.
  void set_volume(const Volume &volume);
  // The same texture shared with every other raycaster of the share group
  // that shows this Volume (render/volume_texture_cache.h): uploaded only by
  // the first.
  void set_volume(const std::shared_ptr<const Volume> &volume);
  // The opacity correction by squaring where the pass step is a power of two
  // voxels (on by default); off: always pow (for measurements).
  void set_power_by_squaring(bool on) { squaring_ = on; }
  // For measurements: set_volume(const Volume &) stores the volume as R16F
  // when every voxel is a half float exactly (8-bit data, small integers),
  // else R32F as always.  Takes effect at the next set_volume.
  void set_half_float_volume(bool on) { half_volume_ = on; }
  bool half_float_volume() const { return half_in_use_; }
  // Bricking (render/bricks.h): a volume whose one texture would have more
  // than `max_edge` texels along an axis (0, the default:
  // GL_MAX_3D_TEXTURE_SIZE) or more than `max_bytes` bytes (0, the default:
  // brick_byte_cap(), BALANCE_BRICK_BYTES or 1 GiB) is held as bricks, each a
  // texture of this raycaster's own, and rendered brick by brick: the image is
  // the one-texture render's up to float rounding.  A volume no layout holds
  // is a GlError at set_volume.  Takes effect at the next set_volume.
  void set_brick_limits(int max_edge, size_t max_bytes) {
    brick_max_edge_ = max_edge;
    brick_max_bytes_ = max_bytes;
  }
  // The layout set_volume would use for a dims volume (context current).
  BrickLayout brick_layout_for(glm::ivec3 dims) const;
  // Bricks of the volume in use (1: one texture, 0: none).
  size_t bricks() const { return bricks_ ? bricks_.layout().count() : (volume_texture() ? 1 : 0); }
  RaycasterMemory memory() const;
  // The GL name of the volume texture in use (0: none, or bricks), for tests.
  GLuint volume_texture() const { return shared_tex_ ? shared_tex_->name() : volume_tex_.get(); }
  void set_transfer_function(const TransferFunction &tf);
  // Allocates the accumulation layers for a width x height image (padded to 8).
  void resize(int width, int height);

  // Casts the ray passes in `tasks` (render/progressive.h encoding).
  CastStats cast(const std::vector<uint32_t> &tasks, const Scene &scene);
  // Casts all four passes of each listed pixel (tasks of pass 0), one
  // invocation per pixel: what cast() does with a list of whole pixels
  // (is_all_passes), without the list four times as long.
  CastStats cast_pixels(const std::vector<uint32_t> &pixels, const Scene &scene);
  // The same, for a samples-only consumer (set_samples_only): also appends per
  // task to `shown` the packed RGBA8 value its pixel now shows at the block's
  // level in `levels` (the levels after this cast; each block one level above
  // its level before), exactly what resolve_pixels() would write, or 0 where
  // the task leaves that to its partner pass (output_displayed.glsl).  No
  // resolve dispatch is needed after it: at 256x150 the resolve was the largest
  // part of an iteration outside rendering (docs/results/iteration-cost.md).
  CastStats cast_shown(const std::vector<uint32_t> &tasks, const Scene &scene, const std::vector<int8_t> &levels,
                       std::vector<uint32_t> &shown);
  // Writes the width * height RGBA8 image for the given block levels (-1 = none).
  void resolve(const std::vector<int8_t> &levels, const Scene &scene, uint8_t *rgba);
  // Writes only the listed blocks' pixels into `rgba` (the same image layout),
  // reading back 256 bytes per block instead of the whole image.
  void resolve_blocks(const std::vector<int8_t> &levels, const std::vector<uint32_t> &blocks, const Scene &scene,
                      uint8_t *rgba);

  // Writes the listed pixels (packed x | y << 15) into `rgba`, each the value
  // render/shaders/resolve_pixels.comp.glsl gives it: a sample for blocks at
  // levels 0..5, the mean of the passes at 6 and 7 (samples-only consumers).
  void resolve_pixels(const std::vector<int8_t> &levels, const std::vector<uint32_t> &pixels, const Scene &scene,
                      uint8_t *rgba);

  // Blocks at levels 0..4 resolve to their samples only, the other pixels to
  // the background (for a consumer that reads only the samples: the codec).
  void set_samples_only(bool on) { samples_only_ = on; }
  bool samples_only() const { return samples_only_; }

  // Empty-space skipping (render/empty_space.h, on by default): rays leap over
  // macro cells where the transfer function and window give every sample
  // opacity 0.  The image is the same either way; off, every sample is taken.
  void set_skipping(bool on) { skipping_ = on; }
  bool skipping() const { return skipping_; }
  const SkipMap &skip_map() const { return skip_; }
  // The macro cell edge in voxels (for measurements, 4..32; 0, the default:
  // skip_cell_voxels_for the volume), taking effect at the next set_volume.
  void set_skip_cell_voxels(int voxels) {
    cell_voxels_ = voxels <= 0 ? 0 : (voxels < 4 ? 4 : (voxels > 32 ? 32 : voxels));
  }

  // Shaded samples read a precomputed gradient volume when the volume's
  // gradients fit `bytes` (render/gradient_volume.h; default
  // kDefaultGradientBudget), else difference six voxels on the fly.  0: always
  // on the fly.  Takes effect at the next cast.
  void set_gradient_budget(size_t bytes);
  size_t gradient_budget() const { return gradient_budget_; }
  // Whether a gradient volume exists now (made at the first shaded cast).
  bool has_gradient_volume() const { return bool(gradient_) || bricks_.has_gradients(); }
  // The gradient volume in RGBA32F instead of RGBA16F (for measurements:
  // twice the memory, no half-float rounding); takes effect at its next making.
  void set_gradient_float32(bool on) { gradient_float32_ = on; }

  // The GLSL source of the variant for `features` (for tests and docs); with
  // `shown`, the variant of cast_shown().
  static std::string variant_source(const RenderFeatures &features, bool shown = false);
  // The same with empty-space skipping and, for shading, the gradient volume
  // instead of differences on the fly; `squarings` >= 0: the pass step is
  // 2^squarings voxels, the opacity correction a power by squaring;
  // `all_passes`: one invocation casts the four passes of its pixel and writes
  // its level-7 value into the image (not with `shown`; for task
  // lists holding every pass of each pixel, passes 0..3 in a row).
  static std::string variant_source(const RenderFeatures &features, bool shown, bool skip, bool gradient_volume,
                                    int squarings = -1, int cell_voxels = kSkipCellVoxels, bool all_passes = false,
                                    bool value_in_gradient = false, bool bricked = false);
  // Whether `tasks` is, pixel after pixel, the four passes 0..3 of each pixel
  // (then cast() runs one invocation per pixel); casts of such lists count as
  // `all_pass_casts()`.
  static bool is_all_passes(const std::vector<uint32_t> &tasks);
  uint64_t all_pass_casts() const { return all_pass_casts_; }
  // Whether the last cast cast every pass of every pixel and so wrote the
  // level-7 image itself: resolve() of all blocks at level 7 then only reads
  // it back (output_image.glsl).
  bool cast_wrote_image() const { return image_current_; }
  // Off: every cast runs one invocation per ray pass (tests compare the two).
  void set_merge_passes(bool on) { merge_passes_ = on; }
  // Shaded casts with the gradient volume read the sample's value from it too
  // (one read per sample) where its format holds every voxel value exactly:
  // RGBA16F for values that are half floats (8-bit and small integer data),
  // RGBA32F always.  Off: the value from the volume texture (tests compare).
  void set_value_in_gradient(bool on) { value_in_gradient_ = on; }
  bool value_in_gradient_used() const { return value_in_gradient_used_; }
  // 0..3 when 4 x step_voxels is 1, 2, 4 or 8 (the opacity correction's
  // exponent), else -1.
  static int pass_squarings(double step_voxels);
  size_t compiled_variants() const { return programs_.size(); }
  // For measurements of alternatives in the hot loop (render-sample-cost): an
  // edit applied to each raycasting variant's source before it is compiled;
  // the compiled variants are dropped.  Empty: none.
  // For measurements: invocations per workgroup of the raycasting dispatches
  // (default 64; a power of two, 8..1024); the compiled variants are dropped.
  void set_cast_group_size(int n) {
    cast_group_ = n;
    programs_.clear();
  }
  void set_variant_edit(std::function<std::string(const std::string &)> edit) {
    variant_edit_ = std::move(edit);
    programs_.clear();
  }

 private:
  GLuint program_for(const RenderFeatures &features, bool shown, bool skip, bool gradient_volume, int squarings,
                     bool all_passes, bool value_in_gradient, bool bricked = false);
  // Bricked volumes (raycaster_bricks.cpp).
  BrickVolume bricks_;
  int brick_max_edge_ = 0;
  size_t brick_max_bytes_ = 0;
  GlProgram brick_emit_program_;
  // false: one texture holds it.  `shared`: the volume's owner, whose bricks the
  // texture cache shares with other sessions (null: this raycaster's own).
  bool set_bricked_volume(const Volume &volume, const std::shared_ptr<const Volume> &shared = nullptr);
  // Marches the bricks front to back with `prog` (a brick variant, its
  // uniforms set), each over the tasks whose pixels its box covers on screen
  // (all of them for the first, which starts every pass), by `dispatch`
  // (the task list it is given is in task_buf_); for cast_shown then writes
  // the shown values of `tasks` with the emit-only variant.
  void march_bricks(GLuint prog, const Scene &scene, bool gradient_volume, bool shown,
                    const std::vector<uint32_t> &tasks,
                    const std::function<void(GLuint, const std::vector<uint32_t> &)> &dispatch);
  std::vector<uint32_t> brick_tasks_;  // a brick's share of a cast's tasks
  bool merge_passes_ = true;
  bool value_in_gradient_ = true, value_in_gradient_used_ = false;
  bool values_half_exact_ = false;  // every voxel of the volume is a half float exactly
  uint64_t all_pass_casts_ = 0;
  std::vector<uint32_t> pixel_tasks_;  // the pass-0 tasks of an all-passes cast
  // out_buf_ holds the level-7 image of every pixel, from the last cast (one
  // of every pass of every pixel, on this background).
  bool image_current_ = false;
  glm::vec3 image_background_{0.0f};
  std::vector<uint8_t> covered_;  // scratch of covers_every_pixel
  bool covers_every_pixel(const std::vector<uint32_t> &pixels);
  int cell_voxels_ = 0;  // 0: skip_cell_voxels_for the volume
  bool use_gradient_volume(const Scene &scene);
  CastStats run_cast(const std::vector<uint32_t> &tasks, const Scene &scene, uint32_t *shown, bool pixels);

  int width_ = 0, height_ = 0, bx_ = 0, by_ = 0;
  glm::ivec3 dims_{0};
  glm::vec3 box_half_{0.5f};
  float voxel_world_ = 1.0f;  // shortest voxel edge in world units
  void set_geometry(const Volume &volume);
  GlTexture volume_tex_, tf_tex_;
  SkipMap skip_;
  bool skipping_ = true;
  GradientVolume gradient_;
  size_t gradient_budget_ = kDefaultGradientBudget;
  bool gradient_failed_ = false;
  bool squaring_ = true;
  bool gradient_float32_ = false;
  bool half_volume_ = false, half_in_use_ = false;   // the budget allowed it but GL could not make it: on the fly
  std::shared_ptr<const VolumeTexture> shared_tex_;  // when set, instead of volume_tex_
  GlBuffer accum_buf_;                               // the ray passes, block-major (render/shaders/common.glsl)
  GlBuffer task_buf_, counter_buf_, level_buf_, recon_buf_, out_buf_, list_buf_, list_out_buf_;
  GlBuffer shown_buf_;    // cast_shown's per-task values
  GlBuffer pending_buf_;  // cast_shown's per-pixel count of level-7 passes cast (0 between casts)
  size_t shown_capacity_ = 0;
  std::map<int, GlProgram> programs_;
  std::function<std::string(const std::string &)> variant_edit_;
  int cast_group_ = 64;
  GlProgram resolve_programs_[2][2];  // [block list][samples only]
  GlProgram resolve_pixels_program_;
  bool samples_only_ = false;
  int rank_[64] = {};
  std::vector<GLuint> level_upload_;
  std::vector<uint32_t> list_pixels_;
  void upload_levels(const std::vector<int8_t> &levels);  // per block, -1 as 255
  void bind_resolve(GLuint prog, const std::vector<int8_t> &levels, const Scene &scene);
  int recon_offsets_[5] = {0, 0, 0, 0, 0};
};

}  // namespace balance
