// SPDX-License-Identifier: LGPL-2.1-or-later
// ProgressiveRenderer: refinement of one frame request block by block.
//
// A frame starts with every block empty.  The first iteration always brings all
// blocks to level 0 (one ray each), so every frame has a complete, if coarse,
// image.  Later iterations advance chosen blocks by one level each (steered by a
// controller), or the lowest blocks first (uniform refinement by level) when the
// renderer refines on its own within a time budget.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/progressive.h"
#include "render/raycaster.h"

namespace balance {

struct IterationStats {
  uint64_t rays = 0, samples = 0;
  double seconds = 0.0;
  int blocks_advanced = 0;
};

class ProgressiveRenderer {
 public:
  ProgressiveRenderer();  // the GL context must be current for every call
  void set_volume(const Volume &volume) { raycaster_.set_volume(volume); }
  void set_volume(const std::shared_ptr<const Volume> &volume) { raycaster_.set_volume(volume); }  // shared texture
  void set_transfer_function(const TransferFunction &tf) { raycaster_.set_transfer_function(tf); }
  void resize(int width, int height);

  void begin_frame(const Scene &scene);
  // Advances `blocks` (indices, in priority order) one level each, stopping
  // before the ray budget is exceeded (0 = no budget); the first iteration of a
  // frame takes every block to level 0 instead.  A block listed twice
  // advances once.
  IterationStats advance(const std::vector<int> &blocks, uint64_t ray_budget);
  // Advances the lowest-level blocks, in raster order, within the ray budget.
  IterationStats advance_uniform(uint64_t ray_budget);
  // Refines on its own until level 7 or until the next step would overrun
  // `seconds` of render time for this frame (0 = no limit).
  IterationStats refine_within(double seconds);
  // Writes the whole width x height RGBA8 image.
  void resolve(uint8_t *rgba);
  // Updates `rgba`, which must hold this renderer's previous resolve, where
  // blocks changed level since: only those are resolved and read back (all of
  // them after begin_frame or resize; the whole image when most changed).
  void resolve_changed(uint8_t *rgba);
  // Raycaster::set_samples_only; takes effect for the blocks resolved from now
  // on.  Then resolve_changed() updates pixels, not blocks: the new samples of
  // blocks at levels up to 5 (their other pixels show the background), all of
  // a block reaching 6 or 7 (render/shaders/resolve_pixels.comp.glsl).  The
  // casts made in this mode write those values themselves
  // (Raycaster::cast_shown), so resolve_changed() only copies them into the
  // image; where a cast since the last resolve was not (the mode was switched
  // on meanwhile), it resolves the changed pixels in a dispatch of their own.
  void set_samples_only(bool on) { raycaster_.set_samples_only(on); }
  // Blocks whose level changed since the last resolve.
  size_t changed_blocks() const { return changed_.size(); }

  const BlockGrid &grid() const { return grid_; }
  const Scene &scene() const { return scene_; }
  bool frame_started() const { return started_; }
  bool frame_complete() const { return grid_.complete(); }
  // Smoothed measured throughput (ray passes per second); 0 before any cast.
  double rays_per_second() const { return rays_per_second_; }
  const IterationStats &frame_totals() const { return totals_; }
  Raycaster &raycaster() { return raycaster_; }

 private:
  // whole_pixels: `tasks` are pixels, each cast with its four passes.
  IterationStats run(std::vector<uint32_t> &tasks, int blocks, bool whole_pixels = false);

  void mark_all_changed();
  void mark_changed(int block);

  Raycaster raycaster_;
  BlockGrid grid_;
  std::vector<uint8_t> is_changed_;  // per block
  std::vector<uint32_t> changed_;    // the blocks flagged in is_changed_
  std::vector<int8_t> resolved_;     // per block: its level in the caller's image (samples only)
  std::vector<uint32_t> pixels_;     // scratch: the pixels to resolve or to cast whole
  // Samples-only casts since the last resolve: their tasks and the values
  // they showed (0: none), in cast order, and whether every cast since then
  // was one (then the image needs nothing else).
  std::vector<uint32_t> shown_tasks_, shown_values_;
  bool shown_complete_ = false;
  std::vector<uint32_t> advanced_in_;  // per block: the advance() call that last raised it
  uint32_t advance_calls_ = 0;
  void resolve_new_samples(uint8_t *rgba);
  void copy_shown(uint8_t *rgba);
  void clear_shown(bool complete);
  bool all_changed_ = true;
  Scene scene_;
  bool started_ = false;
  double rays_per_second_ = 0.0;
  IterationStats totals_;
};

}  // namespace balance
