// SPDX-License-Identifier: LGPL-2.1-or-later
// Progressive refinement bookkeeping: each 8x8 block's level, and the ray-pass
// tasks that take a block from one level to the next (codec/block_levels.h says
// which samples a level holds).  No sample is ever scheduled twice.
#pragma once

#include <cstdint>
#include <vector>

namespace balance {

// A task: pixel (x, y) and ray pass p, packed as x | y << 15 | p << 30.
inline uint32_t pack_task(uint32_t x, uint32_t y, uint32_t pass) { return x | (y << 15) | (pass << 30); }

constexpr int kNoLevel = -1;  // a block with no sample yet

// Ray passes needed to take a block from `level` to `level + 1` (0 at level 7).
uint64_t rays_to_advance(int level);

class BlockGrid {
 public:
  BlockGrid() = default;
  BlockGrid(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int blocks_x() const { return bx_; }
  int blocks_y() const { return by_; }
  int block_count() const { return bx_ * by_; }
  int level(int block) const { return levels_[block]; }
  const std::vector<int8_t> &levels() const { return levels_; }

  // Appends the tasks taking `block` one level up and raises its level; returns
  // the number of tasks (0 if the block is already at level 7).
  uint64_t advance(int block, std::vector<uint32_t> &tasks);
  // Appends the tasks taking `block` from kNoLevel straight to level 7: each
  // pixel's four passes in a row (the raycaster casts them in one invocation);
  // the same passes as the seven advances, so the same image.
  uint64_t complete(int block, std::vector<uint32_t> &tasks);
  // The same, appending the block's 64 pixels (pass-0 tasks) for
  // Raycaster::cast_pixels instead of their 256 passes.
  uint64_t complete_pixels(int block, std::vector<uint32_t> &pixels);
  void reset();  // every block back to kNoLevel

  int min_level() const;
  bool complete() const { return min_level() >= 7; }
  // Blocks at the lowest level (uniform refinement advances these).
  std::vector<int> lowest_blocks() const;

 private:
  int width_ = 0, height_ = 0, bx_ = 0, by_ = 0;
  std::vector<int8_t> levels_;
};

}  // namespace balance
