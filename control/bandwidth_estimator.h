// Bandwidth and latency estimation from abstract network feedback.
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
//  and a configured start value used until feedback arrives.
//
// Delivery-rate samples (as BBR, Cardwell et al. 2016, and the packet-train
// dispersion method): the received packets of one feedback report are
// ordered by send time and cut into trains wherever the send times are more
// than train_gap_s apart (idle time between frames must not count).  For a
// train of at least two received packets,
//   rate = (bytes received - bytes of the first received packet)
//          / max(recv_span, send_span, clock_resolution),
// taking the larger span as BBR does so that neither ack compression nor a
// bursty receiver clock overestimates.  Packets lost between the train's
// first and last received packet count as sent through the link (random
// loss must not read as less capacity; congestion loss is the loss rule's).  Only differences
// within one clock are used, so sender and receiver clocks need not agree.  A sample is a lower
// bound on the capacity when the sender, not the link, set the pace (recv_span < 1.1 send_span: the
// link did not visibly spread the train) or when the span is below the clock resolution; a lower
// bound only enters when it exceeds the current estimate (BBR's rule for application-limited
// samples).
//
// Estimate: min(median of the last `window` samples (default 5), the latest
// sample).  Asymmetric on purpose, like the multiplicative decrease of
// TCP/GCC: overestimating the link breaks the latency target of every frame
// sent until the estimate drops (a frame of 1.5 MB planned for 64 MB/s takes
// 0.75 s at 2 MB/s), underestimating costs one frame some quality.  So a
// drop is followed with the first sample that shows it, while an increase
// needs a majority: with one report per frame it takes over after
// ceil(window / 2) = 3 frames, and a single high outlier is ignored.
// Loss: with a loss fraction p > 0.1 in a report (or an RTCP report) the
// sample is capped at estimate (1 - p / 2) (GCC's loss-based rule, Carlucci
// et al. 2016); a report with every packet lost adds estimate / 2.  Latency:
// one way = smoothed RTT / 2, SRTT <- SRTT + (RTT - SRTT) / 8 (RFC 6298);
// from (b) nothing is learned about latency.
// Silence: with no feedback the estimate is held for hold_s, then drifts
// geometrically back to the start value,
//   B(now) = B_med^w B_start^(1 - w),  w = exp(-(age - hold_s) / decay_tau_s),
// so it never collapses to zero (nor explodes) and returns to the configured
// value only slowly.  Everything is clamped to [min, max] bandwidth, so a
// start value of 0 or infinity, or feedback of one byte in a nanosecond,
// still gives a usable finite number.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "control/compression_control.h"

namespace balance {

struct PacketFeedback {
  uint32_t bytes = 0;
  double send_s = 0.0;  // sender clock
  double recv_s = 0.0;  // receiver clock; ignored when lost
  bool lost = false;
};

struct BandwidthConfig {
  double start_bandwidth_Bps = 2e6;
  double start_latency_s = 0.005;
  double min_bandwidth_Bps = 100.0;
  double max_bandwidth_Bps = 1e13;
  int window = 5;
  double hold_s = 2.0;
  double decay_tau_s = 20.0;
  double train_gap_s = 0.002;
  double clock_resolution_s = 250e-6;  // TWCC's receive delta unit
};

class BandwidthEstimator {
 public:
  explicit BandwidthEstimator(const BandwidthConfig& config = {});

  // The configured start / fallback value (e.g. a property changed live).
  void set_start_bandwidth(double bytes_per_s);

  void on_packets(const PacketFeedback* packets, size_t count, double now_s);
  void on_packets(const std::vector<PacketFeedback>& p, double now_s) {
    on_packets(p.data(), p.size(), now_s);
  }
  void on_lateness(double bytes, double sent_s, double arrival_s, double now_s);
  void on_rtcp(double rtt_s, double fraction_lost, double now_s);

  double bandwidth(double now_s) const;
  double latency(double now_s) const;
  // 1 while feedback is recent, falling to 0 through silence; 0 before any.
  double confidence(double now_s) const;
  LinkEstimate estimate(double now_s) const { return {bandwidth(now_s), latency(now_s)}; }
  uint64_t samples() const { return samples_; }

 private:
  double clamp_bw(double b) const;
  double median() const;
  void add_rate(double rate, bool lower_bound, double now_s);
  void add_loss(double fraction, bool sample_present, double now_s);

  BandwidthConfig cfg_;
  std::deque<double> window_;
  uint64_t samples_ = 0;
  bool heard_ = false;
  double last_heard_s_ = 0.0;
  bool have_rtt_ = false;
  double srtt_ = 0.0;
};

}  // namespace balance
