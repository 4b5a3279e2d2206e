// SPDX-License-Identifier: LGPL-2.1-or-later
// What the steps scenario (steps.h) reports: a table per run on stdout and
// DIR/steps.json, which `tools/plots/plot_results.py steps` draws:
//
//   scale, link, machine, seconds, step_requests, recovery_run, settle_s,
//   runs: [{configuration, method, dataset, repetition, latency_target_s,
//           available, reason?, payload_share (of the rates, left to RTP
//           payload), fixed_bitrate_bps (x264), start_bandwidth_bps
//           (balanceenc), packets_lost,
//           steps: [{index, rate_bps, at_s, requested, shown, over_T, over_2T,
//                    frames_to_2T, recovery_s, settled_requests, settled_in_T,
//                    ms_ssim, latency_median_s,
//                    estimate_bps, estimate_ratio}],
//           frames: [{pose, step, time_s (of the request, from the run's first),
//                     latency_s, ms_ssim, psnr, sigma_r, bytes, quality,
//                     estimate_bps, estimate_source, twcc_reports}]}]
#pragma once

#include <cstdio>
#include <ostream>
#include <vector>

#include "tools/eval-bench/bench_types.h"
#include "tools/eval-bench/report_json.h"

namespace balance::eval {

void print_steps(std::FILE *out, const std::vector<RunResult> &runs, int step_requests);
void write_steps_json(std::ostream &out, const BenchInfo &info, const std::vector<RunResult> &runs, int step_requests);

}  // namespace balance::eval
