// SPDX-License-Identifier: LGPL-2.1-or-later
// control/pacer.h: a flooding sender is held to the rate, a frame within its
// budget leaves as one burst spread at factor x the rate, no packet waits
// longer than max_wait_s, and without a rate nothing is paced.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "control/pacer.h"

namespace balance {
namespace {

// A sender that blocks until each packet may go and hands over the next at once.
std::vector<double> flood(Pacer &p, int packets, double bytes, double rate, double start = 0.0) {
  std::vector<double> t;
  double now = start;
  for (int i = 0; i < packets; ++i) {
    now = p.schedule(bytes, now, rate);
    t.push_back(now);
  }
  return t;
}

TEST(Pacer, FloodIsHeldToTheRate) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  Pacer p(c);
  const double rate = 60e3, s = 1400.0;
  const std::vector<double> t = flood(p, 500, s, rate);
  // Over any stretch, at most the burst allowance plus the rate's bytes.
  for (size_t i = 0; i < t.size(); i += 7)
    for (size_t j = i + 1; j < t.size(); j += 13) {
      const double bytes = (j - i + 1) * s;
      EXPECT_LE(bytes, rate * (t[j] - t[i]) + c.burst_s * rate + c.burst_packets * s + 1e-6) << i << " " << j;
    }
  // In the long run the rate itself.
  const double mean = (t.size() - 1) * s / (t.back() - t.front());
  EXPECT_NEAR(mean / rate, 1.0, 0.02);
}

TEST(Pacer, FrameWithinBudgetIsOneBurstAtThePeakRate) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  c.factor = 2.5;
  c.burst_packets = 1;
  Pacer p(c);
  const double rate = 60e3, s = 1000.0;
  // Frames of 3 kB every 50 ms (the budget at 20 fps): never held by the
  // average, each packet s / (k r) after the one before.
  for (int f = 0; f < 40; ++f) {
    const double frame = 0.05 * f;
    double prev = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double t = p.schedule(s, frame, rate);
      if (k == 0) {
        EXPECT_NEAR(t, frame, 1e-9) << f;
      } else {
        EXPECT_NEAR(t - prev, s / (c.factor * rate), 1e-9) << f << " " << k;
      }
      prev = t;
    }
  }
}

TEST(Pacer, PairsLeaveBackToBackAtThePeakRateOverTwo) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  c.burst_packets = 2;
  Pacer p(c);
  const double rate = 60e3, s = 1000.0, q = s / (c.factor * rate);
  // A 6-packet frame every 0.1 s (within the average): pairs at 0, 2q, 4q.
  for (int f = 0; f < 20; ++f) {
    const double frame = 0.1 * f;
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(p.schedule(s, frame, rate), frame + (k / 2) * 2 * q, 1e-9) << f << " " << k;
  }
  // A flood of single packets handed over as soon as the last one left:
  // back-to-back pairs, the pairs at the average rate.
  Pacer flood_p(c);
  const std::vector<double> t = flood(flood_p, 200, s, rate);
  for (size_t i = 100; i + 2 < t.size(); i += 2) {
    EXPECT_DOUBLE_EQ(t[i + 1], t[i]) << i;
    EXPECT_NEAR(t[i + 2] - t[i], 2 * s / rate, 1e-9) << i;
  }
}

TEST(Pacer, NoPeakConditionSendsTheBurstAtOnce) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  c.factor = 0.0;
  c.burst_packets = 1;
  c.burst_s = 0.1;
  Pacer p(c);
  // 6 kB of credit at 60 kB/s: four packets of 1400 go at once, then the rate.
  const std::vector<double> t = flood(p, 8, 1400.0, 60e3, 1.0);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(t[i], 1.0) << i;
  EXPECT_GT(t[5], 1.0);
  EXPECT_NEAR(t[7] - t[6], 1400.0 / 60e3, 1e-9);
}

TEST(Pacer, NoPacketWaitsLongerThanMaxWait) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  c.max_wait_s = 0.25;
  c.burst_packets = 1;
  Pacer p(c);
  double now = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double t = p.schedule(1400.0, now, 100.0);  // 14 s a packet at the rate
    EXPECT_LE(t - now, c.max_wait_s + 1e-12);
    EXPECT_GE(t, now);
    now = t;
  }
}

TEST(Pacer, PacketsLeaveUpToEarlyBeforeTheirTime) {
  PacerConfig c;
  c.early_s = 0.005;
  c.burst_s = 0.0;
  c.factor = 0.0;
  Pacer p(c);
  // 1000 B at 1 MB/s: 1 ms apart, so the first six (0 .. 5 ms) go at once
  // and the rest 1 ms apart, 5 ms ahead of their time.
  const std::vector<double> t = flood(p, 20, 1000.0, 1e6);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(t[i], 0.0) << i;
  for (int i = 6; i < 20; ++i) EXPECT_NEAR(t[i], 0.001 * i - 0.005, 1e-9) << i;
  // At 20 kB/s (50 ms a packet) each still waits for its own time, less 5 ms.
  Pacer slow(c);
  const std::vector<double> u = flood(slow, 5, 1000.0, 2e4);
  for (int i = 1; i < 5; ++i) EXPECT_NEAR(u[i], 0.05 * i - 0.005, 1e-9) << i;
}

TEST(Pacer, ALowRateFrameStillStartsWithABurst) {
  PacerConfig c;  // factor 2.5, early 5 ms or 3 packets at the peak rate, 0.1 s of burst
  Pacer p(c);
  const double rate = 60e3, s = 1400.0, q = s / (c.factor * rate);  // 9.3 ms
  // A 7-packet frame handed over at once: the first four (the fourth due
  // 3 q after the first) leave at once, then one each q.
  std::vector<double> t;
  for (int k = 0; k < 7; ++k) t.push_back(p.schedule(s, 1.0, rate));
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(t[k], 1.0) << k;
  for (int k = 4; k < 7; ++k) EXPECT_NEAR(t[k], 1.0 + (k - 3) * q, 1e-9) << k;
}

TEST(Pacer, NoRateNoPacing) {
  Pacer p;
  for (double r : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    for (int i = 0; i < 20; ++i) EXPECT_DOUBLE_EQ(p.schedule(1400.0, 2.0, r), 2.0);
  // A packet of no size or a clock that is not finite passes too.
  EXPECT_DOUBLE_EQ(p.schedule(0.0, 3.0, 1e3), 3.0);
  EXPECT_TRUE(std::isnan(p.schedule(100.0, std::numeric_limits<double>::quiet_NaN(), 1e3)));
}

TEST(Pacer, FollowsARateChangeAndResets) {
  PacerConfig c;
  c.early_s = 0.0;
  c.early_packets = 0;
  c.factor = 0.0;
  c.burst_packets = 1;
  c.burst_s = 0.0;
  Pacer p(c);
  std::vector<double> slow = flood(p, 10, 1000.0, 10e3);
  EXPECT_NEAR(slow[9] - slow[8], 0.1, 1e-9);
  std::vector<double> fast = flood(p, 10, 1000.0, 100e3, slow.back());
  // The first packet at the new rate waits out the last one's debt at the old.
  EXPECT_NEAR(fast[0] - slow.back(), 0.1, 1e-9);
  EXPECT_NEAR(fast[9] - fast[8], 0.01, 1e-9);
  p.reset();
  EXPECT_DOUBLE_EQ(p.schedule(1000.0, fast.back(), 100e3), fast.back());
}

}  // namespace
}  // namespace balance
