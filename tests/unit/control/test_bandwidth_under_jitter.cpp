// SPDX-License-Identifier: LGPL-2.1-or-later
// The bandwidth estimate on a simulated link (link_sim.h) whose receiver is
// busy: stalls that delay and batch its receive times.  Bounds on planned /
// link: at capacity, from 1.5 s on (a start 4x too high fills the 0.5 s
// queue, which drains first) at most 5 % of the frames outside 0.5..2 and
// none below 0.25, and each second's
// median within 30 % from 4 s on; an application-limited stream on a wide
// link, each second's median within 30 % and, with an idle receiver, every
// frame at least the stream's own rate.  The heavily loaded receiver is
// printed, not bounded: it still collapses at times
// (docs/results/bandwidth.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "tests/unit/control/link_sim.h"

using namespace balance;
using linksim::Frame;
using linksim::Link;
using linksim::Session;

namespace {

constexpr double kInterval = 0.05;  // 20 frames a second
constexpr int kFrames = 200;        // 10 s

struct Busy {
  double hz, max_s;
};
// Idle; a renderer sharing the receiver's cores (stalls of up to 30 ms ten
// times a second); a heavily loaded one (up to 60 ms, 15 a second).
const Busy kBusy[] = {{0.0, 0.0}, {10.0, 0.030}, {15.0, 0.060}};
bool bounded(const Busy &b) { return b.max_s <= 0.030; }

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// planned / link per frame.
std::vector<double> ratios(const std::vector<Frame> &frames) {
  std::vector<double> r;
  for (const Frame &f : frames) r.push_back(f.planned / f.capacity);
  return r;
}

void print_seconds(const char *what, const std::vector<double> &r) {
  std::printf("%-44s", what);
  for (size_t s = 0; s * 20 < r.size(); ++s)
    std::printf(" %.2f", median(std::vector<double>(r.begin() + s * 20, r.begin() + std::min(r.size(), s * 20 + 20))));
  std::printf("  range after 1 s %.2f..%.2f\n", *std::min_element(r.begin() + 20, r.end()),
              *std::max_element(r.begin() + 20, r.end()));
}

std::vector<double> run_at_capacity(double link_Bps, double start_factor, const Busy &busy, unsigned seed) {
  BandwidthConfig bc;
  bc.start_bandwidth_Bps = start_factor * link_Bps;
  BandwidthEstimator e(bc);
  Link link;
  link.capacity = link_Bps;
  link.busy_hz = busy.hz;
  link.busy_s = busy.max_s;
  link.rng.seed(seed);
  Session s(e, link, kInterval);
  for (int f = 0; f < kFrames; ++f) s.send_at_capacity();
  return ratios(s.frames());
}

}  // namespace

TEST(BandwidthUnderJitter, AtCapacityStartedFourTimesTooHigh) {
  for (double c : {60e3, 300e3, 2e6}) {
    for (const Busy &b : kBusy) {
      for (unsigned seed = 1; seed <= 3; ++seed) {
        const std::vector<double> r = run_at_capacity(c, 4.0, b, seed);
        char what[96];
        std::snprintf(what, sizeof what, "%.0f kB/s busy %.0f/s %.0f ms seed %u:", c / 1e3, b.hz, 1e3 * b.max_s, seed);
        print_seconds(what, r);
        if (!bounded(b)) continue;
        size_t outside = 0;
        for (size_t f = 30; f < r.size(); ++f) {
          if (r[f] < 0.5 || r[f] > 2.0) ++outside;
          EXPECT_GE(r[f], 0.25) << what << " frame " << f;
          EXPECT_LE(r[f], 2.0) << what << " frame " << f;
        }
        // Single frames after a stall that read as a narrower link.
        EXPECT_LE(outside, (r.size() - 30) / 20) << what;
        for (size_t sec = 4; sec < 10; ++sec) {
          const double m = median(std::vector<double>(r.begin() + sec * 20, r.begin() + sec * 20 + 20));
          EXPECT_NEAR(m, 1.0, 0.3) << what << " second " << sec;
        }
      }
    }
  }
}

TEST(BandwidthUnderJitter, ApplicationLimitedOnAWideLink) {
  // A 2 MB/s link, a stream of frames of 6..18 kB (about 0.24 MB/s).
  const double c = 2e6;
  for (const Busy &b : kBusy) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      BandwidthEstimator e;  // starts at 2 MB/s
      Link link;
      link.capacity = c;
      link.busy_hz = b.hz;
      link.busy_s = b.max_s;
      link.rng.seed(seed);
      Session s(e, link, kInterval);
      std::mt19937 rng(seed);
      double sent = 0.0;
      for (int f = 0; f < kFrames; ++f)
        sent += s.send(12e3 * std::uniform_real_distribution<double>(0.5, 1.5)(rng)).bytes;
      const double stream = sent / (kFrames * kInterval);
      const std::vector<double> r = ratios(s.frames());
      char what[96];
      std::snprintf(what, sizeof what, "app-limited 2 MB/s busy %.0f/s %.0f ms seed %u:", b.hz, 1e3 * b.max_s, seed);
      print_seconds(what, r);
      if (!bounded(b)) continue;
      for (size_t f = 20; f < r.size() && b.hz == 0.0; ++f) {
        EXPECT_GE(r[f] * c, stream) << what << " frame " << f;
        EXPECT_LE(r[f], 2.0) << what << " frame " << f;
      }
      for (size_t sec = 4; sec < 10; ++sec) {
        const double m = median(std::vector<double>(r.begin() + sec * 20, r.begin() + sec * 20 + 20));
        EXPECT_NEAR(m, 1.0, 0.3) << what << " second " << sec;
      }
    }
  }
}
