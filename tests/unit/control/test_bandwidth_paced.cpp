// SPDX-License-Identifier: LGPL-2.1-or-later
// The bandwidth estimator behind rtpbalancepay's pacer on a slow link: the
// pacer spreads a frame at 2.5 x the estimate in runs of a few packets, send
// gaps of 4-50 ms inside one frame at 15-60 kB/s, and a frame faster than
// the link builds a queue of its own that drains before the next.  Cut into
// groups at every such gap, the frame's own queue read as a growing delay
// (overuse decreases to 0.4 of the link) and a receiver's batched read as
// compressed bursts in a row (a "wider link" of 16x), both seen in
// test_rate_change; control/packet_groups.h joins the queued packets of a
// frame into one group.  Simulated (tests/unit/control/link_sim.h): 580-byte
// packets, frames that fill the link (request-paced at 150 ms, as the
// rate_change test's), reports cut before a frame's last packet, with an
// idle and a busy receiver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "control/pacer.h"
#include "tests/unit/control/link_sim.h"

using namespace balance;

namespace {

struct PacedRun {
  std::vector<double> ratio;  // planned / link, per frame
  uint64_t overuses = 0;
};

PacedRun run(double link_Bps, double start_factor, double busy_hz, double busy_s, bool cut_last, unsigned seed) {
  BandwidthConfig bc;
  bc.start_bandwidth_Bps = start_factor * link_Bps;
  BandwidthEstimator e(bc);
  linksim::Link link;
  link.capacity = link_Bps;
  link.busy_hz = busy_hz;
  link.busy_s = busy_s;
  link.rng.seed(seed);
  Pacer pacer;
  linksim::Session s(e, link, 0.150);
  s.pacer = &pacer;
  s.packet_bytes = 580;
  s.cut_last = cut_last;
  // Frames that fill 0.8 of the interval at the estimate (the controller's
  // budget: the latency target less the time the request took).
  for (int f = 0; f < 70; ++f) s.send(0.8 * 0.150 * e.bandwidth(f * 0.150));
  PacedRun r;
  for (const linksim::Frame &f : s.frames()) r.ratio.push_back(f.planned / f.capacity);
  r.overuses = e.overuse_events();
  return r;
}

}  // namespace

// The estimate from a start 4x off: from 1 s on within 0.5 .. 2 of the link
// (from 2 s on for a start 4x too high: the simulated source sends a frame
// every 150 ms whatever arrives, and the frames planned before the first
// report hold 1.5 s of the link, which the drain floor of 0.1 lets go first,
// docs/design/bandwidth-estimation.md 7.5), from 4 s on within 30 %.  (A start so low
// that every frame is a single packet, under 0.6 kB at 15 kB/s x 0.25,
// measures nothing and stays at the start value: no dispersion without a
// second packet, docs/design/bandwidth-estimation.md 7.2.)
TEST(BandwidthPaced, SlowLinkEstimateStaysNearIt) {
  for (double c : {15e3, 60e3}) {
    for (double start : {0.25, 4.0}) {
      if (c * start * 0.8 * 0.150 < 2 * 580) continue;
      for (bool cut : {false, true}) {
        for (unsigned seed = 1; seed <= 3; ++seed) {
          const PacedRun r = run(c, start, 0.0, 0.0, cut, seed);
          const int from = start > 1.0 ? 14 : 7;
          const auto lo1 = *std::min_element(r.ratio.begin() + from, r.ratio.end());
          const auto hi1 = *std::max_element(r.ratio.begin() + from, r.ratio.end());
          const auto lo4 = *std::min_element(r.ratio.begin() + 27, r.ratio.end());
          const auto hi4 = *std::max_element(r.ratio.begin() + 27, r.ratio.end());
          std::printf(
              "%.0f kB/s start %.2fx%s seed %u: estimate / link from %d s %.2f .. %.2f, from 4 s %.2f .. %.2f, %llu "
              "overuses\n",
              c / 1e3, start, cut ? " cut reports" : "", seed, from / 7, lo1, hi1, lo4, hi4,
              static_cast<unsigned long long>(r.overuses));
          EXPECT_GE(lo1, 0.5) << c << " " << start << " " << cut << " " << seed;
          EXPECT_LE(hi1, 2.0) << c << " " << start << " " << cut << " " << seed;
          EXPECT_GE(lo4, 0.7) << c << " " << start << " " << cut << " " << seed;
          EXPECT_LE(hi4, 1.3) << c << " " << start << " " << cut << " " << seed;
        }
      }
    }
  }
}

TEST(BandwidthPaced, BusyReceiverNeitherCollapsesNorInflates) {
  // Stalls of up to 30 ms ten times a second (a renderer on the receiver's cores).
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const PacedRun r = run(60e3, 1.0, 10.0, 0.030, true, seed);
    std::vector<double> v(r.ratio.begin() + 14, r.ratio.end());
    const double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    std::printf("60 kB/s busy receiver seed %u: estimate / link from 2 s %.2f .. %.2f, median %.2f\n", seed, lo, hi,
                v[v.size() / 2]);
    EXPECT_GE(lo, 0.5) << seed;
    EXPECT_LE(hi, 2.0) << seed;
    EXPECT_NEAR(v[v.size() / 2], 1.0, 0.3) << seed;
  }
}
