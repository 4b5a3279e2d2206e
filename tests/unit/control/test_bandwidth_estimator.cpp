// Bandwidth / latency estimation from packet feedback, lateness and RTCP.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "control/bandwidth_estimator.h"

using namespace balance;

namespace {

// A frame of `bytes` sent as one burst of 1200-byte packets at time t over a
// bottleneck of `rate` bytes/s with 20 ms one-way delay; the receiver clock
// is offset by 1000 s (clocks need not agree).
std::vector<PacketFeedback> burst(double t, double bytes, double rate, double loss = 0.0,
                                  unsigned seed = 1) {
  std::vector<PacketFeedback> p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  double sent = 0;
  for (int i = 0; sent < bytes; ++i) {
    PacketFeedback f;
    f.bytes = 1200;
    f.send_s = t + i * 1e-6;
    sent += f.bytes;
    f.recv_s = 1000.0 + t + 0.020 + sent / rate;
    f.lost = u(rng) < loss;
    p.push_back(f);
  }
  return p;
}

}  // namespace

TEST(BandwidthEstimator, StartValueUntilFeedback) {
  BandwidthConfig c;
  c.start_bandwidth_Bps = 3e6;
  c.start_latency_s = 0.012;
  BandwidthEstimator e(c);
  EXPECT_EQ(e.bandwidth(0.0), 3e6);
  EXPECT_EQ(e.latency(0.0), 0.012);
  EXPECT_EQ(e.confidence(0.0), 0.0);
  e.set_start_bandwidth(5e6);
  EXPECT_EQ(e.bandwidth(100.0), 5e6);
}

TEST(BandwidthEstimator, PacketTrainsMeasureTheBottleneck) {
  BandwidthEstimator e;
  for (int f = 0; f < 5; ++f) e.on_packets(burst(f * 0.1, 200000, 16e6), f * 0.1 + 0.05);
  EXPECT_NEAR(e.bandwidth(0.5), 16e6, 0.02 * 16e6);
  EXPECT_EQ(e.confidence(0.5), 1.0);
}

TEST(BandwidthEstimator, FollowsStepChangesWithinThreeFrames) {
  BandwidthEstimator e;
  double t = 0;
  for (int f = 0; f < 6; ++f, t += 0.1) e.on_packets(burst(t, 300000, 64e6), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 64e6, 0.02 * 64e6);
  int frames = 0;
  while (std::fabs(e.bandwidth(t) - 2e6) > 0.05 * 2e6 && frames < 10) {
    e.on_packets(burst(t, 100000, 2e6), t + 0.05);
    t += 0.1;
    ++frames;
  }
  EXPECT_LE(frames, 1);  // down at once
  frames = 0;
  while (std::fabs(e.bandwidth(t) - 16e6) > 0.05 * 16e6 && frames < 10) {
    e.on_packets(burst(t, 100000, 16e6), t + 0.05);
    t += 0.1;
    ++frames;
  }
  EXPECT_LE(frames, 3);  // up by majority
  for (int f = 0; f < 5; ++f, t += 0.1) e.on_packets(burst(t, 100000, 16e6), t + 0.05);
  // A single high outlier does not move the estimate; a low one does, for
  // as long as it is the latest sample.
  e.on_packets(burst(t, 100000, 500e6), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 16e6, 0.05 * 16e6);
  e.on_packets(burst(t + 0.1, 100000, 4e6), t + 0.15);
  EXPECT_NEAR(e.bandwidth(t + 0.15), 4e6, 0.05 * 4e6);
  e.on_packets(burst(t + 0.2, 100000, 16e6), t + 0.25);
  EXPECT_NEAR(e.bandwidth(t + 0.25), 16e6, 0.05 * 16e6);
}

TEST(BandwidthEstimator, IdleGapsAndPacedSendersDoNotUnderestimate) {
  BandwidthEstimator e;
  // Two frames in one report, 50 ms apart.
  std::vector<PacketFeedback> two = burst(0.0, 100000, 8e6);
  for (const auto& p : burst(0.05, 100000, 8e6)) two.push_back(p);
  for (int i = 0; i < 3; ++i) e.on_packets(two, 0.1 + i * 0.1);
  EXPECT_NEAR(e.bandwidth(0.4), 8e6, 0.05 * 8e6);
  // A sender pacing at 1 MB/s over an 8 MB/s link: application limited,
  // the samples are lower bounds and leave the estimate alone.
  for (int f = 0; f < 5; ++f) {
    std::vector<PacketFeedback> paced;
    for (int i = 0; i < 20; ++i) {
      PacketFeedback p;
      p.bytes = 1000;
      p.send_s = 1.0 + f + i * 0.001;  // 1 MB/s, 1 ms apart (< train gap)
      p.recv_s = 500.0 + p.send_s + 0.01 + 1000 / 8e6;
      paced.push_back(p);
    }
    e.on_packets(paced, 1.1 + f);
  }
  EXPECT_NEAR(e.bandwidth(6.0), 8e6, 0.05 * 8e6);
}

TEST(BandwidthEstimator, SurvivesLoss) {
  BandwidthEstimator e;
  double t = 0;
  for (int f = 0; f < 5; ++f, t += 0.1) e.on_packets(burst(t, 200000, 16e6), t + 0.05);
  // 5 % random loss: estimate stays.
  for (int f = 0; f < 10; ++f, t += 0.1) e.on_packets(burst(t, 200000, 16e6, 0.05, f), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 16e6, 0.1 * 16e6);
  // Heavy loss: the estimate drops, but stays positive.
  for (int f = 0; f < 5; ++f, t += 0.1)
    e.on_packets(burst(t, 200000, 16e6, 0.5, 100 + f), t + 0.05);
  EXPECT_LT(e.bandwidth(t), 16e6);
  EXPECT_GT(e.bandwidth(t), 1e6);
  // Everything lost, many times over: falls, never below the floor.
  for (int f = 0; f < 200; ++f, t += 0.1) e.on_packets(burst(t, 50000, 16e6, 1.0), t + 0.05);
  EXPECT_GE(e.bandwidth(t), 100.0);
  EXPECT_TRUE(std::isfinite(e.bandwidth(t)));
  // And recovers when packets arrive again.
  for (int f = 0; f < 5; ++f, t += 0.1) e.on_packets(burst(t, 200000, 16e6), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 16e6, 0.05 * 16e6);
}

