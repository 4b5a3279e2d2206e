// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codec/block_levels.h"

namespace balance {

ProgressiveRenderer::ProgressiveRenderer() = default;

void ProgressiveRenderer::resize(int width, int height) {
  raycaster_.resize(width, height);
  if (grid_.width() != width || grid_.height() != height) grid_ = BlockGrid(width, height);
  started_ = false;
  mark_all_changed();
  advanced_in_.assign(static_cast<size_t>(grid_.block_count()), 0);
  clear_shown(false);
}

void ProgressiveRenderer::begin_frame(const Scene &scene) {
  scene_ = scene;
  grid_.reset();
  started_ = true;
  totals_ = IterationStats{};
  mark_all_changed();
  clear_shown(true);  // the new frame's image is the background and what its casts show
}

void ProgressiveRenderer::clear_shown(bool complete) {
  shown_tasks_.clear();
  shown_values_.clear();
  shown_complete_ = complete;
}

void ProgressiveRenderer::mark_all_changed() {
  is_changed_.assign(static_cast<size_t>(grid_.block_count()), 0);
  changed_.clear();
  all_changed_ = true;
}

void ProgressiveRenderer::mark_changed(int block) {
  if (all_changed_ || is_changed_[block]) return;
  is_changed_[block] = 1;
  changed_.push_back(static_cast<uint32_t>(block));
}

void ProgressiveRenderer::resolve(uint8_t *rgba) {
  raycaster_.resolve(grid_.levels(), scene_, rgba);
  resolved_ = grid_.levels();
  for (uint32_t b : changed_) is_changed_[b] = 0;
  changed_.clear();
  all_changed_ = false;
  clear_shown(true);
}

// What the samples-only casts since the last resolve showed, in cast order (a
// later value of a pixel is a later level of its block).
void ProgressiveRenderer::copy_shown(uint8_t *rgba) {
  const uint32_t w = static_cast<uint32_t>(grid_.width()), h = static_cast<uint32_t>(grid_.height());
  for (size_t i = 0; i < shown_tasks_.size(); ++i) {
    if (shown_values_[i] == 0) continue;
    const uint32_t x = shown_tasks_[i] & 0x7fffu, y = (shown_tasks_[i] >> 15) & 0x7fffu;
    if (x < w && y < h) std::memcpy(rgba + (static_cast<size_t>(y) * w + x) * 4, &shown_values_[i], 4);
  }
}

// Samples-only: the pixels whose value changed since the caller's image was
// resolved, one invocation each.
void ProgressiveRenderer::resolve_new_samples(uint8_t *rgba) {
  const int w = grid_.width(), h = grid_.height(), bx = grid_.blocks_x();
  const bool new_image = all_changed_ || resolved_.size() != static_cast<size_t>(grid_.block_count());
  auto fill_background = [&] {
    const glm::vec3 bg = glm::clamp(scene_.background, 0.0f, 1.0f) * 255.0f;
    const uint8_t px[4] = {static_cast<uint8_t>(std::lround(bg.r)), static_cast<uint8_t>(std::lround(bg.g)),
                           static_cast<uint8_t>(std::lround(bg.b)), 255};
    for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) std::memcpy(rgba + 4 * i, px, 4);
  };
  // Every cast since the last resolve showed its pixels (since begin_frame, for
  // a new frame): copy them, no dispatch.
  if (shown_complete_ && (!new_image || all_changed_)) {
    if (new_image) {
      fill_background();
      resolved_ = grid_.levels();
    } else {
      for (uint32_t b : changed_) resolved_[b] = grid_.level(static_cast<int>(b));
    }
    copy_shown(rgba);
    for (uint32_t b : changed_) is_changed_[b] = 0;
    changed_.clear();
    all_changed_ = false;
    clear_shown(true);
    return;
  }
  if (new_image) {
    // A new frame: every pixel the background, then only what has been cast.
    fill_background();
    resolved_.assign(static_cast<size_t>(grid_.block_count()), static_cast<int8_t>(kNoLevel));
    changed_.clear();
    for (int b = 0; b < grid_.block_count(); ++b)
      if (grid_.level(b) >= 0) changed_.push_back(static_cast<uint32_t>(b));
  }
  const auto &order = level_pixel_order();
  pixels_.clear();
  for (uint32_t b : changed_) {
    const int from = resolved_[b], to = grid_.level(static_cast<int>(b));
    const uint32_t x0 = (b % bx) * 8, y0 = (b / bx) * 8;
    if (to <= kFirstFullLevel) {
      for (int i = from < 0 ? 0 : level_sample_count(from); i < level_sample_count(to); ++i)
        pixels_.push_back(pack_task(x0 + order[i] % 8, y0 + order[i] / 8, 0));
    } else {
      for (uint32_t q = 0; q < 64; ++q) pixels_.push_back(pack_task(x0 + q % 8, y0 + q / 8, 0));
    }
    resolved_[b] = static_cast<int8_t>(to);
  }
  raycaster_.resolve_pixels(grid_.levels(), pixels_, scene_, rgba);
  for (uint32_t b : changed_) is_changed_[b] = 0;
  changed_.clear();
  all_changed_ = false;
  clear_shown(true);
}

