// SPDX-License-Identifier: LGPL-2.1-or-later
// control/busy_delivery.h: a run of queued groups gives the link's delivery
// rate, a group without a queue or out of order ends the run, a busy
// receiver's stall inside a run leaves its rate; the recent rate; and
// control/packet_groups.h's batched-read flag.
#include <gtest/gtest.h>

#include <vector>

#include "control/busy_delivery.h"
#include "control/packet_groups.h"

namespace balance {
namespace {

// Single packets of `bytes` back to back on a link of `rate`, from `t0`:
// (first arrival, last arrival) of each.
struct Arrivals {
  double rate, bytes, t;
  double next() { return t += bytes / rate; }
};

TEST(BusyDelivery, QueuedRunReadsTheLinkRate) {
  BusyDelivery d(0.25, 6);
  Arrivals a{60e3, 1200.0, 0.0};
  std::vector<double> samples;
  for (int i = 0; i < 60; ++i) {
    const double t = a.next();
    const double s = d.observe(t, t, a.bytes, a.bytes, true);
    if (s > 0.0) samples.push_back(s);
  }
  // 60 packets of 20 ms: 1.2 s, runs of 0.25 s each.
  ASSERT_GE(samples.size(), 3u);
  for (double s : samples) EXPECT_NEAR(s / 60e3, 1.0, 1e-9);
}

TEST(BusyDelivery, StallInsideTheRunLeavesTheRate) {
  BusyDelivery d(0.25, 6);
  Arrivals a{60e3, 1200.0, 0.0};
  std::vector<double> samples;
  for (int i = 0; i < 60; ++i) {
    double t = a.next();
    // Every 5th packet read 15 ms late, the next one on time.
    if (i % 5 == 2) t += 0.015;
    const double s = d.observe(t, t, a.bytes, a.bytes, true);
    if (s > 0.0) samples.push_back(s);
  }
  ASSERT_GE(samples.size(), 3u);
  for (double s : samples) EXPECT_NEAR(s / 60e3, 1.0, 0.1);
}

TEST(BusyDelivery, NoQueueOrReorderingEndsTheRun) {
  BusyDelivery d(0.25, 6);
  Arrivals a{60e3, 1200.0, 0.0};
  for (int i = 0; i < 200; ++i) {
    const double t = a.next();
    // A queue only on 10 groups in a row out of every 11: never 0.25 s of it.
    EXPECT_EQ(d.observe(t, t, a.bytes, a.bytes, i % 11 != 10), 0.0) << i;
  }
  BusyDelivery r(0.25, 6);
  for (int i = 0; i < 200; ++i) {
    const double t = a.next();
    const double back = (i % 8 == 7) ? t - 0.1 : t;  // an older group now and then
    EXPECT_EQ(r.observe(back, back, a.bytes, a.bytes, true), 0.0) << i;
  }
}

TEST(BusyDelivery, RecentRateWhateverTheQueue) {
  BusyDelivery d(0.25, 6, 0.5);
  EXPECT_EQ(d.recent_rate(), 0.0);
  // 30 kB/s of 600-byte packets on an idle link (no queue).
  double t = 0.0;
  for (int i = 0; i < 100; ++i, t += 0.02) d.observe(t, t, 600.0, 600.0, false);
  EXPECT_NEAR(d.recent_rate() / 30e3, 1.0, 0.01);
}

TEST(PacketGroups, BatchedReadInsideAGroup) {
  // Six packets sent 0.6 ms apart (2 MB/s of 1200 B), received at their
  // spacing; then the receiver is away for 20 ms after the third and reads
  // the other three within one tick.
  std::vector<PacketFeedback> p;
  for (int i = 0; i < 6; ++i) p.push_back({1200, 0.0006 * i, 0.010 + 0.0006 * i, false});
  PacketReport clean = group_packets(p.data(), p.size(), GroupingRule{});
  ASSERT_EQ(clean.groups.size(), 1u);
  EXPECT_FALSE(clean.groups[0].batched);
  for (int i = 3; i < 6; ++i) p[i].recv_s = 0.0322 + 0.00002 * i;
  PacketReport stalled = group_packets(p.data(), p.size(), GroupingRule{});
  ASSERT_EQ(stalled.groups.size(), 1u);
  EXPECT_TRUE(stalled.groups[0].batched);
  // A burst sent back to back whose tail came within one tick after a gap
  // more than three times any before it: the receiver was away before the
  // tail (a FIFO link spreads the tail as it spread the head).
  for (int i = 0; i < 6; ++i) p[i] = {1200, 0.00001 * i, i < 3 ? 0.010 + 0.0006 * i : 0.0322, false};
  EXPECT_TRUE(group_packets(p.data(), p.size(), GroupingRule{}).groups[0].batched);
  // So is its last packet alone after such a gap.
  for (int i = 0; i < 6; ++i) p[i] = {1200, 0.00001 * i, i < 5 ? 0.010 + 0.0006 * i : 0.0332, false};
  EXPECT_TRUE(group_packets(p.data(), p.size(), GroupingRule{}).groups[0].batched);
  // A narrower link spreads every packet: no stall.
  for (int i = 0; i < 6; ++i) p[i] = {1200, 0.00001 * i, 0.010 + 0.004 * i, false};
  EXPECT_FALSE(group_packets(p.data(), p.size(), GroupingRule{}).groups[0].batched);
  // A token bucket's pair, then one packet at a slow link's pace: no stall.
  for (int i = 0; i < 3; ++i) p[i] = {1200, 0.00001 * i, i < 2 ? 0.010 : 0.014, false};
  EXPECT_FALSE(group_packets(p.data(), 3, GroupingRule{}).groups[0].batched);
}

}  // namespace
}  // namespace balance
