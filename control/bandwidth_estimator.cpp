// SPDX-License-Identifier: LGPL-2.1-or-later
// See bandwidth_estimator.h for the math; docs/design/bandwidth-estimation.md, section 7,
// for its sources and measurements.
#include "control/bandwidth_estimator.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace balance {

namespace {

constexpr double kDrainFloor = 0.1;  // of the rate, however long the queue
// A group whose receive span is below this multiple of its send span (less
// a tick) was not visibly spread by the link: the sender set its pace.
constexpr double kPacedMargin = 1.1;
// Per second, of the probe of a stream whose frames are single packets.
constexpr double kProbeGain = 2.0;
constexpr double kProbeMemory_s = 10.0;
constexpr double kProbeDelivered = 1.5;
// A group found the link busy when its first packet waited this much more
// than the base delay, beyond a busy receiver's lateness J.
constexpr double kBusyQueue_s = 0.005;

bool finite(double v) { return std::isfinite(v); }

BandwidthConfig sanitize(BandwidthConfig c) {
  if (!(c.min_bandwidth_Bps > 0.0) || !finite(c.min_bandwidth_Bps)) c.min_bandwidth_Bps = 100.0;
  if (!(c.max_bandwidth_Bps >= c.min_bandwidth_Bps) || !finite(c.max_bandwidth_Bps))
    c.max_bandwidth_Bps = std::max(1e13, c.min_bandwidth_Bps);
  if (c.window < 1) c.window = 1;
  if (!(c.hold_s >= 0.0)) c.hold_s = 0.0;
  if (!(c.decay_tau_s > 0.0)) c.decay_tau_s = 1e-3;
  if (!(c.train_gap_s >= 0.0)) c.train_gap_s = 0.0;
  if (!(c.clock_resolution_s > 0.0)) c.clock_resolution_s = 1e-6;
  if (!(c.min_sample_span_s >= 0.0)) c.min_sample_span_s = 0.0;
  if (c.max_sample_groups < 1) c.max_sample_groups = 1;
  if (!(c.max_sample_age_s >= 0.0)) c.max_sample_age_s = 0.0;
  if (!(c.decrease_factor > 0.0 && c.decrease_factor <= 1.0)) c.decrease_factor = 0.85;
  if (!(c.base_window_s > 0.0)) c.base_window_s = 10.0;
  if (!(c.stream_timeout_s > 0.0)) c.stream_timeout_s = 2.0;
  if (!(c.drain_horizon_s > 0.0)) c.drain_horizon_s = 0.5;
  if (!(c.start_latency_s >= 0.0) || !finite(c.start_latency_s)) c.start_latency_s = 0.0;
  if (!(c.packet_overhead_bytes >= 0.0 && c.packet_overhead_bytes <= 65535.0)) c.packet_overhead_bytes = 0.0;
  return c;
}

CapacitySamplerConfig sampler_config(const BandwidthConfig &c) {
  CapacitySamplerConfig s;
  s.range = {c.min_bandwidth_Bps, c.max_bandwidth_Bps};
  s.window = static_cast<size_t>(c.window);
  s.resolution_s = c.clock_resolution_s;
  s.min_span_s = c.min_sample_span_s;
  s.max_groups = c.max_sample_groups;
  s.max_age_s = c.max_sample_age_s;
  return s;
}

}  // namespace

BandwidthEstimator::BandwidthEstimator(const BandwidthConfig &config)
    : cfg_(sanitize(config)),
      range_{cfg_.min_bandwidth_Bps, cfg_.max_bandwidth_Bps},
      capacity_(sampler_config(cfg_)),
      delay_(cfg_.delay, cfg_.stream_timeout_s),
      base_(cfg_.base_window_s, cfg_.stream_timeout_s),
      rate_(range_, cfg_.decrease_factor) {
  rate_.set_start(cfg_.start_bandwidth_Bps);
}

void BandwidthEstimator::set_start_bandwidth(double b) { rate_.set_start(b); }

void BandwidthEstimator::heard(double now) {
  heard_ = true;
  last_heard_s_ = now;
}

// SRTT <- SRTT + (RTT - SRTT) / 8 (RFC 6298).
void BandwidthEstimator::observe_rtt(double rtt) {
  srtt_ = have_rtt_ ? srtt_ + (rtt - srtt_) / 8.0 : rtt;
  have_rtt_ = true;
}

