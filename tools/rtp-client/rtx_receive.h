// SPDX-License-Identifier: LGPL-2.1-or-later
// RFC 4588 retransmission on the receiving side of rtpbin.
//
// rtprtxreceive only works inside rtpbin, between the session and the SSRC
// demuxer, where it sees both the retransmission packets and the jitterbuffer's
// retransmission requests travelling upstream (it pairs a retransmitted packet
// with a pending request by its original sequence number).  rtpbin places it
// there when its "request-aux-receiver" signal returns it, but only for
// sessions whose recv_rtp_sink pad is requested after the signal was connected;
// gst-launch requests the pads while parsing, so it cannot do this.
#pragma once

#include <gst/gst.h>

#include <map>
#include <mutex>

namespace balance {

struct RtxStats {
  guint requests = 0;    // retransmission requests rtprtxreceive saw
  guint packets = 0;     // retransmission packets it received
  guint associated = 0;  // of those, the ones it restored to the original stream
};

// Connects rtpbin's "request-aux-receiver" (an rtprtxreceive mapping pt to
// rtx_pt), "request-pt-map" (caps for both payload types) and
// "new-jitterbuffer" (requests only for packets known to be missing, see the
// .cpp).  Construct it before requesting recv_rtp_sink_N; destroy it after the
// pipeline went to NULL.  rtprtxreceive clears its counters when it stops, so
// read stats() before that.
class RtxReceive {
 public:
  // media_caps: the application/x-rtp caps of payload type pt.
  RtxReceive(GstElement *rtpbin, guint pt, guint rtx_pt, const GstCaps *media_caps);
  ~RtxReceive();
  RtxReceive(const RtxReceive &) = delete;
  RtxReceive &operator=(const RtxReceive &) = delete;

  RtxStats stats() const;  // summed over the sessions

 private:
  static GstElement *on_request_aux(GstElement *rtpbin, guint session, gpointer self);
  static GstCaps *on_request_pt_map(GstElement *rtpbin, guint session, guint pt, gpointer self);
  static void on_new_jitterbuffer(GstElement *rtpbin, GstElement *jitterbuffer, guint session, guint ssrc,
                                  gpointer self);

  GstElement *rtpbin_;
  guint pt_, rtx_pt_;
  GstCaps *media_caps_, *rtx_caps_;
  gulong aux_handler_ = 0, pt_map_handler_ = 0, jitterbuffer_handler_ = 0;
  mutable std::mutex lock_;
  std::map<guint, GstElement *> receivers_;  // session id -> its rtprtxreceive (ref held)
};

}  // namespace balance
