// See bandwidth_estimator.h for the math.
#include "control/bandwidth_estimator.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {
constexpr double kLossThreshold = 0.1;
constexpr double kPacedMargin = 1.1;
bool finite(double v) { return std::isfinite(v); }
}  // namespace

BandwidthEstimator::BandwidthEstimator(const BandwidthConfig& config) : cfg_(config) {
  if (!(cfg_.min_bandwidth_Bps > 0.0) || !finite(cfg_.min_bandwidth_Bps))
    cfg_.min_bandwidth_Bps = 100.0;
  if (!(cfg_.max_bandwidth_Bps >= cfg_.min_bandwidth_Bps) || !finite(cfg_.max_bandwidth_Bps))
    cfg_.max_bandwidth_Bps = std::max(1e13, cfg_.min_bandwidth_Bps);
  if (cfg_.window < 1) cfg_.window = 1;
  if (!(cfg_.hold_s >= 0.0)) cfg_.hold_s = 0.0;
  if (!(cfg_.decay_tau_s > 0.0)) cfg_.decay_tau_s = 1e-3;
  if (!(cfg_.train_gap_s >= 0.0)) cfg_.train_gap_s = 0.0;
  if (!(cfg_.clock_resolution_s > 0.0)) cfg_.clock_resolution_s = 1e-6;
  if (!(cfg_.start_latency_s >= 0.0) || !finite(cfg_.start_latency_s)) cfg_.start_latency_s = 0.0;
  set_start_bandwidth(cfg_.start_bandwidth_Bps);
}

void BandwidthEstimator::set_start_bandwidth(double b) {
  // NaN means "unknown": a conservative low value; +inf means unlimited.
  cfg_.start_bandwidth_Bps = std::isnan(b) ? cfg_.min_bandwidth_Bps : clamp_bw(b);
}

double BandwidthEstimator::clamp_bw(double b) const {
  if (std::isnan(b)) return cfg_.min_bandwidth_Bps;
  return std::min(std::max(b, cfg_.min_bandwidth_Bps), cfg_.max_bandwidth_Bps);
}

double BandwidthEstimator::median() const {
  std::vector<double> v(window_.begin(), window_.end());
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  const double hi = v[m];
  const double lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lo + hi);
}

void BandwidthEstimator::add_rate(double rate, bool lower_bound, double now) {
  if (!(rate > 0.0)) return;
  rate = clamp_bw(rate);
  if (lower_bound && rate <= bandwidth(now)) return;
  window_.push_back(rate);
  while (window_.size() > static_cast<size_t>(cfg_.window)) window_.pop_front();
  ++samples_;
}

void BandwidthEstimator::add_loss(double p, bool sample_present, double now) {
  const double capped = bandwidth(now) * (p >= 1.0 ? 0.5 : 1.0 - 0.5 * p);
  if (!window_.empty() && sample_present) {
    // The report's own sample is capped.
    window_.back() = std::min(window_.back(), clamp_bw(capped));
    return;
  }
  window_.push_back(clamp_bw(capped));
  while (window_.size() > static_cast<size_t>(cfg_.window)) window_.pop_front();
  ++samples_;
}

