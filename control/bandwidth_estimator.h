// Bandwidth and latency estimation from abstract network feedback (version 2).
//
// Observations (each carries the caller's clock "now", in seconds):
//  (a) packet feedback as RTP transport-wide congestion control (TWCC)
//      reports it: per packet its size, send time (sender clock) and receive
//      time (receiver clock) or "lost";
//  (b) lateness of buffers of known size, as GStreamer QoS reports it: a
//      buffer of `bytes` handed to the network at `sent` arrived at
//      `arrival` (for a QoS event: the buffer's running time plus its
//      jitter, in the sender's clock domain);
//  (c) RTCP receiver reports: round trip time and fraction lost;
//  (d) what a transport with its own congestion control reports about its
//      connection (TCP_INFO on Linux: the latest delivery-rate sample and
//      whether it was application-limited, the least round trip, the bytes
//      written but not yet acknowledged);
//  and a configured start value used until feedback arrives.
// Only differences within one clock are used, so sender and receiver clocks
// need not agree.
//
// Groups.  The received packets of a report, ordered by send time, are cut
// into groups wherever two send times are more than train_gap_s (2 ms) apart:
// a video frame leaves as one burst, so a group is a frame (GCC's "packet
// group", draft-ietf-rmcat-gcc-02 section 5.1, whose 5 ms burst time plays
// the same part).  Per group: b = its bytes after the first arrival (packets
// lost between its first and last send time count as sent through the link:
// random loss after the bottleneck must not read as less capacity), the
// receive span R (first to last arrival), the send span S.
//
// 1. Capacity from burst dispersion (packet-pair / train dispersion; BBR's
//    delivery rate, Cardwell et al. 2016).  A burst sent faster than the
//    bottleneck leaves it spaced by packet size / capacity, whatever the
//    stream's average rate, so  C = b / max(R, S).  Corrections of v1:
//    * TWCC quantizes receive times to 250 us, so a 14 kB frame at 20 MB/s
//      (0.7 ms) reads anywhere from 0.5 to 1 ms.  The rounding error of a
//      difference is unbiased, so samples are ratios of sums: groups are
//      pooled until their spans add up to min_sample_span_s (2.5 ms, 10
//      ticks), C_j = sum b / sum max(R, S); pooling also stops after
//      max_sample_groups groups or max_sample_age_s, and the first sample
//      closes with its report.  The v1 ratio per frame, with spans below one
//      tick read as lower bounds, threw away the frames that quantized short
//      and kept those that quantized long.
//    * A receiver thread that woke up late stretches a burst (it read the
//      last packets late) or compresses it (it read the first one late and
//      the rest at once).  A burst whose span is off from b / C (the capacity
//      estimate) by more than half, and two ticks, stays out of the pool;
//      three in a row off the same way are a link that changed, and their
//      pooled rate replaces the samples.
//    * A token bucket in front of the link (a router's burst, tc tbf's
//      `burst`) passes the first packets of a burst at once: they read
//      (n - 1) / (n - k) of the rate for n packets with k in the bucket
//      (1.12-1.17 on eval-bench's netns link).  So the packets that arrive in
//      the first arrival's tick are left out of b as well (v2.1): where the
//      rest come more than two ticks a packet apart, with the span as it is;
//      where the tick cannot resolve the packets (a fast link) and the group
//      spans at least 2.5 ticks, with the span from the first tick's end,
//      R - tick / 2 (its expectation for receive times rounded or truncated
//      to the tick).
//    * A group is a lower bound (the sender, not the link, set its pace: an
//      application-limited sample, BBR's rule) only when the link visibly
//      did not spread it: S >= 1 tick and R + 1 tick < 1.1 S; so is b / tick
//      for a burst that arrived within one tick (and should have, at the
//      capacity estimate).  A lower bound enters only when it exceeds the
//      estimate.
//    The capacity estimate is the median of the last `window` (5) samples.
//    v1 took min(median, latest): every low sample (a receiver thread that
//    read one packet late) pulled the estimate down, so it sat in the lower
//    tail of its own noise; drops are now the delay detector's job (2.).
// 2. Delay gradient (GCC: Carlucci et al. 2016; draft-ietf-rmcat-gcc-02;
//    control/delay_gradient.h).  Group i's delay is that of its last packet
//    less the time its own burst needs at the capacity estimate C^ (the
//    estimate B before there is one):
//      q_i = (t_last - T_last) - b_i / C^,     d_i = q_i - q_{i-1}
//    with the same C^ for both groups, so that a new estimate does not read
//    as a delay change (GCC times a group by its last packet; its pacer
//    spreads a frame, ours does not, and without the correction a larger
//    frame would read as a growing queue).  With C^ = C, d is the change of
//    the queue the groups found; with C < C^ the burst itself runs late by
//    b (1/C - 1/C^).  The trendline filter and adaptive threshold gamma of
//    delay_gradient.h give overuse / normal / underuse; trendline overuse
//    counts only while a standing queue above gamma is measured (5.: the
//    trend lags by up to 20 groups), and a jump of d beyond the stream
//    timeout restarts it (a clock that jumped, as libwebrtc's InterArrival
//    resets).  Besides, a single burst that took more than gamma longer than
//    the capacity predicts, R - max(S, b / C^) > gamma, is overuse at once:
//    the report of the first frame sent into a narrower link shows it, where
//    the trendline over frame-rate groups needs several.
// 3. Rate control (GCC's AIMD, draft section 5.5, with the measured capacity
//    as the ceiling of the increase):
//    * overuse: B <- min(B, beta R_r), beta = 0.85, R_r the delivery rate
//      of the report's link-paced groups (sum b / sum max(R, S); without
//      one, the capacity estimate, so that the decrease does not compound
//      over reports of single packets); the capacity samples are replaced by
//      R_r (the link changed; older samples describe the old one) and the
//      pooled sample is dropped;
//    * underuse while a standing queue stands (it drains): hold,
//      B <- min(B, capacity);
//    * otherwise: B <- capacity estimate (up or down).
//    So a queue building in a router shows as a rising delay before any
//    packet is lost, and the estimate returns to the measured capacity once
//    the queue is gone.
// 4. Loss (GCC's loss-based controller, draft section 6): a report (or RTCP
//    receiver report) with fraction lost p > 0.1 sets the loss limit
//    L <- min(L, B) (1 - p / 2), at most once per 0.3 s (libwebrtc's
//    decrease interval; one report per frame would compound 20 times a
//    second); a report with p < 0.02 lifts it (the delay and capacity
//    measurements govern again); in between L holds.  The estimate is min(B, L).
// 5. Latency and the standing queue.  Latency (one way) is SRTT / 2 from RTCP,
//    SRTT <- SRTT + (RTT - SRTT) / 8 (RFC 6298), or the start value; nothing
//    is learned about it from (b).  The standing queue q is the latest
//    group's first-packet delay above the base delay, the least one of the
//    last base_window_s (as LEDBAT and BBR take it; from two groups in a row
//    and full-size first packets only, and restarted when q would exceed the
//    stream timeout, which is a clock that jumped).  The frames already in
//    flight when a link narrows leave such a queue, and at exactly the
//    capacity it would never drain; so the rate offered for new frames is
//      bandwidth = B (1 - q / H),  H = drain_horizon_s (0.5 s), at least 0.1 B,
//    which drains it with time constant H.  (q is not added to the latency:
//    a latency above the target makes the controller send at once, and a
//    source that then renders the next frame at once floods the queue.)
// 6. Silence: with no feedback the estimate is held for hold_s, then drifts
//    geometrically back to the start value,
//      B(now) = B^w B_start^(1 - w),  w = exp(-(age - hold_s) / decay_tau_s),
//    so it never collapses to zero (nor explodes) and returns to the
//    configured value only slowly; q fades with w.
// 7. Transport reports (d).  A delivery-rate sample taken while the sender
//    was backlogged (not application-limited) is the connection's throughput
//    at the bottleneck: a capacity sample, as a TWCC one.  Application-limited
//    samples are ignored, not taken as lower bounds: a frame leaves as a
//    burst into an idle connection, a token-bucket link lets the head of the
//    burst through at line rate, and those samples read 5 to 30 times the
//    bucket's rate (docs/balanceenc-control.md, measured on netns / tc tbf).
//    So the TCP estimate follows a narrower link within a few reports, and
//    reports without a backlogged sample count as silence (6.): an estimate
//    that a slow receiver or a narrow moment pulled down drifts back towards
//    the start value until frames fill the link again and are measured, a
//    slow probe (after hold_s, some 7 % per second at first for a start
//    value 4 times the estimate).  The least round trip
//    gives the latency (as (c), the propagation part only), and the backlog
//    is a standing queue of its own: a byte written now waits
//    backlog / C - min_rtt (the part of the backlog that is the link's own
//    pipe does not wait), drained through the rate as in 5.
// Everything is clamped to [min, max] bandwidth, so a start value of 0 or
// infinity, or feedback of one byte in a nanosecond, still gives a usable
// finite number.  Lateness samples (b): bytes / (arrival - sent - latency)
// is a capacity sample (a lower bound below the clock resolution).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include "control/compression_control.h"
#include "control/delay_gradient.h"

