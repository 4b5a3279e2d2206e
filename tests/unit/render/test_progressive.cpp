// SPDX-License-Identifier: LGPL-2.1-or-later
// Block-level bookkeeping: every sample of a block is scheduled exactly once on
// its way to level 7, and the ray counts match the level definition.
#include <gtest/gtest.h>

#include <set>

#include "codec/block_levels.h"
#include "render/progressive.h"

using namespace balance;

TEST(Progressive, EverySampleScheduledOnce) {
  BlockGrid g(20, 12);  // partial blocks at the right and bottom edges
  EXPECT_EQ(g.blocks_x(), 3);
  EXPECT_EQ(g.blocks_y(), 2);
  std::vector<uint32_t> tasks;
  for (int round = 0; round < 8; ++round)
    for (int b = 0; b < g.block_count(); ++b) g.advance(b, tasks);
  EXPECT_TRUE(g.complete());
  std::set<uint32_t> unique(tasks.begin(), tasks.end());
  EXPECT_EQ(unique.size(), tasks.size());
  EXPECT_EQ(tasks.size(), static_cast<size_t>(g.block_count()) * 64 * 4);
  std::vector<uint32_t> more;
  EXPECT_EQ(g.advance(0, more), 0u);
}

TEST(Progressive, RaysPerLevel) {
  const uint64_t expected[] = {1, 3, 4, 8, 16, 32, 64, 128, 0};
  for (int l = -1; l <= 7; ++l) EXPECT_EQ(rays_to_advance(l), expected[l + 1]) << l;
  uint64_t sum = 0;
  for (int l = -1; l < 7; ++l) sum += rays_to_advance(l);
  EXPECT_EQ(sum, 256u);  // 64 pixels x 4 passes: the direct render's rays
}

TEST(Progressive, TasksMatchLevelPatterns) {
  BlockGrid g(16, 8);
  std::vector<uint32_t> tasks;
  g.advance(1, tasks);  // block (1, 0) to level 0
  ASSERT_EQ(tasks.size(), 1u);
  const int p = level_pixel_order()[0];
  EXPECT_EQ(tasks[0], pack_task(8 + p % 8, p / 8, 0));
  EXPECT_EQ(g.lowest_blocks(), std::vector<int>{0});
}
