// SPDX-License-Identifier: LGPL-2.1-or-later
// control/packet_groups.h: which packets make one group.  A frame paced in
// runs joins into one group while its packets queue at the link; idle
// packets, and frames further apart than 1.5 packets' time, do not; a
// report that cut a group marks the rest as continued; a run of losses
// counts as dropped before the link, a packet lost alone as sent through it;
// with a per-packet overhead the estimate does not change with the packet size.
#include <gtest/gtest.h>

#include <vector>

#include "control/bandwidth_estimator.h"
#include "control/packet_groups.h"

using namespace balance;

namespace {

constexpr double kLink = 60e3;  // bytes/s
constexpr double kBase = 1000.010;

GroupingRule rule() {
  GroupingRule r;
  r.ref_Bps = kLink;
  r.base_owd_s = kBase;
  return r;
}

// Packets of `bytes` handed to a FIFO link at `sends`; receive times on the 250 us grid.
std::vector<PacketFeedback> through_link(const std::vector<double> &sends, uint32_t bytes) {
  std::vector<PacketFeedback> p;
  double free = 0.0;
  for (double t : sends) {
    free = std::max(free, t) + bytes / kLink;
    PacketFeedback f;
    f.bytes = bytes;
    f.send_s = t;
    f.recv_s = std::floor((free + kBase) / 250e-6) * 250e-6;
    p.push_back(f);
  }
  return p;
}

}  // namespace

TEST(PacketGroups, APacedFrameThatQueuesIsOneGroup) {
  // Runs of three 580-byte packets every 12 ms (2.5 x 58 kB/s): the link
  // needs 29 ms a run, so every run waits behind the one before.
  std::vector<double> sends;
  for (int run = 0; run < 4; ++run)
    for (int k = 0; k < 3; ++k) sends.push_back(run * 0.012 + k * 10e-6);
  const auto p = through_link(sends, 580);
  const PacketReport r = group_packets(p.data(), p.size(), rule());
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].received, 12u);
  // Without a base delay (or a rate) nothing joins across the send gaps.
  GroupingRule unknown = rule();
  unknown.base_owd_s = NAN;
  EXPECT_EQ(group_packets(p.data(), p.size(), unknown).groups.size(), 4u);
}

TEST(PacketGroups, IdlePacketsAndSeparateFramesStayApart) {
  // Single packets 15 ms apart on an idle link (each 9.7 ms on it).
  {
    const auto p = through_link({0.0, 0.015, 0.030, 0.045}, 580);
    EXPECT_EQ(group_packets(p.data(), p.size(), rule()).groups.size(), 4u);
  }
  // Two frames behind a standing queue, 40 ms apart (4 packets' time): two groups.
  {
    const auto p = through_link({0.0, 10e-6, 20e-6, 30e-6, 0.040, 0.040 + 10e-6}, 580);
    EXPECT_EQ(group_packets(p.data(), p.size(), rule()).groups.size(), 2u);
  }
}

TEST(PacketGroups, AReportThatCutAGroupMarksTheRestContinued) {
  std::vector<double> sends;
  for (int run = 0; run < 3; ++run)
    for (int k = 0; k < 3; ++k) sends.push_back(run * 0.012 + k * 10e-6);
  const auto p = through_link(sends, 580);
  GroupTail tail;
  const PacketReport head = group_packets(p.data(), p.size() - 1, rule(), nullptr, &tail);
  ASSERT_EQ(head.groups.size(), 1u);
  EXPECT_FALSE(head.groups[0].continued);
  ASSERT_TRUE(tail.valid);
  const PacketReport rest = group_packets(&p.back(), 1, rule(), &tail);
  ASSERT_EQ(rest.groups.size(), 1u);
  EXPECT_TRUE(rest.groups[0].continued);
  // A later frame on an idle link does not continue it.
  const auto later = through_link({1.0}, 580);
  EXPECT_FALSE(group_packets(later.data(), 1, rule(), &tail).groups[0].continued);
}

TEST(PacketGroups, RunsOfLossesAreDroppedBeforeTheLink) {
  auto p = through_link({0.0, 10e-6, 20e-6, 30e-6, 40e-6, 50e-6, 60e-6}, 580);
  // One lost alone (index 1), a run of two (3, 4).
  p[1].lost = p[3].lost = p[4].lost = true;
  const PacketReport r = group_packets(p.data(), p.size(), rule());
  ASSERT_EQ(r.groups.size(), 1u);
  // Received 4 packets (one of them the first arrival), plus the lone loss.
  EXPECT_DOUBLE_EQ(r.groups[0].received_bytes, 5 * 580.0);
}

// With a per-packet overhead the samples are in link bytes and the estimate
// in payload bytes at the recent packets' payload share: bursts of 1152-byte
// and of 52-byte payloads through the same 60 kB/s link read the same link.
TEST(PacketOverhead, LinkBytesDoNotChangeWithThePacketSize) {
  BandwidthConfig c;
  c.packet_overhead_bytes = 48.0;
  c.start_bandwidth_Bps = 60e3;
  BandwidthEstimator e(c);
  EXPECT_DOUBLE_EQ(e.payload_share(), 1.0);
  double t = 0.0, free = 0.0;
  auto burst = [&](uint32_t payload, int n) {
    std::vector<PacketFeedback> p;
    for (int i = 0; i < n; ++i) {
      free = std::max(free, t) + (payload + 48.0) / kLink;
      PacketFeedback f;
      f.bytes = payload;
      f.send_s = t + i * 10e-6;
      f.recv_s = std::floor((free + kBase) / 250e-6) * 250e-6;
      p.push_back(f);
    }
    t += 0.15;
    e.on_packets(p, t);
  };
  for (int k = 0; k < 10; ++k) burst(1152, 5);
  EXPECT_NEAR(e.capacity() / kLink, 1.0, 0.05);
  EXPECT_NEAR(e.payload_share(), 1152.0 / 1200.0, 0.01);
  EXPECT_NEAR(e.estimate(t).bandwidth_Bps / (kLink * 1152.0 / 1200.0), 1.0, 0.06);
  for (int k = 0; k < 20; ++k) burst(52, 40);
  EXPECT_NEAR(e.capacity() / kLink, 1.0, 0.05);
  EXPECT_NEAR(e.payload_share(), 0.52, 0.01);
  EXPECT_NEAR(e.estimate(t).bandwidth_Bps / (kLink * 0.52), 1.0, 0.06);
}
