// SPDX-License-Identifier: LGPL-2.1-or-later
// See encode_cost.h.
#include "control/encode_cost.h"

#include <algorithm>
#include <cmath>

#include "control/rate_clamp.h"

namespace balance {

double EncodeCostEstimate::frame_cost(double decision_tail_s, double emit_s, double push_s, double bytes,
                                      double bandwidth_Bps) {
  const double on_link = transfer_time_s(bytes, bandwidth_Bps);
  return std::max(0.0, decision_tail_s) + emit_s + std::max(0.0, std::max(0.0, push_s) - on_link);
}

void EncodeCostEstimate::observe(double cost_s, double target_latency_s) {
  if (!std::isfinite(cost_s)) return;
  costs_[count_++ % kWindow] = cost_s;
  const size_t n = std::min(count_, kWindow);
  std::array<double, kWindow> sorted = costs_;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
  const double ceiling = std::isfinite(target_latency_s) ? std::max(kMin, 0.5 * target_latency_s) : kMin;
  estimate_ = std::clamp(sorted[n / 2], kMin, ceiling);
}

}  // namespace balance
