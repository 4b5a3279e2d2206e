// SPDX-License-Identifier: LGPL-2.1-or-later
// See delivery_tracker.h.
#include "control/delivery_tracker.h"

#include <algorithm>
#include <cmath>

#include "control/rate_clamp.h"

namespace balance {

double DeliveryTracker::planned_arrival(double decided_after_request_s, double encode_s, double latency_s,
                                        double bandwidth_Bps, double bytes) {
  const double latency = std::isfinite(latency_s) ? std::max(0.0, latency_s) : 0.0;
  return decided_after_request_s + encode_s + latency + transfer_time_s(bytes, bandwidth_Bps);
}

void DeliveryTracker::plan(uint64_t tag, double arrival_s, const PlannedLink &link) {
  if (tag == 0) return;
  planned_[next_++ % kCapacity] = {tag, arrival_s, link};
}

std::optional<double> DeliveryTracker::take_report(uint64_t tag, double measured_s, PlannedLink *link) {
  if (tag == 0 || tag == last_report_) return std::nullopt;
  last_report_ = tag;
  for (const Planned &p : planned_)
    if (p.tag == tag) {
      last_miss_ = measured_s - p.arrival_s;
      if (link) *link = p.link;
      return last_miss_;
    }
  return std::nullopt;
}

}  // namespace balance