void BandwidthEstimator::on_packets(const PacketFeedback *packets, size_t count, double now) {
  if (!packets || count == 0 || !finite(now)) return;
  // The link carries payload + overhead per packet: samples in link bytes
  // do not change with the packet sizes (60-byte packets of minimal frames
  // are half overhead on an Ethernet link, 1380-byte ones 4 %).
  std::vector<PacketFeedback> on_link;
  if (cfg_.packet_overhead_bytes > 0.0) {
    constexpr double kKeep = 31.0 / 32.0;
    const auto overhead = static_cast<uint32_t>(std::lround(cfg_.packet_overhead_bytes));
    on_link.assign(packets, packets + count);
    for (PacketFeedback &p : on_link) {
      share_payload_ = share_payload_ * kKeep + p.bytes;
      share_packets_ = share_packets_ * kKeep + 1.0;
      p.bytes += overhead;
    }
    packets = on_link.data();
  }
  // The rate a burst's own transmission time is measured against: the
  // capacity estimate, or the estimate B while there is none.  Not B itself:
  // after a decrease B sits below the link on purpose, and bursts measured
  // against it would read as early, a pause in the stream as a growing queue.
  const double ref = capacity_.empty() ? rate_.estimate() : capacity_.capacity();
  GroupingRule rule;
  rule.train_gap_s = cfg_.train_gap_s;
  rule.resolution_s = cfg_.clock_resolution_s;
  rule.ref_Bps = ref;
  rule.base_owd_s = base_.base();
  rule.queue_margin_s = jitter_.jitter_s();
  const GroupTail previous = tail_;
  const PacketReport report = group_packets(packets, count, rule, &previous, &tail_);
  // The link answered: the silence clock restarts before anything is compared.
  heard(now);
  // What a probe may return to: the capacity estimate's recent peak,
  // forgotten with the time constant kProbeMemory_s.  Only a full window's
  // median is a peak: the first samples of a stream started far off (a
  // token bucket passing the head of the first burst at line rate) read 2.7
  // times a 60 kB/s tbf link, and a peak remembered from them let a stream
  // held below the link by its source probe to 1.45 times it for seconds.
  if (have_report_) probe_ceiling_ *= std::exp(-std::max(0.0, now - last_report_s_) / kProbeMemory_s);
  if (capacity_.size() >= static_cast<size_t>(cfg_.window))
    probe_ceiling_ = std::max(probe_ceiling_, capacity_.capacity());
  const double gamma = delay_.threshold_s();
  bool burst_overuse = false;
  const Delivered delivered = sample_groups(report, ref, gamma, now, &burst_overuse);
  decide_rate(delivered, burst_overuse, gamma, now);
  have_report_ = true;
  last_report_s_ = now;
  rate_.apply_loss(report.loss_fraction, now);
}

// Per group: the base delay, the delay trend, and the group as a capacity
// sample (a lower bound where the sender set its pace).
BandwidthEstimator::Delivered BandwidthEstimator::sample_groups(const PacketReport &report, double ref, double gamma,
                                                                double now, bool *burst_overuse) {
  const double res = cfg_.clock_resolution_s;
  // Constant through the report: B and L change only in decide_rate.
  const double estimate = rate_.estimate();
  Delivered delivered;
  double busy_rate = 0.0;
  for (const PacketGroup &g : report.groups) {
    // The rest of a group that the report before measured (queued behind
    // it: the link was busy) counts only as delivered bytes: its first
    // packet's delay is its own frame's queue, its span a piece of the burst's.
    if (!g.continued) {
      base_.observe(g.owd_first, g.first_sent_bytes, now);
      delay_.observe(g, ref);
      delivered.fresh = true;
    }
    const bool queued = g.continued || base_.queue() > kBusyQueue_s + jitter_.jitter_s();
    const double busy = busy_.observe(g.recv_first, g.recv_last, g.received_bytes, g.first_arrival_bytes, queued);
    if (busy > 0.0) busy_rate = busy;
    if (g.continued || g.received < 2 || !(g.bytes > 0.0)) continue;
    delivered.multi = true;
    const double R = g.paced_span(), S = g.send_span();
    const double span = std::max(R, S);
    // A batched read inside the burst (PacketGroup::batched), or the whole
    // burst read in under a quarter of the time the link needs for it at the
    // capacity estimate (and two ticks) with its first packet late by more
    // than that: it waited in the receiver's socket while the rest arrived,
    // and was read with them after a stall (a link four times wider would
    // bring the first packet on time).  Its span is the receiver's stall: no
    // sample (as a sender-paced lower bound, or three in a row as a wider
    // link, such bursts restarted the capacity at 17-57 times a 2 MB/s link
    // with a heavily loaded receiver); the lateness still counts towards J.
    const double link_s = g.bytes / ref;
    const bool read_after_stall = !capacity_.empty() && R + 2.0 * res < 0.25 * link_s && base_.queue() > 0.25 * link_s;
    if (g.batched || read_after_stall) {
      jitter_.observe(R - std::max(S, link_s));
      continue;
    }
    // The first sample comes from a burst, not from a pair: a pair's one
    // interval is a single receive stamp's word, and a receiver that stamped
    // the second packet of a 276-byte pair 3.2 ms late made the capacity of
    // a 15 MB/s link 85 kB/s; every burst after it was read within a tick
    // where that capacity said 20 ms, a batched read, no sample, for 0.5 s.
    if (g.received < 3 && capacity_.empty()) continue;
    if (S >= res && R + res < kPacedMargin * S) {
      // The link did not visibly spread what the sender spread.
      capacity_.add(g.bytes / std::max(span, res), true, estimate);
      continue;
    }
    // A pair's one interval is a single receive stamp's word: a receiver
    // thread away for a moment makes it read a fraction of the link, and a
    // decrease from it would restart the capacity there.  The delivered
    // rate an overuse decreases from counts groups of three packets or more.
    if (g.received >= 3) {
      delivered.bytes += g.bytes;
      delivered.span += span;
    }
    // The burst ran later than a busy receiver's stamps run (J): the link
    // is narrower than measured, now.
    const double late = R - std::max(S, link_s);
    if (late > gamma + jitter_.jitter_s()) *burst_overuse = true;
    jitter_.observe(late);
    const bool sender_spaced = g.received < 3 && R <= kPacedMargin * S + res;
    capacity_.add_burst(g.bytes, R, span, ref, estimate, now, base_.queue() > gamma + jitter_.jitter_s(),
                        sender_spaced);
  }
  // Where the report has bursts, their dispersion measures the link; a busy
  // link's delivery rate only where it has none.
  if (busy_rate > 0.0 && !delivered.multi) {
    capacity_.push(range_.clamp(busy_rate));
    delivered.busy = true;
  }
  return delivered;
}

