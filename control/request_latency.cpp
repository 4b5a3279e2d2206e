// SPDX-License-Identifier: LGPL-2.1-or-later
#include "control/request_latency.h"

#include <algorithm>

namespace balance {

void RequestLatency::reset() { *this = RequestLatency(); }

void RequestLatency::sent(const FrameRequest &request, int64_t sent_us) {
  pending_.push_back(Pending{request, request_echo(request_tag(request.client_id, request.sequence)), sent_us});
  while (pending_.size() > kMaxPending) pending_.pop_front();
}

std::optional<RequestLatency::Answer> RequestLatency::frame(uint32_t echo, int64_t now_us) {
  while (!pending_.empty() && now_us - pending_.front().sent_us > kMaxAgeUs) pending_.pop_front();
  if (echo == 0 || echo == last_echo_) return std::nullopt;  // none, or a repeat of an answered frame
  auto it = std::find_if(pending_.begin(), pending_.end(), [echo](const Pending &p) { return p.echo == echo; });
  if (it == pending_.end()) return std::nullopt;  // another client's request, or an old one
  Answer a{it->request, now_us - it->sent_us, static_cast<unsigned>(it - pending_.begin())};
  pending_.erase(pending_.begin(), it + 1);
  last_echo_ = echo;
  stats_.min_us = stats_.answered ? std::min(stats_.min_us, a.latency_us) : a.latency_us;
  stats_.max_us = stats_.answered ? std::max(stats_.max_us, a.latency_us) : a.latency_us;
  stats_.answered++;
  stats_.coalesced += a.coalesced;
  stats_.last_us = a.latency_us;
  stats_.sum_us += a.latency_us;
  report_sequence_ = a.request.sequence;
  report_latency_us_ = static_cast<uint32_t>(std::min<int64_t>(a.latency_us, kMaxReportedLatencyUs));
  return a;
}

bool RequestLatency::report(uint32_t &sequence, uint32_t &latency_us) const {
  if (report_sequence_ == 0) return false;
  sequence = report_sequence_;
  latency_us = report_latency_us_;
  return true;
}

}  // namespace balance
