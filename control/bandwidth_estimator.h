// SPDX-License-Identifier: LGPL-2.1-or-later
// Bandwidth and latency of a link from abstract network feedback, each
// observation stamped with the caller's clock ("now", seconds):
//  (a) packet feedback as RTP transport-wide congestion control (TWCC)
//      reports it: per packet its size, send time (sender clock) and receive
//      time (receiver clock) or "lost";
//  (b) lateness of buffers of known size, as GStreamer QoS reports it;
//  (c) RTCP receiver reports: round trip time and fraction lost;
//  (d) what a transport with its own congestion control reports about its
//      connection (TCP_INFO: delivery-rate sample, application-limited or
//      not, least round trip, unacknowledged bytes);
// and a configured start value used until feedback arrives.  Only
// differences within one clock are used.
//
// The math, in the order of a TWCC report (docs/design/bandwidth-estimation.md, section 7,
// states it in full with its measurements):
//   groups      packets cut into send bursts (packet_groups.h; GCC's packet groups)
//   capacity    C = median of pooled sum b / sum max(R, S) (capacity_sampler.h;
//               burst dispersion, BBR's delivery rate, Cardwell et al. 2016),
//               and the delivery rate over runs of groups that found a queue
//               above 5 ms + J (busy_delivery.h: the link never idled); no
//               sample from a group with a receiver's batched read inside
//   delay       d_i = q_i - q_{i-1}, q_i = (t_last - T_last) - b_i / C, into GCC's
//               trendline detector (group_delay.h, delay_gradient.h; Carlucci et
//               al. 2016, draft-ietf-rmcat-gcc-02); a single burst later than
//               R - max(S, b / C) > gamma + J is overuse at once, J a busy
//               receiver's lateness (receive_jitter.h: the third largest of
//               the last 40 bursts' lateness)
//   rate        GCC's AIMD with C as the ceiling and its loss limit (rate_control.h),
//               an overuse decreasing from the delivery rate of groups of three
//               packets or more, or with none from that of the last 0.5 s;
//               a report with no group of two packets leaves B and, with no
//               queue, probes B <- min(max(P, C), B 2^dt), P the recent peak
//               of C over a full window
//   queue       q = first-packet delay above the base delay (base_delay.h; LEDBAT,
//               BBR), and from (d) backlog / C - min_rtt; it drains through
//               bandwidth = B (1 - q / H), at least 0.1 B, H = drain_horizon_s
//   latency     SRTT / 2, SRTT <- SRTT + (RTT - SRTT) / 8 (RFC 6298), from (c) or (d)
//   silence     after hold_s without feedback, B(now) = B^w B_start^(1 - w),
//               w = exp(-(age - hold_s) / decay_tau_s); q fades with w
// (b) gives capacity samples bytes / (arrival - sent - latency); (d) a
// backlogged delivery-rate sample is one, application-limited ones are
// ignored.  Everything is clamped to [min, max] bandwidth.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "control/base_delay.h"
#include "control/busy_delivery.h"
#include "control/capacity_sampler.h"
#include "control/compression_control.h"
#include "control/delay_gradient.h"
#include "control/group_delay.h"
#include "control/packet_groups.h"
#include "control/rate_control.h"
#include "control/receive_jitter.h"

namespace balance {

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
  // What the link carries per TWCC packet beyond the payload TWCC counts
  // (IP, UDP, RTP and its extensions): TWCC's samples are taken in link
  // bytes, payload + this, and estimate() answers in payload bytes at the
  // recent packets' payload share (see payload_share()).  0: payload bytes
  // throughout.
  double packet_overhead_bytes = 0.0;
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
  // In payload bytes: bandwidth() (link bytes where packet_overhead_bytes is
  // set) times payload_share() once measured, the start value before.
  LinkEstimate estimate(double now_s) const;
  // The payload share of the link bytes of the recent TWCC packets,
  // sum s / sum (s + o) over the packets with weights 31/32 per later packet
  // (about the last 32); 1 without an overhead o or before any packet.
  double payload_share() const;
  // Feedback that moved the estimate's basis: capacity samples, entered lower
  // bounds, overuse decreases and loss limits.
  uint64_t samples() const { return capacity_.samples() + rate_.decreases(); }

  // Diagnostics: the delay detector's state after the latest report, how
  // often it signalled overuse, the capacity estimate (median of the
  // samples; 0 before any) and the standing queue q (s).
  DelayState delay_state() const { return state_; }
  uint64_t overuse_events() const { return rate_.overuse_events(); }
  double capacity() const { return capacity_.capacity(); }
  double queue_delay(double now_s) const;
  // The standing queue from the latest transport report (s).
  double transport_queue(double now_s) const;

 private:
  // Links the report's groups paced; their delivery rate is what an overuse decreases from.
  struct Delivered {
    double bytes = 0.0, span = 0.0;
    bool multi = false;  // the report had a group of two packets or more
    bool busy = false;   // a busy link's delivery rate entered the samples
    bool fresh = false;  // a group of its own reached the delay detector (not only the rest of one)
  };
  void heard(double now_s);
  void observe_rtt(double rtt_s);
  Delivered sample_groups(const PacketReport &report, double ref_Bps, double gamma_s, double now_s,
                          bool *burst_overuse);
  void decide_rate(const Delivered &delivered, bool burst_overuse, double gamma_s, double now_s);

  BandwidthConfig cfg_;
  RateRange range_;
  CapacitySampler capacity_;
  GroupDelay delay_;
  BaseDelay base_;
  RateControl rate_;
  ReceiveJitter jitter_;
  BusyDelivery busy_;
  DelayState state_ = DelayState::Normal;  // the detector's, after the report's own rules
  bool heard_ = false;
  double last_heard_s_ = 0.0;
  bool have_rtt_ = false;
  double srtt_ = 0.0;
  double transport_queue_s_ = 0.0;  // from the latest transport report
  bool have_report_ = false;
  double last_report_s_ = 0.0;
  double probe_ceiling_ = 0.0;                        // the capacity estimate's recent peak
  double share_payload_ = 0.0, share_packets_ = 0.0;  // decayed sums of payload bytes and packets
  GroupTail tail_;  // the reports' latest-sent received packet, for a report that cut a group
};

}  // namespace balance
