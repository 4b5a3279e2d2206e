// SPDX-License-Identifier: LGPL-2.1-or-later
// What TCP says about the link of an RTP/TCP stream (RFC 4571, rtpstreampay):
// there is no TWCC through rtpstreampay and no RTCP back, but the kernel's
// congestion control measures the connection anyway.  This reads it.
//
// The sink is a tcpserversink (or multisocketsink): its "client-added" signal
// hands over each client's GSocket, "client-removed" / "client-socket-removed"
// take it back.  read() takes TCP_INFO (Linux) of every connected client:
//   * tcpi_delivery_rate and tcpi_delivery_rate_app_limited, the kernel's
//     latest delivery-rate sample (net/ipv4/tcp_rate.c, what BBR uses), new
//     when tcpi_delivered moved since the last read and the rate changed;
//   * tcpi_min_rtt, the least round trip;
//   * the backlog: tcpi_notsent_bytes (in the send buffer) plus
//     tcpi_unacked * tcpi_snd_mss (in flight).
// The push into tcpserversink never blocks (the sink queues per client and
// writes from its own thread) and the kernel's send buffer grows to
// megabytes, so neither the push time nor the send buffer's back-pressure
// shows the link; the acknowledgements do (docs/design/balanceenc.md has the
// measurement).
//
// Several clients share one stream, so the slowest one bounds it: the least
// new backlogged rate, the largest backlog and round trip.  Other sinks
// (tcpclientsink has no such signal) give nothing, with a warning.  Not
// Linux: read() always returns false.
//
// Thread-safe: the signals come from the sink's thread, read() from
// balanceenc's.  The handlers hold their own reference to the socket list.
#pragma once

#include <gst/gst.h>

#include <memory>
#include <mutex>

#include "control/bandwidth_estimator.h"

namespace balance {

class TcpFeedback {
 public:
  explicit TcpFeedback(GstElement *owner);
  ~TcpFeedback();
  TcpFeedback(const TcpFeedback &) = delete;
  TcpFeedback &operator=(const TcpFeedback &) = delete;

  // The sink whose client sockets to read (a new reference is taken);
  // nullptr: none.
  void set_sink(GstElement *sink);
  GstElement *sink() const;  // a new reference, or nullptr

  // One report over the connected clients; false when none is connected.
  bool read(TransportReport *out);
  // Whether a client connected since the last call (balanceenc's thread): it
  // starts at the next key frame (tcpserversink sync-method=next-keyframe),
  // which the encoder then sends at once instead of at its interval.
  bool take_joined();

  struct Sockets;  // the connected clients, shared with the signal handlers

 private:
  void disconnect();

  GstElement *owner_;
  mutable std::mutex lock_;  // guards sink_ and the handler ids
  GstElement *sink_ = nullptr;
  gulong added_ = 0, removed_ = 0, socket_removed_ = 0;
  std::shared_ptr<Sockets> sockets_;
  // take_joined()'s: the list it last read and its join count then.
  const Sockets *joined_list_ = nullptr;
  guint64 joined_seen_ = 0;
};

}  // namespace balance