void ProgressiveRenderer::resolve_changed(uint8_t *rgba) {
  if (raycaster_.samples_only()) return resolve_new_samples(rgba);
  // Reading back a list of most blocks costs more than the image (the scatter).
  if (all_changed_ || changed_.size() * 2 > static_cast<size_t>(grid_.block_count())) return resolve(rgba);
  raycaster_.resolve_blocks(grid_.levels(), changed_, scene_, rgba);
  for (uint32_t b : changed_) is_changed_[b] = 0;
  changed_.clear();
  clear_shown(true);
}

IterationStats ProgressiveRenderer::run(std::vector<uint32_t> &tasks, int blocks, bool whole_pixels) {
  CastStats c;
  if (whole_pixels) {
    c = raycaster_.cast_pixels(tasks, scene_);
    if (!tasks.empty()) shown_complete_ = false;
  } else if (raycaster_.samples_only() && !tasks.empty()) {
    c = raycaster_.cast_shown(tasks, scene_, grid_.levels(), shown_values_);
    shown_tasks_.insert(shown_tasks_.end(), tasks.begin(), tasks.end());
  } else {
    c = raycaster_.cast(tasks, scene_);
    if (!tasks.empty()) shown_complete_ = false;
  }
  IterationStats s;
  s.rays = c.rays;
  s.samples = c.samples;
  s.seconds = c.seconds;
  s.blocks_advanced = blocks;
  // Exponential smoothing of the throughput; tiny casts say little about it.
  if (c.rays > 0 && c.seconds > 0.0) {
    const double r = static_cast<double>(c.rays) / c.seconds;
    rays_per_second_ = rays_per_second_ > 0.0 ? 0.7 * rays_per_second_ + 0.3 * r : r;
  }
  totals_.rays += s.rays;
  totals_.samples += s.samples;
  totals_.seconds += s.seconds;
  totals_.blocks_advanced += blocks;
  return s;
}

IterationStats ProgressiveRenderer::advance(const std::vector<int> &blocks, uint64_t ray_budget) {
  std::vector<uint32_t> tasks;
  int advanced = 0;
  if (grid_.min_level() < 0) {
    for (int b = 0; b < grid_.block_count(); ++b)
      if (grid_.level(b) < 0 && grid_.advance(b, tasks) > 0) mark_changed(b), ++advanced;
    return run(tasks, advanced);
  }
  // One level per block and call: Raycaster::cast_shown relies on it (and a
  // plan asks for one level).
  if (++advance_calls_ == 0) {
    std::fill(advanced_in_.begin(), advanced_in_.end(), 0);
    advance_calls_ = 1;
  }
  for (int b : blocks) {
    if (b < 0 || b >= grid_.block_count() || grid_.level(b) >= 7 || advanced_in_[b] == advance_calls_) continue;
    const uint64_t need = rays_to_advance(grid_.level(b));
    if (ray_budget && advanced > 0 && tasks.size() + need > ray_budget) break;
    grid_.advance(b, tasks);
    advanced_in_[b] = advance_calls_;
    mark_changed(b);
    ++advanced;
  }
  return run(tasks, advanced);
}

IterationStats ProgressiveRenderer::advance_uniform(uint64_t ray_budget) {
  return advance(grid_.lowest_blocks(), ray_budget);
}

IterationStats ProgressiveRenderer::refine_within(double seconds) {
  IterationStats sum;
  auto add = [&sum](const IterationStats &s) {
    sum.rays += s.rays;
    sum.samples += s.samples;
    sum.seconds += s.seconds;
    sum.blocks_advanced += s.blocks_advanced;
  };
  // No limit on a new frame: every block to level 7 in one cast of whole
  // pixels (samples-only casts show their pixels level by level instead).
  if (seconds <= 0.0 && !raycaster_.samples_only() &&
      std::all_of(grid_.levels().begin(), grid_.levels().end(), [](int8_t l) { return l == kNoLevel; })) {
    pixels_.clear();
    pixels_.reserve(static_cast<size_t>(grid_.block_count()) * kBlockPixels);
    int advanced = 0;
    for (int b = 0; b < grid_.block_count(); ++b)
      if (grid_.complete_pixels(b, pixels_) > 0) mark_changed(b), ++advanced;
    add(run(pixels_, advanced, true));
  }
  if (grid_.min_level() < 0) add(advance({}, 0));
  while (!grid_.complete()) {
    uint64_t budget = 0;
    if (seconds > 0.0) {
      const double left = seconds - totals_.seconds;
      if (left <= 0.0) break;
      if (rays_per_second_ > 0.0) {  // unknown throughput: one whole step measures it
        budget = static_cast<uint64_t>(left * rays_per_second_);
        if (budget < rays_to_advance(grid_.min_level())) break;
      }
    }
    const IterationStats s = advance_uniform(budget);
    add(s);
    if (s.blocks_advanced == 0) break;
  }
  return sum;
}

}  // namespace balance
