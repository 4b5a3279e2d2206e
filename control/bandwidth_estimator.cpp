// See bandwidth_estimator.h for the math and its sources.
#include "control/bandwidth_estimator.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {
constexpr double kLossThreshold = 0.1;  // GCC: above, the loss limit falls
constexpr double kLossFree = 0.02;      // GCC: below, it is lifted
constexpr double kLossInterval_s = 0.3;
constexpr double kDrainFloor = 0.1;  // of the rate, however long the queue
constexpr double kPacedMargin = 1.1;
// A burst whose span is off by more than this fraction (and two clock ticks)
// from what the capacity estimate predicts is a receiver hiccup (a thread
// that woke late stretches a burst; one that woke late for its first packet
// compresses it), unless kOutlierRun bursts in a row are off the same way.
constexpr double kOutlierFraction = 0.5;
constexpr int kOutlierRun = 3;
bool finite(double v) { return std::isfinite(v); }
}  // namespace

// One send burst of a report (received packets only; see the header).
struct BandwidthEstimator::Group {
  size_t received = 0;
  double send_first = 0.0, send_last = 0.0;  // send times of its first and last packet
  double recv_first = 0.0, recv_last = 0.0;  // its first and last arrival
  double owd_first = 0.0;                    // arrival - send of the first packet sent
  double first_sent_bytes = 0.0;             // its size
  double bytes = 0.0;                        // after the first arrival, lost ones inside included
  double recv_span() const { return recv_last - recv_first; }
  double send_span() const { return send_last - send_first; }
};

BandwidthEstimator::BandwidthEstimator(const BandwidthConfig &config) : cfg_(config), gradient_(config.delay) {
  if (!(cfg_.min_bandwidth_Bps > 0.0) || !finite(cfg_.min_bandwidth_Bps)) cfg_.min_bandwidth_Bps = 100.0;
  if (!(cfg_.max_bandwidth_Bps >= cfg_.min_bandwidth_Bps) || !finite(cfg_.max_bandwidth_Bps))
    cfg_.max_bandwidth_Bps = std::max(1e13, cfg_.min_bandwidth_Bps);
  if (cfg_.window < 1) cfg_.window = 1;
  if (!(cfg_.hold_s >= 0.0)) cfg_.hold_s = 0.0;
  if (!(cfg_.decay_tau_s > 0.0)) cfg_.decay_tau_s = 1e-3;
  if (!(cfg_.train_gap_s >= 0.0)) cfg_.train_gap_s = 0.0;
  if (!(cfg_.clock_resolution_s > 0.0)) cfg_.clock_resolution_s = 1e-6;
  if (!(cfg_.min_sample_span_s >= 0.0)) cfg_.min_sample_span_s = 0.0;
  if (cfg_.max_sample_groups < 1) cfg_.max_sample_groups = 1;
  if (!(cfg_.max_sample_age_s >= 0.0)) cfg_.max_sample_age_s = 0.0;
  if (!(cfg_.decrease_factor > 0.0 && cfg_.decrease_factor <= 1.0)) cfg_.decrease_factor = 0.85;
  if (!(cfg_.base_window_s > 0.0)) cfg_.base_window_s = 10.0;
  if (!(cfg_.stream_timeout_s > 0.0)) cfg_.stream_timeout_s = 2.0;
  if (!(cfg_.drain_horizon_s > 0.0)) cfg_.drain_horizon_s = 0.5;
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

double BandwidthEstimator::capacity() const {
  if (window_.empty()) return 0.0;
  std::vector<double> v(window_.begin(), window_.end());
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  const double hi = v[m];
  const double lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lo + hi);
}

double BandwidthEstimator::rate_estimate() const {
  double b = have_rate_ ? rate_ : cfg_.start_bandwidth_Bps;
  if (have_loss_limit_) b = std::min(b, loss_limit_);
  return clamp_bw(b);
}

void BandwidthEstimator::push_sample(double rate) {
  window_.push_back(clamp_bw(rate));
  while (window_.size() > static_cast<size_t>(cfg_.window)) window_.pop_front();
  ++samples_;
}

