// SPDX-License-Identifier: LGPL-2.1-or-later
// The server side of pipelines/server-udp.sh and server-tcp.sh, built in code
// so that balanceenc can be given the element that carries its stream
// (gst-launch cannot set an element-valued property) and rtpbin its aux
// sender before its pads are requested:
//
// UDP:  SOURCE ... balanceenc enc ... PAYLOADER
//         ! application/x-rtp,extmap-1=TWCC (twcc_caps)
//         ! rtpbin rb (AVPF) [rtprtxsend as aux sender] ! [netsim loss] ! udpsink rtp_sink (HOST:PORT)
//       rb ! udpsink rtcp_sink (HOST:PORT+1);  udpsrc rtcp_src (PORT+5) ! rb
//       enc.rtpbin = rb: RTCP receiver reports; TWCC feedback comes upstream.
// TCP:  SOURCE ... PAYLOADER ! rtpstreampay ! tcpserversink tcp_sink (HOST:PORT)
//       enc.tcp-sink = tcp_sink: TCP_INFO of its clients.
//
// SOURCE is a gst-launch description whose last element is the RTP payloader
// and which holds a balanceenc named "enc".
#pragma once

#include <gst/gst.h>

#include <memory>
#include <string>

#include "tools/rtp-server/rtx_send.h"

namespace balance {

struct SenderConfig {
  bool tcp = false;
  std::string source;              // see above
  std::string host = "127.0.0.1";  // UDP: the client; TCP: the address to listen on
  int port = 5000;                 // UDP: RTP to HOST:PORT, RTCP to PORT+1; TCP: listen here (0: any)
  int rtcp_port = -1;              // UDP: the client's RTCP arrives here; -1: PORT+5
  guint pt = 96, rtx_pt = 97;
  bool rtx = true;                                     // UDP: retransmission on NACK
  guint rtx_keep_ms = 1000;                            // how long rtprtxsend keeps a packet
  double loss = 0.0;                                   // UDP: netsim drop probability of outgoing RTP packets
  double session_bandwidth = 5e6;                      // UDP: bit/s, for the RTCP interval
  GstClockTime rtcp_min_interval = 100 * GST_MSECOND;  // UDP: sender reports for the round trip
};

class SenderPipeline {
 public:
  // Throws std::runtime_error when an element is missing or a link fails.
  explicit SenderPipeline(const SenderConfig &config);
  ~SenderPipeline();
  SenderPipeline(const SenderPipeline &) = delete;
  SenderPipeline &operator=(const SenderPipeline &) = delete;

  GstElement *pipeline() const { return pipeline_; }
  // A named element (enc, rb, rtp_sink, tcp_sink, ...): a new reference or nullptr.
  GstElement *element(const char *name) const;
  // Retransmissions so far (zeros over TCP or without rtx); read before stop().
  RtxSendStats rtx_stats() const { return rtx_ ? rtx_->stats() : RtxSendStats{}; }
  void stop();

 private:
  void build_udp(const SenderConfig &c, GstElement *enc);
  void build_tcp(const SenderConfig &c, GstElement *enc);

  GstElement *pipeline_ = nullptr;
  std::unique_ptr<RtxSend> rtx_;
  bool stopped_ = false;
};

}  // namespace balance
