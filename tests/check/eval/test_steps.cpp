// SPDX-License-Identifier: LGPL-2.1-or-later
// The steps scenario's per-step figures (tools/eval-bench/steps.h): requests
// over T and 2 T, the frames before the first within 2 T, the time to recover
// (the first of kRecoveryRun frames in a row within T) and the share within T
// of the requests made kSettleS or later after the rate change, and the
// estimate against the payload share of the rate, on a made-up run whose
// requests are 0.1 s apart.
#include "tools/eval-bench/steps.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace balance::eval;

namespace {

constexpr double kT = 0.05;

// `latencies[k]` for request k made at 100 + 0.1 k s; a negative latency: never shown.
RunResult run_with(const std::vector<double> &latencies, int step_requests, const std::vector<double> &rates) {
  RunResult r;
  r.latency_target = kT;
  r.requested = static_cast<int>(latencies.size());
  for (size_t s = 0; s < rates.size(); ++s) {
    const int first = static_cast<int>(s) * step_requests;
    r.rates.push_back({100 + 0.1 * first - 0.001, rates[s], first});
  }
  for (size_t k = 0; k < latencies.size(); ++k) {
    if (latencies[k] < 0) continue;
    FrameRecord f;
    f.pose = static_cast<int>(k), f.latency = latencies[k], f.requested_at = 100 + 0.1 * k, f.msssim = 0.99;
    f.enc.bandwidth = 1000;
    r.frames.push_back(f);
  }
  return r;
}

}  // namespace

TEST(Steps, TheScenarioHighLowMiddleCollapseHigh) {
  const std::vector<Config> c = steps_configurations(10);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].method, "balance");
  EXPECT_EQ(c[1].method, "x264");
  EXPECT_EQ(c[1].bw, 2);  // x264's fixed bitrate: the rate before the steps, the high one
  EXPECT_EQ(c[2].method, "jpeg");
  EXPECT_EQ(c[2].quality, 50);
  for (const Config &k : c) {
    ASSERT_EQ(k.steps.size(), 5u);
    EXPECT_EQ(k.requests(), 50);
    const int bw[5] = {2, 0, 1, 2, 2};
    const double factor[5] = {1, 1, 1, 0.1, 1};
    for (int s = 0; s < 5; ++s) {
      EXPECT_EQ(k.steps[s].bw, bw[s]);
      EXPECT_DOUBLE_EQ(k.steps[s].factor, factor[s]);
    }
  }
}

TEST(Steps, LateFramesAfterADropAndTheRecovery) {
  // Step 1 (requests 15..29, from 1.5 s): two frames late (one beyond 2 T), one
  // never shown, then all within T.
  std::vector<double> lat(30, 0.04);
  lat[15] = 0.2, lat[16] = 0.08, lat[17] = -1;
  RunResult r = run_with(lat, 15, {2e6, 5e5});
  r.payload_share = 0.9;  // tbf's rates, the estimate against their payload share
  const std::vector<StepStats> st = step_stats(r, 15);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].over_T, 0);
  EXPECT_EQ(st[0].frames_to_2T, 0);
  EXPECT_NEAR(st[0].recovery_s, 0, 1e-9);
  EXPECT_NEAR(st[1].at_s, 1.499, 1e-9);
  EXPECT_EQ(st[1].requested, 15);
  EXPECT_EQ(st[1].shown, 14);
  EXPECT_EQ(st[1].over_T, 3);  // the never shown one counts
  EXPECT_EQ(st[1].over_2T, 2);
  EXPECT_EQ(st[1].frames_to_2T, 1);
  // Request 18 (1.8 s) begins five in a row within T.
  EXPECT_NEAR(st[1].recovery_s, 1.8 - 1.499, 1e-9);
  // Requests 25..29 were made 1 s or later after the change (2.5 s on), all within T.
  EXPECT_EQ(st[1].settled, 5);
  EXPECT_EQ(st[1].settled_in_T, 5);
  EXPECT_NEAR(st[1].estimate_ratio, 1000 / (0.9 * 5e5), 1e-12);
}

TEST(Steps, NeverRecoveredAndUnshownRequestsWhenSettled) {
  // Step 1 from request 10: every other frame late, and the step's last (a
  // frame within T at the end of a step would count: the rest of the step is
  // shorter than kRecoveryRun); one never shown after 1 s.
  std::vector<double> lat(30, 0.04);
  for (int k = 10; k < 30; k += 2) lat[k] = 0.06;
  lat[19] = 0.06, lat[23] = -1;
  const std::vector<StepStats> st = step_stats(run_with(lat, 10, {1e6, 1e6, 1e6}), 10);
  ASSERT_EQ(st.size(), 3u);
  EXPECT_TRUE(std::isnan(st[1].recovery_s));
  EXPECT_EQ(st[1].settled, 0);  // a step of 1 s: nothing made 1 s after the change
  EXPECT_EQ(st[2].settled, 0);
  // One step of 30 requests: request 23, never shown, counts as settled as 22 was, and not within T.
  const std::vector<StepStats> one = step_stats(run_with(lat, 30, {1e6}), 30);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].settled, 20);      // requests 10..29 from 1 s after the start
  EXPECT_EQ(one[0].settled_in_T, 8);  // the odd ones but 19 and 23
}