void BandwidthEstimator::decide_rate(const Delivered &delivered, bool burst_overuse, double gamma, double now) {
  // Only the rest of a group the report before measured: the detector, the
  // queue and the capacity have nothing new, and acting on the old state
  // again would compound its decrease report after report (single packets
  // of minimal frames behind a standing queue, a report every 2 ms, read
  // 0.78 of a 60 kB/s tbf link).
  if (!delivered.fresh) return;
  state_ = delay_.state();
  // The trendline lags (20 groups are a second at frame rate): once the
  // standing queue it saw growing is gone, there is nothing left to drain.
  // (A queue within a busy receiver's lateness J may be its stamps.)
  if (state_ == DelayState::Overuse && !(queue_delay(now) > gamma + jitter_.jitter_s())) state_ = DelayState::Normal;
  if (burst_overuse) state_ = DelayState::Overuse;
  if (state_ == DelayState::Overuse) {
    // Multiplicative decrease from what the link delivered in this report
    // (or, with no burst to measure in it, from the capacity estimate: the
    // decrease must not compound report after report of single packets).
    // The link changed: older capacity samples describe the old one.
    if (delivered.span > 0.0 && delivered.bytes > 0.0) {
      const double rate = range_.clamp(delivered.bytes / std::max(delivered.span, cfg_.clock_resolution_s));
      rate_.decrease(rate);
      capacity_.restart(rate);
    } else if (const double recent = busy_.recent_rate(); recent > 0.0) {
      // Single packets: from what the link delivered over the last 0.5 s
      // (GCC's acknowledged bitrate), not from a capacity estimate that
      // frames of another size measured.
      const double rate = range_.clamp(recent);
      rate_.decrease(rate);
      capacity_.restart(rate);
    } else {
      rate_.decrease(capacity_.empty() ? rate_.base() : capacity_.capacity());
      capacity_.drop_pool();
    }
    return;
  }
  // Frames of one packet each carry no dispersion: after a decrease the
  // stream could stay below the link for good, its frames too small to
  // show the link is wider.  While no queue stands, B probes back towards
  // the capacity estimate's recent peak (GCC's multiplicative increase,
  // draft-ietf-rmcat-gcc-02 section 5.5, here at kProbeGain).
  // A report without such a group says nothing new of the link: B is not
  // lowered to C again (that would undo the probe).
  if (!delivered.multi && have_report_ && rate_.measured()) {
    // Never beyond 1.5 times what the link delivered over the last 0.5 s
    // (GCC's bound on the increase, draft-ietf-rmcat-gcc-02 section 5.5,
    // A < 1.5 R): a stream held below B (paced by an estimate of its own, or
    // limited by its source) shows no queue however far B probes.
    const double recent = busy_.recent_rate();
    const double peak = std::max(probe_ceiling_, capacity_.empty() ? 0.0 : capacity_.capacity());
    const double ceiling = recent > 0.0 ? std::min(peak, kProbeDelivered * recent) : peak;
    if (!(queue_delay(now) > 0.5 * gamma) && state_ == DelayState::Normal)
      rate_.probe(kProbeGain, now - last_report_s_, ceiling);
    if (!capacity_.empty() && (delivered.busy || rate_.base() < capacity_.capacity()))
      rate_.follow(capacity_.capacity());
    return;
  }
  capacity_.close_stale_pool(now, rate_.estimate());
  if (!capacity_.empty()) {
    // Underuse while a queue stands: it drains; hold (no increase) until it
    // is gone.  Without one, a falling delay only says the link got wider.
    rate_.follow(capacity_.capacity(), state_ == DelayState::Underuse && queue_delay(now) > gamma);
  }
}

