// SPDX-License-Identifier: LGPL-2.1-or-later
// See rate_sample_pool.h.
#include "control/rate_sample_pool.h"

#include <algorithm>
#include <cmath>

namespace balance {

void RateSamplePool::add(double rate_Bps, double now_s) {
  if (!std::isfinite(rate_Bps) || !(rate_Bps > 0.0)) return;
  if (rates_.empty()) since_s_ = now_s;
  rates_.push_back(rate_Bps);
}

std::optional<double> RateSamplePool::close(double now_s) {
  if (rates_.empty()) return std::nullopt;
  if (rates_.size() < kCount && now_s - since_s_ < kMaxAge_s) return std::nullopt;
  std::nth_element(rates_.begin(), rates_.begin() + rates_.size() / 2, rates_.end());
  const double pooled = rates_[rates_.size() / 2];
  rates_.clear();
  return pooled;
}

}  // namespace balance
