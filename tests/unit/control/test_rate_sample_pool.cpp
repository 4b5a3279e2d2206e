// SPDX-License-Identifier: LGPL-2.1-or-later
// TCP's rate samples pooled per frame interval (control/rate_sample_pool.h).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "control/rate_sample_pool.h"

using namespace balance;

TEST(RateSamplePool, EmptyGivesNothing) {
  RateSamplePool p;
  EXPECT_FALSE(p.close(0.0).has_value());
  EXPECT_FALSE(p.close(100.0).has_value());
}

TEST(RateSamplePool, AFullPoolIsItsMedian) {
  RateSamplePool p;
  p.add(3e5, 1.0);
  p.add(1e7, 1.01);  // a burst read high
  EXPECT_FALSE(p.close(1.02).has_value());
  p.add(2e5, 1.03);
  const auto r = p.close(1.04);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(*r, 3e5);
  EXPECT_EQ(p.size(), 0u);
  EXPECT_FALSE(p.close(1.05).has_value());  // it started anew
}

TEST(RateSamplePool, AnOldPoolClosesWithFewerSamples) {
  RateSamplePool p;
  p.add(1.5e5, 2.0);
  EXPECT_FALSE(p.close(2.0 + RateSamplePool::kMaxAge_s / 2).has_value());
  const auto r = p.close(2.0 + RateSamplePool::kMaxAge_s);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(*r, 1.5e5);
  // The age counts from the pool's first sample.
  p.add(1e5, 3.0);
  p.add(2e5, 3.4);
  EXPECT_FALSE(p.close(3.45).has_value());
  const auto two = p.close(3.5);
  ASSERT_TRUE(two.has_value());
  EXPECT_DOUBLE_EQ(*two, 2e5);  // two samples: the upper median
}

TEST(RateSamplePool, MoreThanACountBeforeAClose) {
  RateSamplePool p;
  for (double r : {5.0, 1.0, 4.0, 2.0, 3.0}) p.add(r, 0.0);
  const auto m = p.close(0.0);
  ASSERT_TRUE(m.has_value());
  EXPECT_DOUBLE_EQ(*m, 3.0);
}

TEST(RateSamplePool, ZeroNegativeAndNonFiniteRatesAreNotPooled) {
  RateSamplePool p;
  for (double r : std::initializer_list<double>{0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    p.add(r, 0.0);
  EXPECT_EQ(p.size(), 0u);
  EXPECT_FALSE(p.close(10.0).has_value());
}
