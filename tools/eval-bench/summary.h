// SPDX-License-Identifier: LGPL-2.1-or-later
// From the runs to the rows of the table: per configuration the mean over
// datasets and poses for each repetition, and the median over repetitions; a
// -best row takes its best split (baseline_sweep.h) and keeps the whole sweep.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

struct Summary {
  double msssim = NAN, psnr = NAN, sigma = NAN, render = NAN, transfer = NAN, within = NAN, latency = NAN,
         quality = NAN, bytes = NAN;
  int shown = 0, requested = 0;
  unsigned long long lost = 0;
};

// Means over every shown frame of `runs`; within = share of the requests shown
// within their run's T (frames never shown count as outside).
Summary summarize(const std::vector<const RunResult *> &runs);
// Field-wise median of per-repetition summaries (counts are summed).
Summary median_summary(const std::vector<Summary> &reps);

struct Row {
  std::string name;
  const Config *config = nullptr;  // a -best row: its best split's configuration (or the first split's)
  bool available = true;
  std::string reason;                       // why a run was unavailable
  std::vector<const RunResult *> runs;      // the available runs
  std::vector<Summary> per_rep;             // one per repetition that has runs
  Summary summary;                          // the median of per_rep
  double msssim_lo = NAN, msssim_hi = NAN;  // range of the per-repetition MS-SSIM
  // A -best row: every split, the chosen one, and whether it kept the target share.
  std::vector<Row> sweep;
  int best = -1;
  bool target_met = false;
  bool is_sweep() const { return !sweep.empty(); }
};

// The rows in configuration order (a -best row where its first split is),
// leaving out configurations that were not run (--only).
std::vector<Row> build_rows(const std::vector<Config> &configs, const std::vector<RunResult> &results, int repeats);

}  // namespace balance::eval
