// SPDX-License-Identifier: LGPL-2.1-or-later
// results.json, the bench's primary output (tools/plots/plot_results.py draws
// the figures from it):
//
//   scale, width, height, link, controller, machine, seconds, repetitions, poses,
//   feedback, client_load (--client-load: spinning processes on the client's CPU),
//   start_guesses (--feedback: balanceenc's start estimates / the link rate),
//   paper_bandwidths_mb_s, bytes_per_pixel_per_frame, frame_time_fractions, target_share,
//   datasets: [{name, full_render_s, measured_full_render_s, calibration, latency_target_s, bandwidths}],
//   configurations: [{name, group, method, bandwidth_index, quality_setting, latency_factor,
//                     frame_time_fraction (x264 / jpeg), start_factor and with feedback
//                     estimate (estimation.h) (balanceenc), available, reason?, the summary
//                     (ms_ssim ... packets_lost), repetitions: [...], frames: [{..., time_s
//                     (the request, from the run's first), estimate_bps, estimate_source}]}
//                    -best rows instead of frames: best_split (index into sweep, -1: none),
//                    target_share_met, sweep: [every split as an entry of its own]],
//   fig1: {dataset, configuration, pose, request, sent_iteration, stop_reason, error, iterations: [...]}
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "tools/eval-bench/bench_types.h"
#include "tools/eval-bench/fig1.h"
#include "tools/eval-bench/summary.h"

namespace balance::eval {

struct BenchInfo {
  const Scale *scale = nullptr;
  std::string link;  // "balanceshaper" | "netns"
  bool controller = false;
  double seconds = 0;
  int repeats = 1;
  std::vector<double> frame_time_fractions;
  bool feedback = false;              // --feedback: RTCP / TWCC back to balanceenc
  int client_load = 0;                // --client-load: spinning processes on the client's CPU
  std::vector<double> start_guesses;  // its start estimates / the link rate
};

struct Fig1Info {
  bool recorded = false;  // false: not asked for (--only) or no controller
  std::string dataset;
  int pose = 0;
  Fig1Result result;
};

void write_results_json(std::ostream &out, const BenchInfo &info, const std::vector<Dataset> &datasets,
                        const std::vector<Row> &rows, const Fig1Info &fig1);

// "CPU model, N threads, Linux RELEASE" for the JSON.
std::string machine_description();

}  // namespace balance::eval
