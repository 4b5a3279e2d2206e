// SPDX-License-Identifier: LGPL-2.1-or-later
// See report_table.h.
#include "tools/eval-bench/report_table.h"

#include <algorithm>

#include "tools/eval-bench/baseline_sweep.h"

namespace balance::eval {

void print_table(std::FILE *out, const std::vector<Row> &rows, int repeats) {
  // As wide as the longest name (--feedback's "b:adaptive@high/start0.25x").
  int w = 22;
  for (const Row &r : rows) w = std::max(w, static_cast<int>(r.name.size()));
  std::fprintf(out, "\n%-*s %7s %7s %7s %8s %8s %7s %8s %6s %8s %5s%s\n", w, "configuration", "MS-SSIM", "PSNR",
               "sigma_r", "render s", "trans. s", "in tgt", "lat. s", "qual.", "bytes", "shown",
               repeats > 1 ? "   MS-SSIM min..max" : "");
  for (const Row &r : rows) {
    if (!r.available) {
      std::fprintf(out, "%-*s unavailable: %s\n", w, r.name.c_str(), r.reason.c_str());
      continue;
    }
    const Summary &s = r.summary;
    std::string range, split;
    if (repeats > 1) {
      char b[48];
      std::snprintf(b, sizeof b, "   %.4f..%.4f", r.msssim_lo, r.msssim_hi);
      range = b;
    }
    if (r.is_sweep()) {
      char b[96];
      std::snprintf(b, sizeof b, "   frame-time %.2f T%s", r.config->frame_time_fraction,
                    r.target_met ? "" : " (no split kept 95 % in T: most in T)");
      split = b;
    }
    std::fprintf(out, "%-*s %7.4f %7.2f %7.3f %8.4f %8.4f %6.1f%% %8.4f %6.1f %8.0f %2d/%-2d%s%s\n", w, r.name.c_str(),
                 s.msssim, s.psnr, s.sigma, s.render, s.transfer, 100 * s.within, s.latency, s.quality, s.bytes,
                 s.shown, s.requested, range.c_str(), split.c_str());
  }
}

void print_sweeps(std::FILE *out, const std::vector<Row> &rows) {
  bool header = false;
  for (const Row &r : rows) {
    if (!r.is_sweep()) continue;
    if (!header)
      std::fprintf(out,
                   "\nbaseline sweeps: frame-time / T, MS-SSIM, share within T (* the split in the table; "
                   "a split needs %.0f %% within T)\n",
                   100 * kTargetShare);
    header = true;
    std::fprintf(out, "%-16s", r.name.c_str());
    for (size_t i = 0; i < r.sweep.size(); ++i) {
      const Row &s = r.sweep[i];
      if (!s.available || s.per_rep.empty())
        std::fprintf(out, "  %.2f unavailable", s.config->frame_time_fraction);
      else
        std::fprintf(out, "  %.2f%s %.4f %3.0f%%", s.config->frame_time_fraction,
                     static_cast<int>(i) == r.best ? "*" : " ", s.summary.msssim, 100 * s.summary.within);
    }
    std::fprintf(out, "\n");
  }
}

void print_fig1(std::FILE *out, const Fig1Result &fig1, const std::string &dataset) {
  std::fprintf(out, "\nFig. 1 (%s, b:adaptive@mid, request %llu): sent iteration %d (%s)%s%s\n", dataset.c_str(),
               fig1.request, fig1.sent_iteration, fig1.stop_reason.c_str(), fig1.error.empty() ? "" : ", ",
               fig1.error.c_str());
  std::fprintf(out, "%4s %-14s %9s %9s %7s %7s %9s %9s %9s\n", "it.", "decision", "pred.now", "pred.next", "alpha",
               "alpha->", "meas.now", "meas.next", "unquant.");
  for (const Fig1Iteration &it : fig1.iterations)
    std::fprintf(out, "%4u %-14s %9.4f %9.4f %7.3f %7.3f %9.4f %9.4f %9.4f\n", it.iteration, it.decision.c_str(),
                 it.predicted_now, it.predicted_next, it.alpha, it.alpha_next, it.measured_now, it.measured_next,
                 it.unquantized);
}

}  // namespace balance::eval