namespace balance {

struct PacketFeedback {
  uint32_t bytes = 0;
  double send_s = 0.0;  // sender clock
  double recv_s = 0.0;  // receiver clock; ignored when lost
  bool lost = false;
};

// One transport report (d); zeros where the transport does not say.
struct TransportReport {
  double delivery_rate_Bps = 0.0;  // the latest rate sample; 0: none new since the last report
  bool app_limited = true;         // the sender ran out of data while the sample was taken
  double min_rtt_s = 0.0;          // least round trip of the connection
  double backlog_bytes = 0.0;      // written, not yet acknowledged (send buffer and in flight)
};

struct BandwidthConfig {
  double start_bandwidth_Bps = 2e6;
  double start_latency_s = 0.005;
  double min_bandwidth_Bps = 100.0;
  double max_bandwidth_Bps = 1e13;
  int window = 5;
  double hold_s = 2.0;
  double decay_tau_s = 20.0;
  double train_gap_s = 0.002;          // a send gap that ends a group
  double clock_resolution_s = 250e-6;  // TWCC's receive delta unit
  double min_sample_span_s = 0.0025;   // pooled spans of one capacity sample (10 ticks)
  int max_sample_groups = 16;
  double max_sample_age_s = 0.5;
  double decrease_factor = 0.85;  // GCC's beta
  double base_window_s = 10.0;    // of the base delay
  double stream_timeout_s = 2.0;  // a longer pause restarts the delay trend
  double drain_horizon_s = 0.5;   // a standing queue drains with this time constant
  DelayGradientConfig delay;
};

class BandwidthEstimator {
 public:
  explicit BandwidthEstimator(const BandwidthConfig &config = {});

