// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's link feedback: what the network says about the link, into one
// balance::BandwidthEstimator (control/bandwidth_estimator.h), under one mutex.
// No controller logic here (gst/balance_controller_glue.h plans the frames);
// docs/design/balanceenc.md describes it in prose.
//
//  * TWCC: the RTPTWCCPackets custom upstream event rtpbin's sending session
//    sends when the receiver returns transport-wide feedback: per packet
//    `size`, `local-ts`, `remote-ts`, `lost`.  local-ts is the time the packet
//    passed the sending rtpsession (its system clock), not the time it left
//    the host; remote-ts is the receiver's arrival time (running time of the
//    buffer udpsrc stamped), on TWCC's 250 us grid.  Both enter as
//    differences within their own clock.
//  * QoS: a QoS event for a sent frame's running time gives that frame's
//    lateness (frame_sent() remembers the last 64 frames).
//  * RTCP receiver reports of the rtpbin that sends the stream: set
//    explicitly (balanceenc's `rtpbin` and `rtp-session` properties), or else
//    found by walking downstream from the encoder's src pad for an rtpbin
//    `send_rtp_sink_N` pad (through single-src-pad elements, 8 hops, retried
//    every 2 s), the fallback that keeps gst-launch pipelines working.
//    Either way the rtpbin's "on-ssrc-active" signal (emitted for every
//    received SR/RR, after its report blocks were stored) triggers reading
//    that source's stats; a new report block (changed rb-lsr or
//    rb-exthighestseq) becomes on_rtcp(rb-round-trip / 65536,
//    rb-fractionlost / 256).  No polling.
//  * TCP (RTP over TCP, no TWCC and no RTCP): TCP_INFO of the clients of the
//    tcpserversink set explicitly (balanceenc's `tcp-sink` property), read
//    by poll_transport() whenever balanceenc asks for the estimate
//    (gst/balance_tcp_feedback.h): the least round trip and the
//    unacknowledged backlog at once, the backlogged delivery-rate samples
//    pooled into one (their median, control/rate_sample_pool.h) when
//    frame_sent() closes a frame interval with three of them, or with the
//    first 0.5 s old.
//
// Thread-safe: events arrive on the src pad's upstream threads, RTCP on
// rtpbin's, frames on the streaming thread.  The signal handler holds its own
// reference to the shared state, so disconnecting while it runs is safe.
#pragma once

#include <gst/gst.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include "gst/balance_tcp_feedback.h"

namespace balance {

// The estimate and where it came from (the balanceenc-frame message fields).
struct LinkReport {
  double bandwidth_Bps = 0.0;
  double latency_s = 0.0;
  bool latency_measured = false;  // latency_s from RTCP or TCP's round trip, not the start value
  double confidence = 0.0;
  const char *source = "property";  // "property" (no sample yet), "twcc", "qos" or "tcp"
  uint64_t twcc_reports = 0, qos_events = 0, rtcp_reports = 0, tcp_reports = 0;
};

class LinkFeedback {
 public:
  explicit LinkFeedback(GstElement *owner);
  ~LinkFeedback();
  LinkFeedback(const LinkFeedback &) = delete;
  LinkFeedback &operator=(const LinkFeedback &) = delete;

  // The `bandwidth` property: start value and fallback of the estimate.
  void set_start_bandwidth(double bytes_per_s);

  // The rtpbin whose session `session` sends the stream (a new reference is
  // taken); nullptr: find one downstream (the fallback walk).
  void set_rtpbin(GstElement *rtpbin, guint session);
  // The explicit rtpbin (a new reference, or nullptr) and session.
  GstElement *rtpbin() const;
  guint rtp_session() const;

  // The tcpserversink that sends the stream over TCP (a new reference is
  // taken); nullptr: none.  And the one set (a new reference, or nullptr).
  void set_tcp_sink(GstElement *sink);
  GstElement *tcp_sink() const;
  // Reads the TCP clients' state into the estimate (nothing without a
  // tcp-sink); call before report().
  void poll_transport(double now_s);
  // A client of the tcp-sink connected since the last call: it waits for a
  // key frame (TcpFeedback::take_joined).
  bool take_tcp_client_joined() { return tcp_.take_joined(); }

  // Upstream events at the encoder's src pad: QoS and RTPTWCCPackets; other
  // events are ignored.  Never consumes the event.
  void observe_upstream_event(GstEvent *event);

  // After a frame of `bytes` was pushed: remembers it for QoS (its PTS as
  // running time, and the owner's running time now) and, without an
  // explicit rtpbin, looks for one downstream when due.
  void frame_sent(GstClockTime pts_running_time, size_t bytes);

  // The estimate at `now_s` (g_get_monotonic_time() in seconds).
  LinkReport report(double now_s) const;

  // Flush: forget an rtpbin the walk found (the pipeline may be relinked);
  // the estimate and an explicit rtpbin stay.
  void reset();

 private:
  struct State;
  struct Connection;
  struct Handler;
  static void on_ssrc_active(GstElement *rtpbin, guint session, guint ssrc, gpointer handler);
  static void free_handler(gpointer handler, GClosure *);
  void walk_for_rtpbin();
  void connect(GstElement *rtpbin, guint session, bool explicit_);
  void disconnect();

  GstElement *owner_;
  std::shared_ptr<State> state_;
  TcpFeedback tcp_;
  mutable std::mutex conn_lock_;  // guards conn_ and next_walk_
  std::unique_ptr<Connection> conn_;
  double next_walk_ = 0.0;
};

}  // namespace balance