TEST(BandwidthEstimator, SilenceHoldsThenDecaysSlowlyToTheStartValue) {
  BandwidthConfig c;
  c.start_bandwidth_Bps = 2e6;
  BandwidthEstimator e(c);
  for (int f = 0; f < 5; ++f) e.on_packets(burst(f * 0.1, 400000, 64e6), f * 0.1 + 0.05);
  const double t = 0.45;
  EXPECT_NEAR(e.bandwidth(t + 1.0), 64e6, 0.02 * 64e6);  // held
  const double b5 = e.bandwidth(t + 5.0);
  EXPECT_LT(b5, 64e6);
  // Slowly: 3 s past the hold with tau = 20 s keeps 86 % of the way (in log).
  EXPECT_NEAR(e.confidence(t + 5.0), std::exp(-3.0 / 20.0), 1e-9);
  EXPECT_NEAR(std::log(b5), 0.86071 * std::log(64e6) + 0.13929 * std::log(2e6), 0.02);
  EXPECT_NEAR(e.bandwidth(t + 1000.0), 2e6, 0.01 * 2e6);
  EXPECT_NEAR(e.confidence(t + 1000.0), 0.0, 1e-9);
  // Clock going backwards or NaN: still a finite positive value.
  EXPECT_GT(e.bandwidth(-50.0), 0.0);
  EXPECT_GT(e.bandwidth(std::nan("")), 0.0);
}

TEST(BandwidthEstimator, LatenessOfBuffersOfKnownSize) {
  BandwidthConfig c;
  c.start_latency_s = 0.01;
  BandwidthEstimator e(c);
  // 100 kB buffers taking 10 ms latency + 25 ms transfer: 4 MB/s.
  for (int i = 0; i < 5; ++i) e.on_lateness(100000, i * 0.1, i * 0.1 + 0.035, i * 0.1 + 0.04);
  EXPECT_NEAR(e.bandwidth(0.5), 4e6, 0.01 * 4e6);
  // Arrival before send + latency: only a lower bound (no crash, no zero).
  e.on_lateness(1000, 1.0, 1.0, 1.0);
  EXPECT_GT(e.bandwidth(1.0), 0.0);
  e.on_lateness(std::nan(""), 1.0, 2.0, 2.0);
  e.on_lateness(0, 1.0, 2.0, 2.0);
  EXPECT_NEAR(e.bandwidth(2.0), e.bandwidth(1.0), 1e-6 * e.bandwidth(1.0));
}

TEST(BandwidthEstimator, RtcpRoundTripAndLoss) {
  BandwidthEstimator e;
  e.on_rtcp(0.040, 0.0, 0.0);
  EXPECT_NEAR(e.latency(0.0), 0.020, 1e-12);
  for (int i = 0; i < 100; ++i) e.on_rtcp(0.100, 0.0, 0.01 * i);
  EXPECT_NEAR(e.latency(1.0), 0.050, 1e-4);
  e.on_rtcp(-1.0, 0.0, 1.0);  // ignored
  e.on_rtcp(std::nan(""), std::nan(""), 1.0);
  EXPECT_NEAR(e.latency(1.0), 0.050, 1e-4);
  const double before = e.bandwidth(1.0);
  for (int i = 0; i < 5; ++i) e.on_rtcp(0.1, 0.4, 1.0 + i);
  EXPECT_LT(e.bandwidth(5.0), before);
  EXPECT_GT(e.bandwidth(5.0), 0.0);
}

TEST(BandwidthEstimator, ExtremeValuesStayFinite) {
  const double inf = std::numeric_limits<double>::infinity();
  BandwidthConfig c;
  c.start_bandwidth_Bps = 0.0;
  BandwidthEstimator zero(c);
  EXPECT_GE(zero.bandwidth(0), 100.0);
  c.start_bandwidth_Bps = inf;
  BandwidthEstimator unlimited(c);
  EXPECT_TRUE(std::isfinite(unlimited.bandwidth(0)));
  c.start_bandwidth_Bps = std::nan("");
  BandwidthEstimator unknown(c);
  EXPECT_GT(unknown.bandwidth(0), 0.0);
  // Feedback of a huge link (everything within the clock resolution) and a
  // near-dead one (100 B/s).
  BandwidthEstimator e;
  for (int f = 0; f < 5; ++f) e.on_packets(burst(f, 100000, 1e15), f + 0.5);
  EXPECT_TRUE(std::isfinite(e.bandwidth(5)));
  EXPECT_GT(e.bandwidth(5), 1e8);
  BandwidthEstimator slow;
  for (int f = 0; f < 5; ++f) slow.on_packets(burst(f * 100.0, 3000, 100.0), f * 100.0 + 50);
  EXPECT_NEAR(slow.bandwidth(450), 100.0, 5.0);
  // Garbage packets.
  std::vector<PacketFeedback> junk(3);
  junk[0].send_s = std::nan("");
  junk[1].recv_s = inf;
  e.on_packets(junk, 6);
  e.on_packets(nullptr, 5, 6);
  EXPECT_TRUE(std::isfinite(e.bandwidth(6)));
}