  // The configured start / fallback value (e.g. a property changed live).
  void set_start_bandwidth(double bytes_per_s);

  void on_packets(const PacketFeedback *packets, size_t count, double now_s);
  void on_packets(const std::vector<PacketFeedback> &p, double now_s) { on_packets(p.data(), p.size(), now_s); }
  void on_lateness(double bytes, double sent_s, double arrival_s, double now_s);
  void on_rtcp(double rtt_s, double fraction_lost, double now_s);
  void on_transport(const TransportReport &report, double now_s);

  double bandwidth(double now_s) const;
  double latency(double now_s) const;
  // Whether latency() is measured (RTCP or a transport's round trip) rather
  // than the start value.
  bool latency_measured() const { return have_rtt_; }
  // 1 while feedback is recent, falling to 0 through silence; 0 before any.
  double confidence(double now_s) const;
  LinkEstimate estimate(double now_s) const { return {bandwidth(now_s), latency(now_s)}; }
  // Feedback that moved the estimate's basis: capacity samples, entered lower
  // bounds, overuse decreases and loss limits.
  uint64_t samples() const { return samples_; }

  // Diagnostics: the delay detector's state after the latest report, how
  // often it signalled overuse, the capacity estimate (median of the
  // samples; 0 before any) and the standing queue q (s; see 5.).
  DelayState delay_state() const { return state_; }
  uint64_t overuse_events() const { return overuse_events_; }
  double capacity() const;
  double queue_delay(double now_s) const;
  // The standing queue from the latest transport report (s; see 7.).
  double transport_queue(double now_s) const;

 private:
  struct Group;
  double clamp_bw(double b) const;
  double rate_estimate() const;  // min(B, L) before the silence drift
  void push_sample(double rate);
  void add_rate(double rate, bool lower_bound);
  void apply_loss(double fraction, double now_s);
  void observe_delay(const Group &g, double ref_rate);
  void note_base_delay(double owd, double first_bytes, double now_s);
  bool outlier(double bytes, double span, double ref_rate);

  BandwidthConfig cfg_;
  DelayGradient gradient_;
  std::deque<double> window_;  // capacity samples
  double rate_ = 0.0;          // B; meaningful once have_rate_
  bool have_rate_ = false;
  double loss_limit_ = 0.0;  // L; meaningful while have_loss_limit_
  bool have_loss_limit_ = false;
  double loss_since_ = 0.0;  // its last decrease
  // The pooled capacity sample in progress.
  double pool_bytes_ = 0.0, pool_span_ = 0.0, pool_since_ = 0.0;
  int pool_groups_ = 0;
  // Bursts far off the capacity estimate, in a row and the same way.
  int outlier_run_ = 0, outlier_dir_ = 0;
  double outlier_bytes_ = 0.0, outlier_span_ = 0.0;
  // The previous group of the delay gradient.
  bool have_prev_ = false;
  double prev_owd_last_ = 0.0, prev_bytes_ = 0.0, prev_send_ = 0.0;
  DelayState state_ = DelayState::Normal;
  uint64_t overuse_events_ = 0;
  // Base (least) one-way delay of recent groups' first packets, and the latest.
  std::deque<std::pair<double, double>> owd_;  // (now, owd), increasing owd
  double last_owd_ = 0.0;
  bool have_owd_ = false;
  double largest_first_ = 0.0;  // bytes of the largest first packet of a group

  uint64_t samples_ = 0;
  bool heard_ = false;
  double last_heard_s_ = 0.0;
  bool have_rtt_ = false;
  double srtt_ = 0.0;
  double transport_queue_s_ = 0.0;  // from the latest transport report
};

}  // namespace balance
