// SPDX-License-Identifier: LGPL-2.1-or-later
// The -best baseline rows' choice of split: the highest MS-SSIM among the splits
// that keep 95 % of frames within T; if none does, the one with the most frames
// within T, and the row says so.
#include "tools/eval-bench/baseline_sweep.h"

#include <gtest/gtest.h>

#include <cmath>

using balance::eval::BestSplit;
using balance::eval::choose_best_split;
using balance::eval::SplitScore;

TEST(BestSplit, HighestQualityAmongThoseMeetingTheShare) {
  // Longer renders are better until the transfer no longer fits.
  const BestSplit b = choose_best_split({{0.990, 1.0}, {0.993, 1.0}, {0.995, 0.96}, {0.997, 0.80}});
  EXPECT_EQ(b.index, 2);
  EXPECT_TRUE(b.meets_share);
}

TEST(BestSplit, ExactlyTheShareCounts) {
  const BestSplit b = choose_best_split({{0.990, 1.0}, {0.995, 0.95}});
  EXPECT_EQ(b.index, 1);
  EXPECT_TRUE(b.meets_share);
}

TEST(BestSplit, NoneMeetsTheShareTakesTheMostWithinT) {
  const BestSplit b = choose_best_split({{0.999, 0.5}, {0.990, 0.9}, {0.995, 0.9}, {0.998, 0.7}});
  EXPECT_EQ(b.index, 2);  // 90 % within T twice: the better MS-SSIM of the two
  EXPECT_FALSE(b.meets_share);
}

TEST(BestSplit, NanIsWorst) {
  // A split that showed nothing has NaN quality; one with no requests NaN share.
  EXPECT_EQ(choose_best_split({{NAN, 1.0}, {0.98, 1.0}}).index, 1);
  const BestSplit b = choose_best_split({{NAN, NAN}, {0.9, 0.2}});
  EXPECT_EQ(b.index, 1);
  EXPECT_FALSE(b.meets_share);
}

TEST(BestSplit, EmptyAndAllNan) {
  EXPECT_EQ(choose_best_split({}).index, -1);
  const BestSplit b = choose_best_split({{NAN, NAN}, {NAN, NAN}});
  EXPECT_EQ(b.index, 0);
  EXPECT_FALSE(b.meets_share);
}

TEST(BestSplit, OtherShare) { EXPECT_EQ(choose_best_split({{0.99, 1.0}, {0.999, 0.6}}, 0.5).index, 1); }
