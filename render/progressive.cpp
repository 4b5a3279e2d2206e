// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/progressive.h"

#include <algorithm>

#include "codec/block_levels.h"

namespace balance {

uint64_t rays_to_advance(int level) {
  if (level < kNoLevel || level >= kMaxLevel) return 0;
  if (level + 1 <= kFirstFullLevel)
    return static_cast<uint64_t>(level_sample_count(level + 1) - level_sample_count(level));
  return static_cast<uint64_t>(kBlockPixels) * __builtin_popcount(level_pass_mask(level + 1) & ~level_pass_mask(level));
}

BlockGrid::BlockGrid(int width, int height)
    : width_(width),
      height_(height),
      bx_((width + 7) / 8),
      by_((height + 7) / 8),
      levels_(static_cast<size_t>(bx_) * by_, static_cast<int8_t>(kNoLevel)) {}

void BlockGrid::reset() { std::fill(levels_.begin(), levels_.end(), static_cast<int8_t>(kNoLevel)); }

uint64_t BlockGrid::advance(int block, std::vector<uint32_t> &tasks) {
  const int l = levels_[block];
  if (l >= kMaxLevel) return 0;
  const uint32_t x0 = static_cast<uint32_t>(block % bx_) * 8, y0 = static_cast<uint32_t>(block / bx_) * 8;
  const size_t before = tasks.size();
  if (l + 1 <= kFirstFullLevel) {
    const auto &order = level_pixel_order();
    for (int i = level_sample_count(l); i < level_sample_count(l + 1); ++i)
      tasks.push_back(pack_task(x0 + order[i] % 8, y0 + order[i] / 8, 0));
  } else {
    const unsigned new_passes = level_pass_mask(l + 1) & ~level_pass_mask(l);
    for (uint32_t p = 0; p < kRayPasses; ++p)
      if (new_passes & (1u << p))
        for (uint32_t i = 0; i < kBlockPixels; ++i) tasks.push_back(pack_task(x0 + i % 8, y0 + i / 8, p));
  }
  levels_[block] = static_cast<int8_t>(l + 1);
  return tasks.size() - before;
}

uint64_t BlockGrid::complete(int block, std::vector<uint32_t> &tasks) {
  if (levels_[block] != kNoLevel) return 0;
  const uint32_t x0 = static_cast<uint32_t>(block % bx_) * 8, y0 = static_cast<uint32_t>(block / bx_) * 8;
  for (uint32_t i = 0; i < kBlockPixels; ++i)
    for (uint32_t p = 0; p < kRayPasses; ++p) tasks.push_back(pack_task(x0 + i % 8, y0 + i / 8, p));
  levels_[block] = static_cast<int8_t>(kMaxLevel);
  return static_cast<uint64_t>(kBlockPixels) * kRayPasses;
}

uint64_t BlockGrid::complete_pixels(int block, std::vector<uint32_t> &pixels) {
  if (levels_[block] != kNoLevel) return 0;
  const uint32_t x0 = static_cast<uint32_t>(block % bx_) * 8, y0 = static_cast<uint32_t>(block / bx_) * 8;
  for (uint32_t i = 0; i < kBlockPixels; ++i) pixels.push_back(pack_task(x0 + i % 8, y0 + i / 8, 0));
  levels_[block] = static_cast<int8_t>(kMaxLevel);
  return static_cast<uint64_t>(kBlockPixels) * kRayPasses;
}

int BlockGrid::min_level() const {
  if (levels_.empty()) return kMaxLevel;
  return *std::min_element(levels_.begin(), levels_.end());
}

std::vector<int> BlockGrid::lowest_blocks() const {
  std::vector<int> out;
  const int m = min_level();
  for (int i = 0; i < block_count(); ++i)
    if (levels_[i] == m && m < kMaxLevel) out.push_back(i);
  return out;
}

}  // namespace balance
