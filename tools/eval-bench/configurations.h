// SPDX-License-Identifier: LGPL-2.1-or-later
// The rows of Table 5 that eval-bench runs (docs/results/evaluation.md, "Configurations"):
//   (a) sampling criteria, (b) fixed quality against adaptive at three
//   bandwidths, (c) interrupt rules, the baselines x264 / JPEG with volraysrc's
//   own budget at T/2, their -best rows (the frame-time fraction swept per
//   bandwidth, see baseline_sweep.h), and adaptive at 0.5 T and 2 T.
#pragma once

#include <string>
#include <vector>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// The bandwidth names, index = Config::bw.
extern const char *const kBandwidthNames[3];

// The default frame-time fractions of the -best sweeps: 0.3, 0.4, ..., 0.9.
std::vector<double> default_frame_time_fractions();

// Every configuration, the -best sweeps expanded into one member per fraction
// ("x264-best@low/ft0.30", Config::sweep = "x264-best@low").
std::vector<Config> configurations(const std::vector<double> &frame_time_fractions, bool ablations = true);

// --feedback: every balanceenc configuration once per start guess of its
// bandwidth estimate (`factors` x the link rate, "b:adaptive@mid/start4x"),
// so that the rate must come from TWCC; the baselines as they are.
std::vector<Config> with_start_guesses(const std::vector<Config> &configs, const std::vector<double> &factors);

// --only A,B: true if `only` is empty or `name` contains A or B.
bool selected(const std::string &name, const std::string &only);

}  // namespace balance::eval
