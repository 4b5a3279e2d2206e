// SPDX-License-Identifier: LGPL-2.1-or-later
// RFC 4588 retransmission on the sending side of rtpbin.
//
// rtprtxsend keeps the packets it passed and resends one as the
// retransmission payload type on its own SSRC when a retransmission request
// (a NACK, turned into an upstream event by the session) reaches it.  As
// rtpbin's aux sender ("request-aux-sender") it sits inside rtpbin in front
// of the session, so the retransmissions are sent, counted in the sender
// reports and stamped with TWCC sequence numbers like the originals.  rtpbin
// asks for it only when send_rtp_sink_N is requested after the signal was
// connected, which gst-launch cannot arrange (it requests the pads while
// parsing) -- hence tools/rtp-server.
#pragma once

#include <gst/gst.h>

namespace balance {

struct RtxSendStats {
  guint requests = 0;  // retransmission requests rtprtxsend received
  guint packets = 0;   // retransmission packets it sent
};

// Connects rtpbin's "request-aux-sender": an rtprtxsend mapping pt to rtx_pt
// that keeps the last keep_ms of packets.  Construct it before requesting
// send_rtp_sink_N; destroy it after the pipeline went to NULL.
class RtxSend {
 public:
  RtxSend(GstElement *rtpbin, guint pt, guint rtx_pt, guint keep_ms);
  ~RtxSend();
  RtxSend(const RtxSend &) = delete;
  RtxSend &operator=(const RtxSend &) = delete;

  RtxSendStats stats() const;  // zeros until rtpbin asked for the sender

 private:
  static GstElement *on_request_aux(GstElement *rtpbin, guint session, gpointer self);

  GstElement *rtpbin_;
  guint pt_, rtx_pt_, keep_ms_;
  gulong handler_ = 0;
  GstElement *rtx_ = nullptr;  // the rtprtxsend (a reference), set on rtpbin's thread before PLAYING
};

}  // namespace balance
