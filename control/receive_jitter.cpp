// SPDX-License-Identifier: LGPL-2.1-or-later
// See receive_jitter.h.
#include "control/receive_jitter.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "control/quantile.h"

namespace balance {

void ReceiveJitter::observe(double x) {
  if (!std::isfinite(x)) return;
  late_.push_back(std::max(0.0, x));
  while (late_.size() > window_) late_.pop_front();
}

double ReceiveJitter::jitter_s() const {
  if (late_.size() < std::max(skip_ + 1, window_ / 4)) return 0.0;
  const std::vector<double> v(late_.begin(), late_.end());
  return order_statistic(v.data(), v.size(), v.size() - 1 - skip_);
}

}  // namespace balance