void BandwidthEstimator::on_lateness(double bytes, double sent, double arrival, double now) {
  if (!finite(bytes) || !finite(sent) || !finite(arrival) || !finite(now)) return;
  heard(now);
  if (bytes < 1.0) return;
  const double transfer = arrival - sent - latency(now);
  if (transfer > cfg_.clock_resolution_s)
    capacity_.add(bytes / transfer, false, rate_.estimate());
  else
    capacity_.add(bytes / cfg_.clock_resolution_s, true, rate_.estimate());
  if (!capacity_.empty()) rate_.follow(capacity_.capacity());
}

void BandwidthEstimator::on_transport(const TransportReport &r, double now) {
  if (!finite(now)) return;
  const double rate = r.delivery_rate_Bps;
  if (finite(rate) && rate > 0.0 && !r.app_limited) {
    // Only a backlogged sample says something about the link; reports of a
    // stream that fits count as silence.
    heard(now);
    capacity_.push(rate);
    rate_.follow(capacity_.capacity());
  }
  const double rtt = r.min_rtt_s;
  const bool rtt_known = finite(rtt) && rtt > 0.0 && rtt < 60.0;
  if (rtt_known) observe_rtt(rtt);
  // A byte written now waits backlog / C less the part of the backlog that
  // is the link's own pipe.
  const double c = range_.clamp(rate_.base());
  const double backlog = finite(r.backlog_bytes) ? std::max(0.0, r.backlog_bytes) : 0.0;
  const double q = backlog / c - (rtt_known ? rtt : 0.0);
  // Bounded like the delay trend's: a longer one is a stall, not a queue to drain.
  transport_queue_s_ = std::clamp(q, 0.0, cfg_.stream_timeout_s);
}

void BandwidthEstimator::on_rtcp(double rtt, double fraction_lost, double now) {
  if (!finite(now)) return;
  heard(now);
  if (finite(rtt) && rtt >= 0.0 && rtt < 60.0) observe_rtt(rtt);
  rate_.apply_loss(fraction_lost, now);
}

double BandwidthEstimator::confidence(double now) const {
  if (!heard_ || !rate_.measured()) return 0.0;
  const double age = finite(now) ? now - last_heard_s_ : 0.0;
  if (age <= cfg_.hold_s) return 1.0;
  return std::exp(-(age - cfg_.hold_s) / cfg_.decay_tau_s);
}

double BandwidthEstimator::bandwidth(double now) const {
  if (!rate_.measured()) return rate_.start();
  const double w = confidence(now);
  // What is left for new frames while a standing queue q drains: the backlog
  // goes first, so over the drain horizon H only C (1 - q / H).
  const double q = std::max(queue_delay(now), transport_queue(now));
  const double drain = std::max(kDrainFloor, 1.0 - q / cfg_.drain_horizon_s);
  const double m = range_.clamp(rate_.estimate() * drain);
  if (w >= 1.0) return m;
  return range_.clamp(std::exp(w * std::log(m) + (1.0 - w) * std::log(rate_.start())));
}

double BandwidthEstimator::payload_share() const {
  if (!(cfg_.packet_overhead_bytes > 0.0) || !(share_packets_ > 0.0)) return 1.0;
  const double link = share_payload_ + share_packets_ * cfg_.packet_overhead_bytes;
  return link > 0.0 ? share_payload_ / link : 1.0;
}

LinkEstimate BandwidthEstimator::estimate(double now) const {
  const double b = rate_.measured() ? range_.clamp(bandwidth(now) * payload_share()) : bandwidth(now);
  return {b, latency(now)};
}

double BandwidthEstimator::queue_delay(double now) const { return base_.queue() * confidence(now); }

double BandwidthEstimator::transport_queue(double now) const { return transport_queue_s_ * confidence(now); }

double BandwidthEstimator::latency(double) const { return have_rtt_ ? 0.5 * srtt_ : cfg_.start_latency_s; }

}  // namespace balance