void BandwidthEstimator::add_rate(double rate, bool lower_bound) {
  if (!(rate > 0.0)) return;
  // An application-limited sample says "at least this much" (BBR's rule).
  if (lower_bound && clamp_bw(rate) <= rate_estimate()) return;
  push_sample(rate);
}

void BandwidthEstimator::apply_loss(double p, double now) {
  if (!finite(p) || p < 0.0) return;
  p = std::min(p, 1.0);
  if (p > kLossThreshold) {
    // At most one decrease per kLossInterval_s (libwebrtc's
    // kBweDecreaseInterval): reports come once per frame, and 20 reports a
    // second compounding (1 - p/2) would take any lossy link to the floor
    // within a second.
    if (!have_loss_limit_ || !(now - loss_since_ < kLossInterval_s)) {
      loss_limit_ = clamp_bw(rate_estimate() * (1.0 - 0.5 * p));
      loss_since_ = now;
      ++samples_;
    }
    have_loss_limit_ = true;
  } else if (p < kLossFree) {
    have_loss_limit_ = false;
  }
}

void BandwidthEstimator::note_base_delay(double owd, double first_bytes, double now) {
  // Sliding minimum over base_window_s (a deque of increasing delays) of the
  // larger of two consecutive groups' delays: a real fall of the base (a
  // queue gone) lasts, one corrupt receive time does not set it.  Only
  // groups that start with a full-size packet set it: a frame of one small
  // packet spends less time on the link, which is no shorter queue.
  largest_first_ = std::max(largest_first_, first_bytes);
  if (first_bytes >= 0.9 * largest_first_) {
    // (The very first group counts alone: the stream may never be without a
    // queue again; a corrupt one is undone by the reset below.)
    const double confirmed = have_owd_ ? std::max(owd, last_owd_) : owd;
    // A "queue" beyond the stream timeout is a clock that jumped, or a base
    // set by corrupt times: the base starts over.
    if (!owd_.empty() && confirmed - owd_.front().second > cfg_.stream_timeout_s) owd_.clear();
    while (!owd_.empty() && owd_.back().second >= confirmed) owd_.pop_back();
    owd_.emplace_back(now, confirmed);
    while (owd_.size() > 1 && owd_.front().first < now - cfg_.base_window_s) owd_.pop_front();
  }
  last_owd_ = owd;
  have_owd_ = true;
}

void BandwidthEstimator::observe_delay(const Group &g, double ref) {
  const double owd_last = g.recv_last - g.send_last;
  if (have_prev_ && g.send_last > prev_send_) {
    const double send_delta = g.send_last - prev_send_;
    if (send_delta > cfg_.stream_timeout_s) {
      gradient_.reset();  // a pause: the old trend says nothing about now
    } else {
      // Both groups corrected with the same rate, so that a new estimate
      // does not itself read as a delay change.
      const double d = (owd_last - prev_owd_last_) - (g.bytes - prev_bytes_) / ref;
      // A jump beyond any queue is a clock that jumped (libwebrtc's
      // InterArrival resets at 3 s): start the trend over.
      if (std::fabs(d) > cfg_.stream_timeout_s)
        gradient_.reset();
      else
        gradient_.update(d, g.recv_last, send_delta);
    }
  }
  if (!have_prev_ || g.send_last > prev_send_) {  // a reordered older group is not a reference
    have_prev_ = true;
    prev_owd_last_ = owd_last;
    prev_bytes_ = g.bytes;
    prev_send_ = g.send_last;
  }
}

bool BandwidthEstimator::outlier(double bytes, double span, double ref) {
  const double expected = bytes / ref;
  // Only a burst long enough to time (2 ticks at the capacity estimate) can
  // be judged; shorter ones are the pooling's job.
  if (window_.empty() || expected < 2.0 * cfg_.clock_resolution_s) return false;
  const double band = std::max(kOutlierFraction * expected, 2.0 * cfg_.clock_resolution_s);
  const int dir = span > expected + band ? -1 : span < expected - band ? 1 : 0;
  if (dir == 0) {
    outlier_run_ = 0;
    return false;
  }
  if (dir != outlier_dir_ || outlier_run_ == 0) {
    outlier_dir_ = dir;
    outlier_run_ = 0;
    outlier_bytes_ = outlier_span_ = 0.0;
  }
  outlier_bytes_ += bytes;
  outlier_span_ += span;
  if (++outlier_run_ >= kOutlierRun) {
    // Not a hiccup: the link changed by more than the factor.  Its samples
    // replace the old ones, and the pool of the old link is dropped.
    window_.assign(1, clamp_bw(outlier_bytes_ / std::max(outlier_span_, cfg_.clock_resolution_s)));
    ++samples_;
    pool_bytes_ = pool_span_ = 0.0;
    pool_groups_ = 0;
    outlier_run_ = 0;
  }
  return true;
}

