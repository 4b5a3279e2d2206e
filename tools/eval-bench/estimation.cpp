// SPDX-License-Identifier: LGPL-2.1-or-later
// See estimation.h.
#include "tools/eval-bench/estimation.h"

#include <algorithm>
#include <limits>

#include "control/quantile.h"

namespace balance::eval {
EstimateStats estimate_stats(const Row &row) {
  EstimateStats st;
  std::vector<double> ratios, firsts, per_frame;
  int within = 0, twcc = 0;
  for (const RunResult *run : row.runs) {
    if (run->method != "balance" || !(run->bandwidth > 0)) continue;
    st.payload_share = run->payload_share;
    const int warmup = std::min(kEstimateWarmup, run->requested / 4);  // --quick has 3 requests
    int first = std::numeric_limits<int>::max();
    unsigned long long reports_lo = std::numeric_limits<unsigned long long>::max(), reports_hi = 0;
    int with_reports = 0;
    for (const FrameRecord &f : run->frames) {
      if (!std::isfinite(f.enc.bandwidth)) continue;
      const double r = f.enc.bandwidth / (run->bandwidth * run->payload_share);
      if (std::fabs(r - 1) <= 0.15) first = std::min(first, f.pose);
      reports_lo = std::min(reports_lo, f.enc.twcc_reports), reports_hi = std::max(reports_hi, f.enc.twcc_reports);
      ++with_reports;
      if (f.pose < warmup) continue;
      ratios.push_back(r);
      within += std::fabs(r - 1) <= 0.15 ? 1 : 0;
      twcc += f.enc.source == "twcc" ? 1 : 0;
    }
    if (first != std::numeric_limits<int>::max()) firsts.push_back(first);
    if (with_reports > 1) per_frame.push_back(static_cast<double>(reports_hi - reports_lo) / (with_reports - 1));
  }
  st.frames = static_cast<int>(ratios.size());
  if (st.frames == 0) return st;
  st.median_ratio = linear_quantile(ratios, 0.5), st.p10 = linear_quantile(ratios, 0.1),
  st.p90 = linear_quantile(ratios, 0.9);
  st.within15 = static_cast<double>(within) / st.frames;
  st.twcc_share = static_cast<double>(twcc) / st.frames;
  st.first_within15 = linear_quantile(firsts, 0.5);
  st.reports_per_frame = linear_quantile(per_frame, 0.5);
  return st;
}

void print_estimates(std::FILE *out, const std::vector<Row> &rows) {
  bool header = false;
  for (const Row &r : rows) {
    if (!r.available || !r.config || r.config->method != "balance") continue;
    const EstimateStats s = estimate_stats(r);
    if (s.frames == 0) continue;
    if (!header)
      std::fprintf(out,
                   "\nbandwidth estimate after %d warm-up requests, against the link's payload rate (tbf's rate x "
                   "%.3f: tbf counts the headers, TWCC the RTP payload)\n%-30s %6s %7s %7s %7s %8s %6s %9s %9s\n",
                   kEstimateWarmup, s.payload_share, "configuration", "frames", "median", "p10", "p90", "in 15%",
                   "twcc", "1st in15%", "rep/frame");
    header = true;
    std::fprintf(out, "%-30s %6d %7.3f %7.3f %7.3f %7.1f%% %5.0f%% %9.1f %9.2f\n", r.name.c_str(), s.frames,
                 s.median_ratio, s.p10, s.p90, 100 * s.within15, 100 * s.twcc_share, s.first_within15,
                 s.reports_per_frame);
  }
}

}  // namespace balance::eval
