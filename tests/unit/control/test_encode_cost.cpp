// SPDX-License-Identifier: LGPL-2.1-or-later
// The encode cost estimate: a frame's cost and the median of the last frames
// (control/encode_cost.h).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "control/encode_cost.h"
#include "control/rate_clamp.h"

using namespace balance;

TEST(EncodeCost, FrameCostCountsThePushBeyondTheTransfer) {
  // 2 ms decision tail, 3 ms emit, a 15 ms push of 10 kB at 1 MB/s (10 ms on the link).
  EXPECT_NEAR(EncodeCostEstimate::frame_cost(0.002, 0.003, 0.015, 1e4, 1e6), 0.010, 1e-12);
  // A push faster than the link adds nothing.
  EXPECT_NEAR(EncodeCostEstimate::frame_cost(0.002, 0.003, 0.005, 1e4, 1e6), 0.005, 1e-12);
}

TEST(EncodeCost, FrameCostDegenerateParts) {
  const double inf = std::numeric_limits<double>::infinity();
  // Negative tails and pushes (clock steps) count as 0.
  EXPECT_NEAR(EncodeCostEstimate::frame_cost(-1.0, 0.003, -1.0, 1e4, 1e6), 0.003, 1e-12);
  EXPECT_DOUBLE_EQ(EncodeCostEstimate::frame_cost(0.0, 0.0, 0.0, 0.0, 1e6), 0.0);
  // No usable bandwidth: an unlimited link, the whole push is cost.
  for (double bw : std::initializer_list<double>{0.0, -1.0, NAN, inf})
    EXPECT_NEAR(EncodeCostEstimate::frame_cost(0.0, 0.001, 0.004, 1e4, bw), 0.005 - 1e4 / kUnlimitedBandwidth_Bps,
                1e-12)
        << bw;
}

TEST(EncodeCost, EmptyIsTheInitialValue) {
  EncodeCostEstimate e;
  EXPECT_DOUBLE_EQ(e.seconds(), EncodeCostEstimate::kInitial);
}

TEST(EncodeCost, MedianOfTheLastFrames) {
  EncodeCostEstimate e;
  e.observe(0.010, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.010);
  e.observe(0.030, 0.150);  // two: the upper one
  EXPECT_DOUBLE_EQ(e.seconds(), 0.030);
  e.observe(0.020, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.020);
  // One stalled push moves the median by one rank only.
  e.observe(0.070, 0.150);
  e.observe(0.015, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.020);
  // The window holds kWindow frames: the oldest are forgotten.
  for (int i = 0; i < static_cast<int>(EncodeCostEstimate::kWindow); ++i) e.observe(0.004, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.004);
}

TEST(EncodeCost, ClampedToHalfTheTarget) {
  EncodeCostEstimate e;
  e.observe(0.5, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.075);
  EncodeCostEstimate z;
  z.observe(0.0, 0.150);
  EXPECT_DOUBLE_EQ(z.seconds(), EncodeCostEstimate::kMin);
  // A zero or broken target still leaves the floor.
  EncodeCostEstimate t;
  t.observe(0.01, 0.0);
  EXPECT_DOUBLE_EQ(t.seconds(), EncodeCostEstimate::kMin);
  t.observe(0.01, NAN);
  EXPECT_DOUBLE_EQ(t.seconds(), EncodeCostEstimate::kMin);
}

TEST(EncodeCost, NonFiniteCostsAreNotObserved) {
  EncodeCostEstimate e;
  e.observe(NAN, 0.150);
  e.observe(std::numeric_limits<double>::infinity(), 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), EncodeCostEstimate::kInitial);
  e.observe(0.008, 0.150);
  e.observe(NAN, 0.150);
  EXPECT_DOUBLE_EQ(e.seconds(), 0.008);
}