void BandwidthEstimator::on_packets(const PacketFeedback *packets, size_t count, double now) {
  if (!packets || count == 0 || !finite(now)) return;
  std::vector<PacketFeedback> rx, lost_pk;
  rx.reserve(count);
  size_t lost = 0;
  for (size_t i = 0; i < count; ++i) {
    const PacketFeedback &p = packets[i];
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
  auto by_send = [](const PacketFeedback &a, const PacketFeedback &b) { return a.send_s < b.send_s; };
  std::sort(rx.begin(), rx.end(), by_send);
  std::sort(lost_pk.begin(), lost_pk.end(), by_send);

  const double res = cfg_.clock_resolution_s;
  // The rate a burst's own transmission time is measured against: the
  // capacity estimate, or the estimate B while there is none.  Not B itself:
  // after a decrease B sits below the link on purpose, and bursts measured
  // against it would read as early, a pause in the stream as a growing queue.
  const double ref = window_.empty() ? rate_estimate() : capacity();
  const double gamma = gradient_.threshold_ms() * 1e-3;
  double report_bytes = 0.0, report_span = 0.0;  // link-paced groups of this report
  bool burst_overuse = false;
  size_t start = 0;
  for (size_t i = 1; i <= rx.size(); ++i) {
    if (i < rx.size() && rx[i].send_s - rx[i - 1].send_s <= cfg_.train_gap_s) continue;
    // Group rx[start, i).
    Group g;
    g.received = i - start;
    g.send_first = rx[start].send_s;
    g.send_last = rx[i - 1].send_s;
    g.owd_first = rx[start].recv_s - rx[start].send_s;
    g.first_sent_bytes = rx[start].bytes;
    g.recv_first = INFINITY;
    g.recv_last = -INFINITY;
    double total = 0.0, first_bytes = 0.0;
    for (size_t j = start; j < i; ++j) {
      if (rx[j].recv_s < g.recv_first) {
        g.recv_first = rx[j].recv_s;
        first_bytes = rx[j].bytes;
      }
      g.recv_last = std::max(g.recv_last, rx[j].recv_s);
      total += rx[j].bytes;
    }
    // Packets lost in the middle of the group occupied the link too.
    auto it = std::upper_bound(lost_pk.begin(), lost_pk.end(), rx[start], by_send);
    for (; it != lost_pk.end() && it->send_s < g.send_last; ++it) total += it->bytes;
    g.bytes = total - first_bytes;
    // A token bucket's burst (a router's or tc tbf's `burst`): the packets
    // that arrive in the first arrival's clock tick while the rest of the
    // group comes spaced by more than two ticks a packet passed on tokens,
    // ahead of the link's pace, and say nothing of its rate.  Counted, they
    // made the dispersion of a small frame read (n - 1) / (n - k) of the rate
    // (k packets in the burst): 1.17 for the 8 packets of a 4.7 kB frame
    // behind tbf's two-packet bucket at 0.3 MB/s (docs/results.md, "Bandwidth
    // from the network").  On a link that the tick cannot resolve packet by
    // packet (two ticks a packet or less) nothing is taken out.
    double lead_bytes = -first_bytes;  // the first tick's bytes beyond the first arrival (already out of b)
    size_t lead = 0;                   // packets in the first tick, the first arrival included
    for (size_t j = start; j < i; ++j)
      if (rx[j].recv_s - g.recv_first < 0.5 * res) lead_bytes += rx[j].bytes, ++lead;
    const size_t rest = g.received - lead;
    const double r_span = g.recv_span();
    const bool bucket = lead >= 2 && rest >= 2 && r_span > 2.0 * res * static_cast<double>(rest);
    // Where the tick cannot resolve the packets (a fast link), the burst
    // hides among the first tick's paced packets: the whole first tick is
    // left out, b counting what arrived after it and the span running from
    // its end, t_last - t_first - tick / 2 (the expected time between the
    // first tick's end and the last arrival, for receive times rounded or
    // truncated to the tick).  Groups of at least 2.5 ticks only.
    const bool fast_burst = !bucket && lead >= 2 && r_span >= 2.5 * res;
    double span_cut = 0.0;
    if (bucket || fast_burst) g.bytes -= lead_bytes;
    if (fast_burst) span_cut = 0.5 * res;
    start = i;

    note_base_delay(g.owd_first, g.first_sent_bytes, now);
    observe_delay(g, ref);
    if (g.received < 2 || !(g.bytes > 0.0)) continue;
    const double R = g.recv_span() - span_cut, S = g.send_span();
    const double span = std::max(R, S);
    if (S >= res && R + res < kPacedMargin * S) {
      // The link did not visibly spread what the sender spread.
      add_rate(g.bytes / std::max(span, res), true);
      continue;
    }
    report_bytes += g.bytes;
    report_span += span;
    // The burst ran late by more than the threshold: the link is narrower
    // than measured, now (see the header, 2.).
    if (R - std::max(S, g.bytes / ref) > gamma) burst_overuse = true;
    // A burst that arrived within one tick says only C > b / tick (the old
    // rule for an unlimited link); it is pooled too, as the tick quantizes
    // short bursts on a slower link the same way.  One that should have
    // taken two ticks or more at the capacity estimate is rather a receiver
    // that read it late and all at once (the outlier rule's case).
    if (R < res && (window_.empty() || g.bytes / ref < 2.0 * res)) add_rate(g.bytes / res, true);
    if (outlier(g.bytes, span, ref)) continue;
    if (pool_groups_ == 0) pool_since_ = now;
    pool_bytes_ += g.bytes;
    pool_span_ += span;
    ++pool_groups_;
    if (pool_span_ >= cfg_.min_sample_span_s || pool_groups_ >= cfg_.max_sample_groups) {
      add_rate(pool_bytes_ / std::max(pool_span_, res), pool_span_ < res);
      pool_bytes_ = pool_span_ = 0.0;
      pool_groups_ = 0;
    }
  }

  state_ = gradient_.state();
  // The trendline lags (20 groups are a second at frame rate): once the
  // standing queue it saw growing is gone, there is nothing left to drain.
  if (state_ == DelayState::Overuse && !(queue_delay(now) > gamma)) state_ = DelayState::Normal;
  if (burst_overuse) state_ = DelayState::Overuse;
  if (state_ == DelayState::Overuse) {
    // Multiplicative decrease from what the link delivered in this report
    // (or, with no burst to measure in it, from the capacity estimate: the
    // decrease must not compound report after report of single packets).
    const double current = have_rate_ ? rate_ : cfg_.start_bandwidth_Bps;  // B, the loss limit apart
    if (report_span > 0.0 && report_bytes > 0.0) {
      const double delivered = clamp_bw(report_bytes / std::max(report_span, res));
      rate_ = clamp_bw(std::min(current, cfg_.decrease_factor * delivered));
      window_.assign(1, delivered);
    } else {
      rate_ = clamp_bw(std::min(current, cfg_.decrease_factor * (window_.empty() ? current : capacity())));
    }
    have_rate_ = true;
    pool_bytes_ = pool_span_ = 0.0;
    pool_groups_ = 0;
    ++overuse_events_;
    ++samples_;
  } else {
    // A pool that waited long enough, or the very first sample (a noisy
    // measurement beats the configured guess), closes with the report.
    if (pool_groups_ > 0 && (window_.empty() || now - pool_since_ >= cfg_.max_sample_age_s)) {
      add_rate(pool_bytes_ / std::max(pool_span_, res), pool_span_ < res);
      pool_bytes_ = pool_span_ = 0.0;
      pool_groups_ = 0;
    }
    if (!window_.empty()) {
      const double c = capacity();
      // Underuse while a queue stands: it drains; hold (no increase) until it
      // is gone.  Without one, a falling delay only says the link got wider.
      const bool hold = state_ == DelayState::Underuse && queue_delay(now) > gamma;
      rate_ = hold && have_rate_ ? std::min(rate_, c) : c;
      have_rate_ = true;
    }
  }
  apply_loss(p_loss, now);
}

void BandwidthEstimator::on_lateness(double bytes, double sent, double arrival, double now) {
  if (!finite(bytes) || !finite(sent) || !finite(arrival) || !finite(now)) return;
  heard_ = true;
  last_heard_s_ = now;
  if (bytes < 1.0) return;
  const double transfer = arrival - sent - latency(now);
  if (transfer > cfg_.clock_resolution_s)
    add_rate(bytes / transfer, false);
  else
    add_rate(bytes / cfg_.clock_resolution_s, true);
  if (!window_.empty()) {
    rate_ = capacity();
    have_rate_ = true;
  }
}

void BandwidthEstimator::on_transport(const TransportReport &r, double now) {
  if (!finite(now)) return;
  const double rate = r.delivery_rate_Bps;
  if (finite(rate) && rate > 0.0 && !r.app_limited) {
    // Only a backlogged sample says something about the link; reports of a
    // stream that fits count as silence (see the header, 7.).
    heard_ = true;
    last_heard_s_ = now;
    push_sample(rate);
    rate_ = capacity();
    have_rate_ = true;
  }
  const double rtt = r.min_rtt_s;
  const bool rtt_known = finite(rtt) && rtt > 0.0 && rtt < 60.0;
  if (rtt_known) {
    srtt_ = have_rtt_ ? srtt_ + (rtt - srtt_) / 8.0 : rtt;
    have_rtt_ = true;
  }
  const double c = clamp_bw(have_rate_ ? rate_ : cfg_.start_bandwidth_Bps);
  const double backlog = finite(r.backlog_bytes) ? std::max(0.0, r.backlog_bytes) : 0.0;
  const double q = backlog / c - (rtt_known ? rtt : 0.0);
  // Bounded like the delay trend's: a longer one is a stall, not a queue to drain.
  transport_queue_s_ = std::clamp(q, 0.0, cfg_.stream_timeout_s);
}

void BandwidthEstimator::on_rtcp(double rtt, double fraction_lost, double now) {
  if (!finite(now)) return;
  heard_ = true;
  last_heard_s_ = now;
  if (finite(rtt) && rtt >= 0.0 && rtt < 60.0) {
    srtt_ = have_rtt_ ? srtt_ + (rtt - srtt_) / 8.0 : rtt;
    have_rtt_ = true;
  }
  apply_loss(fraction_lost, now);
}

double BandwidthEstimator::confidence(double now) const {
  if (!heard_ || !(have_rate_ || have_loss_limit_)) return 0.0;
  const double age = finite(now) ? now - last_heard_s_ : 0.0;
  if (age <= cfg_.hold_s) return 1.0;
  return std::exp(-(age - cfg_.hold_s) / cfg_.decay_tau_s);
}

double BandwidthEstimator::bandwidth(double now) const {
  if (!(have_rate_ || have_loss_limit_)) return cfg_.start_bandwidth_Bps;
  const double w = confidence(now);
  // What is left for new frames while a standing queue q drains: the backlog
  // goes first, so over the drain horizon H only C (1 - q / H) (see the header, 5.).
  const double q = std::max(queue_delay(now), transport_queue(now));
  const double drain = std::max(kDrainFloor, 1.0 - q / cfg_.drain_horizon_s);
  const double m = clamp_bw(rate_estimate() * drain);
  if (w >= 1.0) return m;
  return clamp_bw(std::exp(w * std::log(m) + (1.0 - w) * std::log(cfg_.start_bandwidth_Bps)));
}

double BandwidthEstimator::queue_delay(double now) const {
  if (!have_owd_ || owd_.empty()) return 0.0;
  const double q = last_owd_ - owd_.front().second;
  if (!(q > 0.0) || !finite(q)) return 0.0;
  return q * confidence(now);
}

double BandwidthEstimator::transport_queue(double now) const { return transport_queue_s_ * confidence(now); }

double BandwidthEstimator::latency(double) const { return have_rtt_ ? 0.5 * srtt_ : cfg_.start_latency_s; }

}  // namespace balance
