// SPDX-License-Identifier: LGPL-2.1-or-later
// What both ends of an RTP session with rtpbin need, shared by rtp-client
// (rtx_receive.h) and rtp-server (rtx_send.h).
#pragma once

#include <gst/gst.h>

namespace balance {

// The transport-wide sequence number header extension (RFC 8888's predecessor,
// draft-holmer-rmcat-transport-wide-cc-extensions-01): with it in the caps or
// the SDP, the receiving rtpbin sends TWCC feedback.
constexpr const char *kTwccUri = "http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01";

// An RFC 4588 retransmission element (`factory`: rtprtxsend or rtprtxreceive)
// mapping payload type pt to rtx_pt, in the bin rtpbin's request-aux-sender /
// request-aux-receiver signals want: pads named after the session, sink_N and
// src_N.  Returns the floating bin and sets *rtx to a new reference of the
// element; nullptr when the factory is not installed.
GstElement *make_rtx_aux_bin(const char *factory, guint session, guint pt, guint rtx_pt, GstElement **rtx);

// AVPF sends one early RTCP packet (NACK, PLI) per regular interval, and the
// regular interval follows from the session bandwidth, which rtpsession takes
// as 64 kbit/s unless told (~250 ms).  Sets the internal session's bandwidth
// (bit/s) and minimum RTCP interval; false if rtpbin has no such session yet.
bool tune_rtcp_feedback(GstElement *rtpbin, guint session, double bandwidth, GstClockTime min_interval);

}  // namespace balance
