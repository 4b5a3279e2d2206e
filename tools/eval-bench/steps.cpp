// SPDX-License-Identifier: LGPL-2.1-or-later
// See steps.h.
#include "tools/eval-bench/steps.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "control/quantile.h"

namespace balance::eval {
std::vector<Config> steps_configurations(int step_requests) {
  // Indices into the bandwidths: low 0, middle 1, high 2.
  const std::vector<Config::RateStep> steps = {{2, 1.0}, {0, 1.0}, {1, 1.0}, {2, 0.1}, {2, 1.0}};
  Config a;
  a.name = "steps:adaptive", a.group = "steps", a.method = "balance", a.bw = 2;
  a.steps = steps, a.step_requests = step_requests;
  Config x = a;
  // Its bitrate is the link rate before the steps (bw 2); it never learns of them.
  x.name = "steps:x264", x.method = "x264", x.needs_controller = false;
  Config j = x;
  j.name = "steps:jpeg-q50", j.method = "jpeg", j.quality = 50;
  return {a, x, j};
}

double run_start(const RunResult &r) {
  double t0 = INFINITY;
  for (const FrameRecord &f : r.frames)
    if (std::isfinite(f.requested_at)) t0 = std::min(t0, f.requested_at);
  return std::isfinite(t0) ? t0 : (r.rates.empty() ? 0 : r.rates.front().at);
}

std::vector<StepStats> step_stats(const RunResult &r, int step_requests) {
  std::vector<StepStats> out;
  if (step_requests <= 0 || r.rates.empty()) return out;
  const double t0 = run_start(r), T = r.latency_target;
  std::map<int, const FrameRecord *> by_pose;
  for (const FrameRecord &f : r.frames) by_pose[f.pose] = &f;
  for (size_t s = 0; s < r.rates.size(); ++s) {
    StepStats st;
    st.index = static_cast<int>(s), st.rate = r.rates[s].rate;
    st.at_s = s == 0 ? 0 : r.rates[s].at - t0;
    const int first = r.rates[s].first_request;
    const int end = std::min(first + step_requests, r.requested);
    // Per request: its frame's latency, or infinity where it was never shown.
    std::vector<double> lat, requested_at, second_half_estimates;
    double ssim_sum = 0;
    for (int k = first; k < end; ++k) {
      auto it = by_pose.find(k);
      const FrameRecord *f = it == by_pose.end() ? nullptr : it->second;
      lat.push_back(f ? f->latency : INFINITY);
      requested_at.push_back(f ? f->requested_at : NAN);
      if (f) ssim_sum += f->msssim;
      if (f && k >= first + step_requests / 2) second_half_estimates.push_back(f->enc.bandwidth);
    }
    st.requested = static_cast<int>(lat.size());
    bool settled = false;
    for (size_t i = 0; i < lat.size(); ++i) {
      st.shown += std::isfinite(lat[i]) ? 1 : 0;
      st.over_T += lat[i] > T ? 1 : 0;
      st.over_2T += lat[i] > 2 * T ? 1 : 0;
      if (st.frames_to_2T < 0 && lat[i] <= 2 * T) st.frames_to_2T = static_cast<int>(i);
      // A request never shown has no request time of its own; it counts as
      // settled where the shown request before it was (requests are in time order).
      if (std::isfinite(requested_at[i])) settled = requested_at[i] - t0 >= st.at_s + kSettleS;
      if (settled) st.settled++, st.settled_in_T += lat[i] <= T ? 1 : 0;
    }
    for (size_t i = 0; i < lat.size() && std::isnan(st.recovery_s); ++i) {
      const size_t run_end = std::min(lat.size(), i + kRecoveryRun);
      bool ok = std::isfinite(requested_at[i]);
      for (size_t j = i; j < run_end && ok; ++j) ok = lat[j] <= T;
      if (ok) st.recovery_s = std::max(0.0, requested_at[i] - t0 - st.at_s);
    }
    std::vector<double> finite_lat;
    for (double l : lat)
      if (std::isfinite(l)) finite_lat.push_back(l);
    st.latency_median = finite_median(finite_lat);
    st.msssim = st.shown > 0 ? ssim_sum / st.shown : NAN;
    st.estimate = finite_median(second_half_estimates);
    st.estimate_ratio = st.estimate / (st.rate * r.payload_share);
    out.push_back(st);
  }
  return out;
}

}  // namespace balance::eval
