// SPDX-License-Identifier: LGPL-2.1-or-later
// GCC's delay-gradient detector (control/delay_gradient.h) on synthetic groups.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/delay_gradient.h"

using namespace balance;

namespace {
// Groups every `interval` s whose queue grows by `d` s each; their delays
// jitter by +-noise (so the variations d_i = d + e_i - e_{i-1}).
DelayState feed(DelayGradient &g, int n, double d, double interval, double *t, double noise = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  double prev = 0.0;
  for (int i = 0; i < n; ++i) {
    *t += interval;
    const double e = u(rng);
    g.update(d + e - prev, *t, interval);
    prev = e;
  }
  return g.state();
}
}  // namespace

TEST(DelayGradient, QuietPathIsNormalAndLowersTheThreshold) {
  DelayGradient g;
  double t = 0.0;
  EXPECT_EQ(g.threshold_ms(), 12.5);
  EXPECT_EQ(feed(g, 100, 0.0, 0.05, &t, 0.0005), DelayState::Normal);
  EXPECT_NEAR(g.threshold_ms(), 6.0, 1e-9);  // the lower clamp
}

TEST(DelayGradient, GrowingQueueIsOveruseAndDrainingIsUnderuse) {
  DelayGradient g;
  double t = 0.0;
  feed(g, 60, 0.0, 0.05, &t, 0.0005);
  // 5 ms more queue per 50 ms group (a sender 10 % above the link).
  int groups = 0;
  while (g.state() != DelayState::Overuse && groups < 40) {
    feed(g, 1, 0.005, 0.05, &t);
    ++groups;
  }
  EXPECT_EQ(g.state(), DelayState::Overuse);
  EXPECT_LE(groups, 12);
  EXPECT_GT(g.slope(), 0.0);
  // Overuse holds while the queue keeps growing, then draining is underuse.
  EXPECT_EQ(feed(g, 3, 0.005, 0.05, &t), DelayState::Overuse);
  EXPECT_EQ(feed(g, 20, -0.01, 0.05, &t), DelayState::Underuse);
  // Back to a steady queue: normal.
  EXPECT_EQ(feed(g, 40, 0.0, 0.05, &t), DelayState::Normal);
}

TEST(DelayGradient, NoiseRaisesTheThresholdInsteadOfOveruse) {
  DelayGradient g;
  double t = 0.0;
  // +-8 ms of delay jitter per group and no trend: overuse stays rare.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.008, 0.008);
  int overuse = 0;
  double prev = 0.0;
  for (int i = 0; i < 400; ++i) {
    t += 0.05;
    const double e = u(rng);
    g.update(e - prev, t, 0.05);
    prev = e;
    if (g.state() == DelayState::Overuse) ++overuse;
  }
  EXPECT_LE(overuse, 8);  // 2 %
}

TEST(DelayGradient, ResetAndGarbage) {
  DelayGradient g;
  double t = 0.0;
  feed(g, 30, 0.005, 0.05, &t);
  g.reset();
  EXPECT_EQ(g.state(), DelayState::Normal);
  EXPECT_EQ(g.slope(), 0.0);
  g.update(std::nan(""), 1.0, 0.05);
  g.update(0.001, INFINITY, 0.05);
  g.update(0.001, 2.0, -1.0);  // negative send delta: taken as 0
  EXPECT_TRUE(std::isfinite(g.modified_trend_ms()) && std::isfinite(g.threshold_ms()));
  // All groups at one arrival time: no slope to fit, nothing breaks.
  DelayGradient h;
  for (int i = 0; i < 30; ++i) h.update(0.001, 5.0, 0.0);
  EXPECT_TRUE(std::isfinite(h.slope()));
}
