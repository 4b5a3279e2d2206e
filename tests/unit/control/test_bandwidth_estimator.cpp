// SPDX-License-Identifier: LGPL-2.1-or-later
// Bandwidth / latency estimation from packet feedback, lateness and RTCP.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "tests/unit/control/link_sim.h"

using namespace balance;

namespace {

// A frame of `bytes` sent as one burst of 1200-byte packets at time t over a
// bottleneck of `rate` bytes/s with 20 ms one-way delay; the receiver clock
// is offset by 1000 s (clocks need not agree).
std::vector<PacketFeedback> burst(double t, double bytes, double rate, double loss = 0.0, unsigned seed = 1) {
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

// A frame of `packets` packets of `packet` bytes sent at t0 (10 us apart)
// through a token bucket of `bucket` bytes, full at t0, in front of a link of
// `rate` (tc tbf): what the bucket holds passes at once, the rest at the rate.
// Receive times on TWCC's 250 us grid; *last gets the last true arrival.
std::vector<PacketFeedback> tbf_frame(double t0, int packets, double packet, double bucket, double rate, double *last) {
  const double grid = 250e-6;
  std::vector<PacketFeedback> pk;
  double sent = 0.0;
  for (int k = 0; k < packets; ++k) {
    PacketFeedback p;
    p.bytes = static_cast<uint32_t>(packet);
    p.send_s = t0 + 10e-6 * k;
    sent += packet;
    const double arrival = t0 + 0.002 + std::max(0.0, sent - bucket) / rate;
    p.recv_s = 100.0 + grid * std::floor(arrival / grid);
    *last = arrival;
    pk.push_back(p);
  }
  return pk;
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

// A token bucket in front of a slow link (tc tbf rate 0.3 MB/s, burst 1180 B,
// as eval-bench's netns link): the first two packets of every frame pass at
// once on the bucket's tokens, the rest at the rate.  The burst says nothing
// of the rate, so the estimate is the rate (before: 7/6 of it for 8-packet
// frames).
TEST(BandwidthEstimator, ATokenBucketBurstIsNotTheRate) {
  const double rate = 300000.0;
  BandwidthEstimator e;
  for (int f = 0; f < 30; ++f) {
    double last = 0.0;
    const auto pk = tbf_frame(0.05 * f, 8, 590.0, 1180.0, rate, &last);
    e.on_packets(pk, last + 0.002);
  }
  EXPECT_NEAR(e.bandwidth(2.0), rate, 0.05 * rate);
}

// The same bucket in front of a fast link (tbf rate 9.6 MB/s, burst 1928 B):
// a packet takes 61 us, so the 250 us tick cannot tell the burst from the
// pace.  The first tick is left out as a whole (before: (22 - 1) / (22 - 3.3)
// = 1.12 of the rate for 22-packet frames).  Frames start at random phases of
// the tick, as real ones do.
TEST(BandwidthEstimator, ATokenBucketBurstOnAFastLinkIsNotTheRate) {
  const double rate = 9.6e6;
  BandwidthEstimator e;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> phase(0.0, 250e-6);
  for (int f = 0; f < 60; ++f) {
    double last = 0.0;
    const auto pk = tbf_frame(0.05 * f + phase(rng), 22, 590.0, 1928.0, rate, &last);
    e.on_packets(pk, last + 0.002);
  }
  EXPECT_NEAR(e.bandwidth(3.0), rate, 0.06 * rate);
}

// A stream that starts far off: its first burst behind a full token bucket
// reads twice the link, the bursts after it the link itself.  Then its source
// holds it below the link (single packets at 0.9 of it, no queue: the probe's
// case).  The probe may go back to the capacity's peak only as a full window
// measured it, not to the first sample alone: remembered from that, a stream
// at 0.9 of a 60 kB/s tbf link probed to 1.45 times the link for seconds
// (before, here: 1.35, 1.5 times what it delivered).
TEST(BandwidthEstimator, AProbeDoesNotReturnToTheFirstSampleAlone) {
  const double rate = 60000.0;
  BandwidthEstimator e;
  double last = 0.0;
  e.on_packets(tbf_frame(0.0, 3, 1200.0, 3000.0, rate, &last), last + 0.002);
  ASSERT_GT(e.capacity(), 1.8 * rate);  // the first sample, as tbf makes it
  double t = 0.25;
  for (int f = 0; f < 10; ++f, t += 0.25) e.on_packets(burst(t, 12000, rate), t + 0.25);
  ASSERT_NEAR(e.capacity(), rate, 0.05 * rate);
  const double gap = 1100.0 / (0.9 * rate);
  double worst_high = 0.0, worst_low = 1e30;
  for (int k = 0; t < 9.0; ++k, t += gap) {
    PacketFeedback p;
    p.bytes = 1100;
    p.send_s = t;
    p.recv_s = 1000.0 + t + 0.020 + 1100.0 / rate;
    e.on_packets(&p, 1, t + 0.022);
    if (t > 4.0) {
      worst_high = std::max(worst_high, e.bandwidth(t + 0.022) / rate);
      worst_low = std::min(worst_low, e.bandwidth(t + 0.022) / rate);
    }
  }
  EXPECT_LE(worst_high, 1.1);
  EXPECT_GE(worst_low, 0.85);
}

// A stream held below a 60 kB/s tc tbf link by its source (a loaded
// renderer): its bucket of two packets refills between frames, and the pairs
// of the frames pass it as the sender spaced them, 0.7 ms apart, 30 times the
// link.  Three in a row are no wider link (before: the capacity restarted at
// 1.7 MB/s, and the next frame planned at it queued for 0.4 s); larger
// bursts still are (FollowsStepChangesWithinThreeFrames).
TEST(BandwidthEstimator, PairsThroughAFullTokenBucketAreNoWiderLink) {
  const double rate = 60000.0;
  BandwidthEstimator e;
  double t = 0.0;
  for (int f = 0; f < 8; ++f, t += 0.25) e.on_packets(burst(t, 12000, rate), t + 0.25);
  ASSERT_NEAR(e.capacity(), rate, 0.05 * rate);
  for (int f = 0; f < 10; ++f, t += 0.05) {
    std::vector<PacketFeedback> pair(2);
    for (int k = 0; k < 2; ++k) {
      pair[k].bytes = 670;
      pair[k].send_s = t + 0.0007 * k;
      pair[k].recv_s = 1000.0 + 250e-6 * std::floor((t + 0.020 + 0.0007 * k) / 250e-6);
    }
    e.on_packets(pair, t + 0.022);
    EXPECT_LE(e.capacity(), 1.1 * rate) << "pair " << f;
  }
}

// The first report of a stream started at a quarter of a 15 MB/s link holds
// only a pair of small packets whose second one the receiver stamped 3.2 ms
// late.  It is no first sample: as one it made the capacity 85 kB/s, and the
// 5 kB frames after it, read within a tick where that capacity said 60 ms,
// looked like batched reads and gave no sample (eval-bench, real heads over
// netns with feedback: the estimate at 0.03-0.1 of the link for 0.5 s).
TEST(BandwidthEstimator, APairIsNoFirstSample) {
  const double rate = 15e6;
  BandwidthConfig c;
  c.start_bandwidth_Bps = 0.25 * rate;
  BandwidthEstimator e(c);
  std::vector<PacketFeedback> pair(2);
  for (int k = 0; k < 2; ++k) {
    pair[k].bytes = 138;
    pair[k].send_s = 1e-4 * k;
    pair[k].recv_s = 1000.0 + 0.002 + 0.0032 * k;
  }
  e.on_packets(pair, 0.01);
  EXPECT_GE(e.bandwidth(0.01), 0.2 * rate);
  double t = 0.04;
  for (int f = 0; f < 5; ++f, t += 0.04) {
    e.on_packets(burst(t, 4800, rate), t + 0.025);
    EXPECT_GE(e.bandwidth(t + 0.025), 0.2 * rate) << "frame " << f;
  }
}

TEST(BandwidthEstimator, FollowsStepChangesWithinThreeFrames) {
  BandwidthEstimator e;
  double t = 0;
  for (int f = 0; f < 6; ++f, t += 0.1) e.on_packets(burst(t, 300000, 64e6), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 64e6, 0.02 * 64e6);
  // Down: the first report of the narrower link is overuse (its burst ran
  // 48 ms late), a multiplicative decrease to 0.85 of what it delivered; the
  // next normal report returns to the measured rate.
  e.on_packets(burst(t, 100000, 2e6), t + 0.05);
  t += 0.1;
  EXPECT_EQ(e.overuse_events(), 1u);
  EXPECT_LE(e.bandwidth(t), 2e6);
  EXPECT_GE(e.bandwidth(t), 0.84 * 2e6);
  e.on_packets(burst(t, 100000, 2e6), t + 0.05);
  t += 0.1;
  EXPECT_NEAR(e.bandwidth(t), 2e6, 0.05 * 2e6);
  int frames = 0;
  while (std::fabs(e.bandwidth(t) - 16e6) > 0.05 * 16e6 && frames < 10) {
    e.on_packets(burst(t, 100000, 16e6), t + 0.05);
    t += 0.1;
    ++frames;
  }
  EXPECT_LE(frames, 3);  // up by majority
  for (int f = 0; f < 5; ++f, t += 0.1) e.on_packets(burst(t, 100000, 16e6), t + 0.05);
  // A single high outlier does not move the estimate; a low one is followed
  // at once (a frame planned above the link's rate is late, one planned
  // below only a little coarser), and the majority restores it.
  e.on_packets(burst(t, 100000, 500e6), t + 0.05);
  EXPECT_NEAR(e.bandwidth(t), 16e6, 0.05 * 16e6);
  e.on_packets(burst(t + 0.1, 100000, 4e6), t + 0.15);
  EXPECT_LE(e.bandwidth(t + 0.15), 4e6);
  EXPECT_GE(e.bandwidth(t + 0.15), 0.84 * 4e6);
  t += 0.2;
  frames = 0;
  while (std::fabs(e.bandwidth(t) - 16e6) > 0.05 * 16e6 && frames < 10) {
    e.on_packets(burst(t, 100000, 16e6), t + 0.05);
    t += 0.1;
    ++frames;
  }
  EXPECT_LE(frames, 3);
}

TEST(BandwidthEstimator, IdleGapsAndPacedSendersDoNotUnderestimate) {
  BandwidthEstimator e;
  // Two frames in one report, 50 ms apart.
  std::vector<PacketFeedback> two = burst(0.0, 100000, 8e6);
  for (const auto &p : burst(0.05, 100000, 8e6)) two.push_back(p);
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
  for (int f = 0; f < 5; ++f, t += 0.1) e.on_packets(burst(t, 200000, 16e6, 0.5, 100 + f), t + 0.05);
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

// TCP_INFO-like transport reports: only backlogged (not application-limited)
// delivery-rate samples measure the link; the backlog drains through the rate.
TEST(BandwidthEstimator, TransportReportsOfABackloggedSender) {
  BandwidthEstimator e;  // starts at 2 MB/s
  TransportReport r;
  r.min_rtt_s = 0.010;
  for (int i = 0; i < 5; ++i) {
    r.delivery_rate_Bps = 1e6 * (1.0 + 0.01 * (i - 2));
    r.app_limited = false;
    e.on_transport(r, 0.05 * i);
  }
  EXPECT_NEAR(e.bandwidth(0.25), 1e6, 0.011e6);
  EXPECT_NEAR(e.latency(0.25), 0.005, 1e-12);  // half the least round trip
  EXPECT_EQ(e.confidence(0.25), 1.0);
  // The head of a burst through a token bucket: application-limited, far too
  // high, and ignored.
  r.delivery_rate_Bps = 3e7;
  r.app_limited = true;
  for (int i = 0; i < 10; ++i) e.on_transport(r, 0.3 + 0.01 * i);
  EXPECT_NEAR(e.bandwidth(0.4), 1e6, 0.011e6);
  // A report without a new sample only refreshes the backlog.
  r.delivery_rate_Bps = 0.0;
  r.app_limited = false;
  e.on_transport(r, 0.5);
  EXPECT_NEAR(e.bandwidth(0.5), 1e6, 0.011e6);
}

// A stream that fits the link is measured by nothing: an estimate pulled
// down (a slow receiver) drifts back towards the start value as in silence.
TEST(BandwidthEstimator, ApplicationLimitedTransportReportsAreSilence) {
  BandwidthConfig c;
  c.start_bandwidth_Bps = 2e6;
  BandwidthEstimator e(c);
  TransportReport r;
  r.app_limited = false;
  r.delivery_rate_Bps = 5e5;
  for (int i = 0; i < 5; ++i) e.on_transport(r, 0.05 * i);
  EXPECT_NEAR(e.bandwidth(0.3), 5e5, 1.0);
  r.app_limited = true;
  r.delivery_rate_Bps = 6e5;
  for (int i = 0; i < 100; ++i) e.on_transport(r, 0.3 + 0.1 * i);
  EXPECT_NEAR(e.bandwidth(2.0), 5e5, 1.0);  // held through hold_s
  EXPECT_GT(e.bandwidth(10.0), 5e5 * 1.1);  // then drifting up
  EXPECT_LT(e.bandwidth(10.0), 2e6);
  EXPECT_LT(e.confidence(10.0), 1.0);
}

TEST(BandwidthEstimator, TransportBacklogIsAStandingQueue) {
  BandwidthEstimator e;
  TransportReport r;
  r.min_rtt_s = 0.020;
  r.delivery_rate_Bps = 1e6;
  r.app_limited = false;
  for (int i = 0; i < 5; ++i) e.on_transport(r, 0.05 * i);
  // 270 kB not yet acknowledged at 1 MB/s: 20 ms of it is the pipe, 250 ms a
  // queue; over the 0.5 s drain horizon half the rate is left for new frames.
  r.delivery_rate_Bps = 0.0;
  r.backlog_bytes = 270000;
  e.on_transport(r, 0.3);
  EXPECT_NEAR(e.transport_queue(0.3), 0.25, 1e-9);
  EXPECT_NEAR(e.bandwidth(0.3), 0.5e6, 1e3);
  // Drained: the full rate again.  A backlog within the pipe is no queue.
  r.backlog_bytes = 15000;
  e.on_transport(r, 0.4);
  EXPECT_EQ(e.transport_queue(0.4), 0.0);
  EXPECT_NEAR(e.bandwidth(0.4), 1e6, 1e3);
  // A stall of minutes is bounded (a queue of at most the stream timeout).
  r.backlog_bytes = 1e12;
  e.on_transport(r, 0.5);
  EXPECT_LE(e.transport_queue(0.5), 2.0);
  EXPECT_GT(e.bandwidth(0.5), 0.0);
}

TEST(BandwidthEstimator, TransportRateDropFollowedWithinThreeReports) {
  BandwidthEstimator e;
  TransportReport r;
  r.app_limited = false;
  r.delivery_rate_Bps = 4e6;
  for (int i = 0; i < 5; ++i) e.on_transport(r, 0.05 * i);
  r.delivery_rate_Bps = 1e6;
  for (int i = 0; i < 3; ++i) e.on_transport(r, 0.3 + 0.05 * i);
  EXPECT_NEAR(e.bandwidth(0.4), 1e6, 1e3);
  // Garbage stays finite.
  r.delivery_rate_Bps = std::nan("");
  r.min_rtt_s = -1.0;
  r.backlog_bytes = std::nan("");
  e.on_transport(r, 0.5);
  EXPECT_NEAR(e.bandwidth(0.5), 1e6, 1e3);
  EXPECT_TRUE(std::isfinite(e.latency(0.5)));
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

// ---------------------------------------------------------------------------
// On a simulated bottleneck (link_sim.h): 250 us receive-time grid, receiver
// jitter and hiccups, a queue that builds when the sender exceeds the link.

namespace {

using linksim::Frame;
using linksim::Link;
using linksim::Session;

// The cpu-scale bandwidths of docs/results/evaluation.md (about 0.4, 3 and 12 MB/s at
// 256x150), and 4 and 20 MB/s.
const double kRates[] = {0.4e6, 3e6, 12e6, 4e6, 20e6};

// Frames "well below capacity": 256x150 frames as eval-bench sends them
// (3..14.5 kB), a quarter of the link at most, +-30 % from frame to frame.
double bursty_bytes(double capacity, std::mt19937 &rng) {
  const double mean = std::min(0.25 * capacity * 0.05, 14500.0);
  return mean * std::uniform_real_distribution<double>(0.7, 1.3)(rng);
}

struct Errors {
  double median = 0.0, worst = 0.0, within = 0.0;  // of planned / capacity - 1
};

Errors errors(const std::vector<Frame> &frames, size_t from) {
  std::vector<double> e;
  size_t ok = 0;
  for (size_t i = from; i < frames.size(); ++i) {
    const double x = frames[i].planned / frames[i].capacity - 1.0;
    e.push_back(x);
    if (std::fabs(x) <= 0.15) ++ok;
  }
  Errors r;
  std::vector<double> s = e;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  r.median = s[s.size() / 2];
  for (double x : e) r.worst = std::max(r.worst, std::fabs(x));
  r.within = static_cast<double>(ok) / e.size();
  return r;
}

}  // namespace

TEST(BandwidthEstimatorOnALink, SteadyStateWithinFifteenPercentBelowCapacity) {
  // Five runs per rate (frame sizes and link noise seeded apart); frames
  // 100..299 of each.
  for (double c : kRates) {
    std::vector<Frame> all;
    double worst_median = 0.0;
    uint64_t overuse = 0;
    for (unsigned run = 1; run <= 5; ++run) {
      BandwidthEstimator e;  // starts at 2 MB/s
      Link link;
      link.capacity = c;
      link.rng.seed(100 + run);
      Session s(e, link);
      std::mt19937 rng(run);
      for (int f = 0; f < 300; ++f) s.send(bursty_bytes(c, rng));
      const Errors r = errors(s.frames(), 100);
      EXPECT_LE(std::fabs(r.median), 0.15) << c << " run " << run;
      if (std::fabs(r.median) > std::fabs(worst_median)) worst_median = r.median;
      all.insert(all.end(), s.frames().begin() + 100, s.frames().end());
      overuse += e.overuse_events();
    }
    const Errors r = errors(all, 0);
    std::printf(
        "below capacity %5.1f MB/s (frames %.1f kB): median error %+.1f %% (worst run %+.1f %%), "
        "worst frame %.1f %%, %.1f %% of frames within 15 %%, %llu overuse events\n",
        c / 1e6, std::min(0.25 * c * 0.05, 14500.0) / 1e3, 100 * r.median, 100 * worst_median, 100 * r.worst,
        100 * r.within, static_cast<unsigned long long>(overuse));
    EXPECT_GE(r.within, 0.9) << c;
  }
}

TEST(BandwidthEstimatorOnALink, SteadyStateWithinFifteenPercentAtCapacity) {
  for (double c : kRates) {
    BandwidthEstimator e;
    Link link;
    link.capacity = c;
    Session s(e, link);
    for (int f = 0; f < 100; ++f) s.send_at_capacity();
    // (The frames sent before the first report came back were planned at the
    // 2 MB/s start value: at 0.4 MB/s they overflow the queue.)
    const uint64_t lost_at_start = link.lost;
    for (int f = 100; f < 300; ++f) s.send_at_capacity();
    const Errors r = errors(s.frames(), 100);
    double worst_queue = 0.0;
    for (size_t i = 100; i < s.frames().size(); ++i) worst_queue = std::max(worst_queue, s.frames()[i].queue_s);
    std::printf(
        "at capacity    %5.1f MB/s: median error %+.1f %%, worst %.1f %%, %.0f %% of frames within "
        "15 %%, worst queue %.1f ms, %llu lost, %llu overuse events\n",
        c / 1e6, 100 * r.median, 100 * r.worst, 100 * r.within, 1e3 * worst_queue,
        static_cast<unsigned long long>(link.lost - lost_at_start),
        static_cast<unsigned long long>(e.overuse_events()));
    EXPECT_LE(std::fabs(r.median), 0.15) << c;
    EXPECT_GE(r.within, 0.9) << c;
    EXPECT_EQ(link.lost, lost_at_start) << c;
    EXPECT_LT(worst_queue, 0.25 * 0.05) << c;  // no standing queue
  }
}

namespace {

// A drop to a quarter of the capacity at frame `drop`, frames at capacity.
struct DropResult {
  int in_flight = 0;           // frames planned before the first report about the drop
  int reports = -1;            // reports after that one until the estimate fits (0: that one)
  int frames_to_fit = -1;      // frames from the drop until one is planned within 15 % of the new rate
  int frames_to_latency = -1;  // ... until frames arrive within 2 intervals again
  double after = 0.0;          // median error over frames drop+40 ..
};

DropResult rate_drop(double c1, double c2, bool at_capacity) {
  const int drop = 100, n = 200;
  BandwidthConfig bc;
  bc.start_bandwidth_Bps = c1;
  BandwidthEstimator e(bc);
  Link link;
  link.capacity = c1;
  Session s(e, link);
  std::mt19937 rng(5);
  for (int f = 0; f < n; ++f) {
    if (f == drop) link.capacity = c2;
    if (at_capacity)
      s.send_at_capacity();
    else
      s.send(bursty_bytes(c1, rng));
  }
  const std::vector<Frame> &fr = s.frames();
  DropResult r;
  for (int f = drop; f < n; ++f) {
    if (fr[f].reports_before <= static_cast<size_t>(drop)) ++r.in_flight;
    const bool fits = fr[f].planned <= 1.15 * c2;
    if (fits && r.frames_to_fit < 0) r.frames_to_fit = f - drop;
    if (fits && r.reports < 0 && fr[f].reports_before > static_cast<size_t>(drop))
      r.reports = static_cast<int>(fr[f].reports_before) - drop - 1;
    if (r.frames_to_latency < 0 && fr[f].latency_s <= 2 * 0.05 + link.prop_s) r.frames_to_latency = f - drop;
  }
  r.after = errors(fr, drop + 40).median;
  return r;
}

}  // namespace

TEST(BandwidthEstimatorOnALink, RateDropFollowedWithinThreeReports) {
  // At capacity every frame fills the interval: the frames sent before the
  // first report of the narrower link came back (in flight: a frame there
  // takes 4 intervals) are planned at the old rate whatever the estimator
  // does; the bound is on the reports after that one.
  for (double c1 : {1.6e6, 12e6, 16e6}) {
    const DropResult r = rate_drop(c1, c1 / 4, true);
    std::printf(
        "at capacity %.1f -> %.1f MB/s: %d frames in flight, fits %d reports after the first "
        "about the drop (frame %d of the drop), frames within 2 intervals again from frame %d, "
        "then median error %+.1f %%\n",
        c1 / 1e6, c1 / 4e6, r.in_flight, r.reports, r.frames_to_fit, r.frames_to_latency, 100 * r.after);
    EXPECT_GE(r.reports, 0) << c1;
    EXPECT_LE(r.reports, 2) << c1;
    EXPECT_LE(r.frames_to_fit, r.in_flight + 2) << c1;
    EXPECT_LE(std::fabs(r.after), 0.15) << c1;
  }
  // Below capacity (bursty 256x150 frames) the frames fit the new rate
  // anyway; the estimate follows within 3 reports.
  for (double c1 : {4e6, 20e6}) {
    const DropResult r = rate_drop(c1, c1 / 4, false);
    std::printf(
        "below capacity %.1f -> %.1f MB/s: follows %d reports after the first about the drop, "
        "then median error %+.1f %%\n",
        c1 / 1e6, c1 / 4e6, r.reports, 100 * r.after);
    EXPECT_GE(r.reports, 0) << c1;
    EXPECT_LE(r.reports, 2) << c1;
    EXPECT_LE(std::fabs(r.after), 0.15) << c1;
  }
}

TEST(BandwidthEstimatorOnALink, StartGuessesFourTimesOffConverge) {
  for (double c : kRates) {
    for (double guess : {4.0, 0.25}) {
      for (bool at_capacity : {false, true}) {
        BandwidthConfig bc;
        bc.start_bandwidth_Bps = guess * c;
        BandwidthEstimator e(bc);
        Link link;
        link.capacity = c;
        Session s(e, link);
        std::mt19937 rng(9);
        for (int f = 0; f < 200; ++f) at_capacity ? s.send_at_capacity() : s.send(bursty_bytes(c, rng));
        // The first frame within 15 %, and how the rest keep to it.
        int first = -1;
        for (size_t f = 0; f < s.frames().size() && first < 0; ++f)
          if (std::fabs(s.frames()[f].planned / c - 1.0) <= 0.15) first = static_cast<int>(f);
        const Errors r = errors(s.frames(), 30);
        std::printf(
            "%5.1f MB/s, start %4.2fx, %s: first within 15 %% at frame %d; from frame 30 "
            "median error %+.1f %%, %.0f %% within 15 %%\n",
            c / 1e6, guess, at_capacity ? "at capacity   " : "below capacity", first, 100 * r.median, 100 * r.within);
        EXPECT_GE(first, 0) << c << " " << guess << " " << at_capacity;
        EXPECT_LE(first, 25) << c << " " << guess << " " << at_capacity;
        EXPECT_LE(std::fabs(r.median), 0.15) << c << " " << guess << " " << at_capacity;
      }
    }
  }
}

TEST(BandwidthEstimatorOnALink, DelayGradientFiresOnABuildingQueueBeforeLoss) {
  for (double c : {0.4e6, 4e6, 20e6}) {
    // An open-loop sender (its own rate, not the estimate's) at 90 % of the
    // link for 5 s: no queue, and no overuse; then 10 % above it, so that
    // the queue grows by 5 ms a frame and the drop-tail queue of 0.5 s
    // would overflow after 100 frames.
    BandwidthConfig bc;
    bc.start_bandwidth_Bps = c;
    BandwidthEstimator e(bc);
    Link link;
    link.capacity = c;
    Session s(e, link);
    const int over = 100;
    int fired = -1;
    for (int f = 0; f < over + 100 && fired < 0; ++f) {
      s.send((f < over ? 0.9 : 1.1) * c * 0.05);
      if (f < over) {
        EXPECT_EQ(e.overuse_events(), 0u) << c << " frame " << f;
      } else if (e.overuse_events() > 0) {
        fired = f;
      }
    }
    ASSERT_GE(fired, 0) << c;
    const Frame &at = s.frames()[fired];
    std::printf(
        "%5.1f MB/s, 10 %% over from frame %d: overuse at frame %d (queue %.0f ms, %llu packets lost "
        "before); estimate then %.2f of the link\n",
        c / 1e6, over, fired, 1e3 * at.queue_s, static_cast<unsigned long long>(at.lost_before),
        e.bandwidth(at.t + 0.05) / c);
    EXPECT_EQ(at.lost_before, 0u) << c;
    EXPECT_LT(at.queue_s, 0.25) << c;
    EXPECT_LE(e.bandwidth(at.t + 0.05), 0.9 * c) << c;
  }
}

TEST(BandwidthEstimatorOnALink, LossAndReorderingStayFinite) {
  const double c = 4e6;
  // 5 % random loss after the bottleneck, packets shuffled within reports,
  // one report in five swapped with the next: the estimate holds.
  {
    BandwidthEstimator e;
    Link link;
    link.capacity = c;
    link.random_loss = 0.05;
    Session s(e, link);
    s.swap_p = 0.2;
    s.mangle = [](std::vector<PacketFeedback> &p, std::mt19937 &rng) { std::shuffle(p.begin(), p.end(), rng); };
    std::mt19937 rng(4);
    for (int f = 0; f < 200; ++f) s.send(bursty_bytes(c, rng));
    const Errors r = errors(s.frames(), 50);
    std::printf("5 %% loss, reordered: median error %+.1f %%, worst %.1f %%\n", 100 * r.median, 100 * r.worst);
    EXPECT_LE(std::fabs(r.median), 0.15);
    for (const Frame &f : s.frames()) EXPECT_TRUE(std::isfinite(f.planned) && f.planned >= 100.0);
  }
  // 40 % loss (GCC's loss limit falls every 0.3 s), duplicated packets and
  // half the reports swapped; then the loss stops and the estimate recovers.
  {
    BandwidthEstimator e;
    Link link;
    link.capacity = c;
    link.random_loss = 0.4;
    Session s(e, link);
    s.swap_p = 0.5;
    s.mangle = [](std::vector<PacketFeedback> &p, std::mt19937 &rng) {
      if (!p.empty()) p.push_back(p[rng() % p.size()]);
      std::shuffle(p.begin(), p.end(), rng);
    };
    std::mt19937 rng(6);
    for (int f = 0; f < 100; ++f) s.send(bursty_bytes(c, rng));
    const double lossy = e.bandwidth(5.0);
    EXPECT_TRUE(std::isfinite(lossy));
    EXPECT_GE(lossy, 100.0);
    EXPECT_LT(lossy, 0.5 * c);
    link.random_loss = 0.0;
    s.mangle = nullptr;
    s.swap_p = 0.0;
    for (int f = 0; f < 60; ++f) s.send(bursty_bytes(c, rng));
    const Errors r = errors(s.frames(), 130);
    std::printf("40 %% loss: estimate %.3g B/s; after it stops: median error %+.1f %%\n", lossy, 100 * r.median);
    EXPECT_LE(std::fabs(r.median), 0.15);
    for (const Frame &f : s.frames()) EXPECT_TRUE(std::isfinite(f.planned) && f.planned >= 100.0);
  }
  // A receiver clock gone wrong: one packet in every report 10 s early.  The
  // numbers stay finite and positive, and once the clock is right again the
  // estimate and the latency come back (the base delay needs two groups to
  // fall, the delay trend restarts at a jump).
  {
    BandwidthEstimator e;
    Link link;
    link.capacity = c;
    Session s(e, link);
    s.mangle = [](std::vector<PacketFeedback> &p, std::mt19937 &rng) {
      if (!p.empty()) p[rng() % p.size()].recv_s -= 10.0;
    };
    std::mt19937 rng(8);
    for (int f = 0; f < 60; ++f) s.send(bursty_bytes(c, rng));
    for (const Frame &f : s.frames()) EXPECT_TRUE(std::isfinite(f.planned) && f.planned >= 100.0);
    EXPECT_TRUE(std::isfinite(e.latency(3.0)) && e.latency(3.0) >= 0.0);
    s.mangle = nullptr;
    for (int f = 0; f < 60; ++f) s.send(bursty_bytes(c, rng));
    const Errors r = errors(s.frames(), 90);
    std::printf("corrupt receive times: then median error %+.1f %%, latency %.1f ms\n", 100 * r.median,
                1e3 * e.latency(6.0));
    EXPECT_LE(std::fabs(r.median), 0.15);
    EXPECT_LT(e.latency(6.0), 0.02);
  }
}
