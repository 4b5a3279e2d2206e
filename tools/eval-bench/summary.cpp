// SPDX-License-Identifier: LGPL-2.1-or-later
// See summary.h.
#include "tools/eval-bench/summary.h"

#include <algorithm>
#include <map>

#include "control/quantile.h"
#include "tools/eval-bench/baseline_sweep.h"

namespace balance::eval {
namespace {

// One configuration's row; `ran` false if it has no run at all.
Row config_row(const Config &c, const std::vector<RunResult> &results, int repeats, bool &ran) {
  Row row;
  row.name = c.name, row.config = &c;
  ran = false;
  for (const RunResult &r : results)
    if (r.config == c.name) {
      ran = true;
      if (r.available)
        row.runs.push_back(&r);
      else
        row.available = false, row.reason = r.reason;
    }
  for (int rep = 0; rep < repeats; ++rep) {
    std::vector<const RunResult *> these;
    for (const RunResult *r : row.runs)
      if (r->repetition == rep) these.push_back(r);
    if (these.empty()) continue;
    row.per_rep.push_back(summarize(these));
    const double m = row.per_rep.back().msssim;
    row.msssim_lo = std::isnan(row.msssim_lo) ? m : std::min(row.msssim_lo, m);
    row.msssim_hi = std::isnan(row.msssim_hi) ? m : std::max(row.msssim_hi, m);
  }
  if (!row.per_rep.empty()) row.summary = median_summary(row.per_rep);
  return row;
}

// The -best row from its splits: their summaries, and the best split's numbers
// as the row's own.
Row sweep_row(const std::string &name, std::vector<Row> splits) {
  std::vector<SplitScore> scores;
  bool any = false;
  for (const Row &s : splits) {
    // A split with an unavailable run covers fewer datasets: it does not compete.
    const bool usable = s.available && !s.per_rep.empty();
    scores.push_back(usable ? SplitScore{s.summary.msssim, s.summary.within} : SplitScore{NAN, NAN});
    any = any || usable;
  }
  const BestSplit best = choose_best_split(scores);
  const Row &chosen = splits[any && best.index >= 0 ? best.index : 0];
  Row row = chosen;
  row.name = name;
  row.best = any ? best.index : -1;
  row.target_met = any && best.meets_share;
  if (!any) {
    row.available = false;
    for (const Row &s : splits)
      if (!s.reason.empty()) row.reason = s.reason;
  } else {
    row.available = true, row.reason.clear();
  }
  row.sweep = std::move(splits);
  return row;
}

}  // namespace

Summary summarize(const std::vector<const RunResult *> &runs) {
  Summary s;
  double sum[8] = {0};
  int nq = 0, n = 0, within = 0;
  for (const RunResult *r : runs) {
    s.requested += r->requested;
    s.lost += r->lost_packets;
    for (const FrameRecord &f : r->frames) {
      sum[0] += f.msssim, sum[1] += f.psnr, sum[2] += f.sigma, sum[3] += f.render, sum[4] += f.transfer;
      sum[5] += f.latency, sum[6] += f.bytes;
      if (std::isfinite(f.quality)) sum[7] += f.quality, nq++;
      within += f.latency <= r->latency_target;
      n++;
    }
  }
  s.shown = n;
  if (n == 0) return s;
  s.msssim = sum[0] / n, s.psnr = sum[1] / n, s.sigma = sum[2] / n, s.render = sum[3] / n;
  s.transfer = sum[4] / n, s.latency = sum[5] / n, s.bytes = sum[6] / n;
  s.within = s.requested ? double(within) / s.requested : NAN;
  if (nq) s.quality = sum[7] / nq;
  return s;
}

Summary median_summary(const std::vector<Summary> &reps) {
  if (reps.size() == 1) return reps.front();
  Summary m;
  auto med = [&](double Summary::*f) {
    std::vector<double> v;
    for (const Summary &r : reps) v.push_back(r.*f);
    return finite_median(v);
  };
  m.msssim = med(&Summary::msssim), m.psnr = med(&Summary::psnr), m.sigma = med(&Summary::sigma);
  m.render = med(&Summary::render), m.transfer = med(&Summary::transfer), m.within = med(&Summary::within);
  m.latency = med(&Summary::latency), m.quality = med(&Summary::quality), m.bytes = med(&Summary::bytes);
  for (const Summary &r : reps) m.shown += r.shown, m.requested += r.requested, m.lost += r.lost;
  return m;
}

std::vector<Row> build_rows(const std::vector<Config> &configs, const std::vector<RunResult> &results, int repeats) {
  std::vector<Row> rows;
  std::map<std::string, size_t> sweep_at;  // -best row name -> its index in rows
  std::map<std::string, std::vector<Row>> splits;
  for (const Config &c : configs) {
    bool ran = false;
    Row row = config_row(c, results, repeats, ran);
    if (!ran) continue;  // not run (--only)
    if (c.sweep.empty()) {
      rows.push_back(std::move(row));
      continue;
    }
    if (!sweep_at.count(c.sweep)) {
      sweep_at[c.sweep] = rows.size();
      rows.emplace_back();  // filled in below, once every split is known
    }
    splits[c.sweep].push_back(std::move(row));
  }
  for (auto &[name, at] : sweep_at) rows[at] = sweep_row(name, std::move(splits[name]));
  return rows;
}

}  // namespace balance::eval
