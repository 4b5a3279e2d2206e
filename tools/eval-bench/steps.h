// SPDX-License-Identifier: LGPL-2.1-or-later
// The steps scenario (--steps, docs/results/evaluation.md "Bandwidth from the network"):
// one run per method over the netns link with feedback while tc tbf's rate
// changes every `step_requests` requests, before a request, while nothing is in
// flight: the scale's high, low and middle bandwidth, a collapse to 10 % of the
// high one, and high again.
//
//   steps:adaptive   balanceenc quality=0, started at the first rate, then on
//                    its TWCC estimate
//   steps:x264       x264enc at a fixed bitrate, the rate before the steps
//   steps:jpeg-q50   jpegenc quality=50
//
// Per step: requests not shown within T and within 2 T, the frames before the
// first within 2 T, and the time to recover: from the rate change to the
// request of the first frame that begins kRecoveryRun frames in a row within T
// (or the rest of the step, if shorter); none if no such frame.  And the
// share within T of the step's requests made kSettleS or later after the rate
// change (the target: at least 95 % within T again within 1 s), where the step
// lasts that long.
#pragma once

#include <cstdio>
#include <vector>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

constexpr int kRecoveryRun = 5;
constexpr double kSettleS = 1.0;

std::vector<Config> steps_configurations(int step_requests);

struct StepStats {
  int index = 0;
  double rate = 0;  // B/s
  double at_s = 0;  // the rate change, s after the run's first request
  int requested = 0, shown = 0, over_T = 0, over_2T = 0;
  int frames_to_2T = -1;    // frames of the step shown before the first within 2 T; -1: none
  double recovery_s = NAN;  // NaN: not recovered within the step
  // Requests made kSettleS or later after the change, and those shown within T.
  int settled = 0, settled_in_T = 0;
  double msssim = NAN, latency_median = NAN;  // mean MS-SSIM and median latency of the shown frames
  // balanceenc: the median estimate over the step's second half, and against
  // the rate's payload share (RunResult::payload_share).
  double estimate = NAN, estimate_ratio = NAN;
};

// The run's first request (steady-clock s): time 0 of its frames and steps.
double run_start(const RunResult &r);
// Per step of a run of a steps configuration (Config::step_requests requests each).
std::vector<StepStats> step_stats(const RunResult &r, int step_requests);

}  // namespace balance::eval
