// SPDX-License-Identifier: LGPL-2.1-or-later
// See base_delay.h.
#include "control/base_delay.h"

#include <algorithm>
#include <cmath>

namespace balance {

void BaseDelay::observe(double owd, double first_bytes, double now) {
  // The sliding minimum is of the larger of two consecutive groups' delays:
  // a real fall of the base (a queue gone) lasts, one corrupt receive time
  // does not.
  largest_first_ = std::max(largest_first_, first_bytes);
  if (first_bytes >= 0.9 * largest_first_) {
    // (The very first group counts alone: the stream may never be without a
    // queue again; a corrupt one is undone by the reset below.)
    const double confirmed = have_owd_ ? std::max(owd, last_owd_) : owd;
    if (!owd_.empty() && confirmed - owd_.front().second > timeout_s_) owd_.clear();
    while (!owd_.empty() && owd_.back().second >= confirmed) owd_.pop_back();
    owd_.emplace_back(now, confirmed);
    while (owd_.size() > 1 && owd_.front().first < now - window_s_) owd_.pop_front();
  }
  last_owd_ = owd;
  have_owd_ = true;
}

double BaseDelay::base() const { return owd_.empty() ? NAN : owd_.front().second; }

double BaseDelay::queue() const {
  if (!have_owd_ || owd_.empty()) return 0.0;
  const double q = last_owd_ - owd_.front().second;
  if (!(q > 0.0) || !std::isfinite(q)) return 0.0;
  return q;
}

}  // namespace balance