void BandwidthEstimator::on_packets(const PacketFeedback* packets, size_t count, double now) {
  if (!packets || count == 0 || !finite(now)) return;
  std::vector<PacketFeedback> rx, lost_pk;
  rx.reserve(count);
  size_t lost = 0;
  for (size_t i = 0; i < count; ++i) {
    const PacketFeedback& p = packets[i];
    if (p.lost || !finite(p.recv_s) || !finite(p.send_s)) {
      ++lost;
      if (finite(p.send_s)) lost_pk.push_back(p);
      continue;
    }
    rx.push_back(p);
  }
  const double p_loss = static_cast<double>(lost) / count;
  // The link answered: the silence clock restarts before anything is compared.
  heard_ = true;
  last_heard_s_ = now;
  auto by_send = [](const PacketFeedback& a, const PacketFeedback& b) {
    return a.send_s < b.send_s;
  };
  std::sort(rx.begin(), rx.end(), by_send);
  std::sort(lost_pk.begin(), lost_pk.end(), by_send);
  const uint64_t before = samples_;
  size_t start = 0;
  for (size_t i = 1; i <= rx.size(); ++i) {
    if (i < rx.size() && rx[i].send_s - rx[i - 1].send_s <= cfg_.train_gap_s) continue;
    // Train rx[start, i).
    if (i - start >= 2) {
      double send_lo = rx[start].send_s, send_hi = rx[i - 1].send_s;
      double recv_lo = INFINITY, recv_hi = -INFINITY, bytes = 0.0, first_bytes = 0.0;
      for (size_t j = start; j < i; ++j) {
        if (rx[j].recv_s < recv_lo) {
          recv_lo = rx[j].recv_s;
          first_bytes = rx[j].bytes;
        }
        recv_hi = std::max(recv_hi, rx[j].recv_s);
        bytes += rx[j].bytes;
      }
      // Packets lost in the middle of the train occupied the link too (a
      // random loss after the bottleneck); congestion loss is handled by
      // the loss rule below.
      auto it = std::upper_bound(lost_pk.begin(), lost_pk.end(), rx[start], by_send);
      for (; it != lost_pk.end() && it->send_s < send_hi; ++it) bytes += it->bytes;
      const double recv_span = recv_hi - recv_lo, send_span = send_hi - send_lo;
      const double span = std::max({recv_span, send_span, cfg_.clock_resolution_s});
      // The link set the pace only if it spread the train visibly more than
      // the sender did; otherwise the sample says "at least this much".
      const bool lower =
          recv_span < kPacedMargin * send_span || recv_span < cfg_.clock_resolution_s;
      if (bytes - first_bytes > 0.0) add_rate((bytes - first_bytes) / span, lower, now);
    }
    start = i;
  }
  if (p_loss > kLossThreshold) add_loss(p_loss, samples_ > before, now);
}

void BandwidthEstimator::on_lateness(double bytes, double sent, double arrival, double now) {
  if (!finite(bytes) || !finite(sent) || !finite(arrival) || !finite(now)) return;
  heard_ = true;
  last_heard_s_ = now;
  if (bytes >= 1.0) {
    const double transfer = arrival - sent - latency(now);
    if (transfer > cfg_.clock_resolution_s)
      add_rate(bytes / transfer, false, now);
    else
      add_rate(bytes / cfg_.clock_resolution_s, true, now);
  }
}

void BandwidthEstimator::on_rtcp(double rtt, double fraction_lost, double now) {
  if (!finite(now)) return;
  heard_ = true;
  last_heard_s_ = now;
  if (finite(rtt) && rtt >= 0.0 && rtt < 60.0) {
    srtt_ = have_rtt_ ? srtt_ + (rtt - srtt_) / 8.0 : rtt;
    have_rtt_ = true;
  }
  if (finite(fraction_lost) && fraction_lost > kLossThreshold)
    add_loss(std::min(fraction_lost, 1.0), false, now);
}

double BandwidthEstimator::confidence(double now) const {
  if (!heard_ || window_.empty()) return 0.0;
  const double age = finite(now) ? now - last_heard_s_ : 0.0;
  if (age <= cfg_.hold_s) return 1.0;
  return std::exp(-(age - cfg_.hold_s) / cfg_.decay_tau_s);
}

double BandwidthEstimator::bandwidth(double now) const {
  if (window_.empty()) return cfg_.start_bandwidth_Bps;
  const double w = confidence(now);
  // Down at once, up by majority (see the header).
  const double m = std::min(median(), window_.back());
  if (w >= 1.0) return clamp_bw(m);
  return clamp_bw(std::exp(w * std::log(m) + (1.0 - w) * std::log(cfg_.start_bandwidth_Bps)));
}

double BandwidthEstimator::latency(double) const {
  return have_rtt_ ? 0.5 * srtt_ : cfg_.start_latency_s;
}

}  // namespace balance
