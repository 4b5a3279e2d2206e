// SPDX-License-Identifier: LGPL-2.1-or-later
// How well balanceenc found the link's rate through TWCC (--feedback): per
// row, the estimate each frame was planned with (balanceenc-frame's
// `bandwidth`, reported by the server child) after the warm-up, the first
// kEstimateWarmup requests of each run (a quarter of a shorter run's), against
// the rate the link leaves to RTP payload, which TWCC measures and the
// encoders are told: the run's tc tbf rate x RunResult::payload_share (tbf
// counts Ethernet, IP, UDP and RTP headers and the TWCC extension: at the
// veth's MTU 576 a full packet carries 0.895 of its bytes as payload).
#pragma once

#include <cmath>
#include <cstdio>
#include <vector>

#include "tools/eval-bench/summary.h"

namespace balance::eval {

constexpr int kEstimateWarmup = 5;

struct EstimateStats {
  int frames = 0;                                   // after the warm-up, with an estimate
  double payload_share = NAN;                       // of the tbf rate (the runs')
  double median_ratio = NAN, p10 = NAN, p90 = NAN;  // estimate / payload rate
  double within15 = NAN;                            // share of those frames within 15 % of the rate
  double twcc_share = NAN;                          // share planned with a TWCC estimate (source "twcc")
  // Median over runs of the first request whose estimate is within 15 % of the
  // rate (counting from 0, the warm-up included); NaN if no run got there.
  double first_within15 = NAN;
  double reports_per_frame = NAN;  // TWCC reports balanceenc received per frame sent, median over runs
};

EstimateStats estimate_stats(const Row &row);

// The balanceenc rows with estimates: one line each.
void print_estimates(std::FILE *out, const std::vector<Row> &rows);

}  // namespace balance::eval
