// SPDX-License-Identifier: LGPL-2.1-or-later
// See busy_delivery.h.
#include "control/busy_delivery.h"

#include <algorithm>
#include <cmath>

namespace balance {

double BusyDelivery::observe(double recv_first, double recv_last, double bytes, double first_bytes, bool queued) {
  if (!std::isfinite(recv_first) || !std::isfinite(recv_last) || !std::isfinite(bytes) || !(bytes >= 0.0)) {
    running_ = false;
    return 0.0;
  }
  if (!recent_.empty() && recv_first < recent_.back().first) recent_.clear();  // reordered: start over
  recent_.push_back({recv_first, recv_last, bytes, first_bytes});
  while (recent_.size() > 1 && recent_.back().last - recent_.front().first > recent_s_) recent_.pop_front();
  if (!queued || (running_ && recv_first < last_)) running_ = false;
  if (!queued) return 0.0;
  if (!running_) {
    // The run starts at this group's first arrival: the bytes before it
    // were delivered before the interval.
    running_ = true;
    start_ = recv_first;
    last_ = recv_last;
    bytes_ = std::max(0.0, bytes - first_bytes);
    groups_ = 1;
    return 0.0;
  }
  bytes_ += bytes;
  last_ = std::max(last_, recv_last);
  ++groups_;
  const double span = last_ - start_;
  if (groups_ < min_groups_ || !(span >= min_span_s_) || !(span > 0.0)) return 0.0;
  const double rate = bytes_ / span;
  // The next run goes on from here, the link still busy.
  start_ = last_;
  bytes_ = 0.0;
  groups_ = 0;
  return rate;
}

double BusyDelivery::recent_rate() const {
  if (recent_.size() < 2) return 0.0;
  double last = recent_.front().last, bytes = -recent_.front().first_bytes;
  for (const Arrival &a : recent_) {
    bytes += a.bytes;
    last = std::max(last, a.last);
  }
  const double span = last - recent_.front().first;
  if (!(span >= 0.1 * recent_s_) || !(bytes > 0.0)) return 0.0;
  return bytes / span;
}

}  // namespace balance
