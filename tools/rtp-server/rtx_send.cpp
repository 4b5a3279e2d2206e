// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/rtp-server/rtx_send.h"

#include "tools/common/rtp_session.h"

namespace balance {

RtxSend::RtxSend(GstElement *rtpbin, guint pt, guint rtx_pt, guint keep_ms)
    : rtpbin_(GST_ELEMENT(gst_object_ref(rtpbin))), pt_(pt), rtx_pt_(rtx_pt), keep_ms_(keep_ms) {
  handler_ = g_signal_connect(rtpbin_, "request-aux-sender", G_CALLBACK(on_request_aux), this);
}

RtxSend::~RtxSend() {
  g_signal_handler_disconnect(rtpbin_, handler_);
  if (rtx_) gst_object_unref(rtx_);
  gst_object_unref(rtpbin_);
}

GstElement *RtxSend::on_request_aux(GstElement *, guint session, gpointer self_ptr) {
  auto *self = static_cast<RtxSend *>(self_ptr);
  GstElement *rtx = nullptr;
  GstElement *bin = make_rtx_aux_bin("rtprtxsend", session, self->pt_, self->rtx_pt_, &rtx);
  if (bin == nullptr) {
    GST_ELEMENT_ERROR(self->rtpbin_, CORE, MISSING_PLUGIN, ("rtprtxsend is not installed"),
                      ("needed for retransmission in session %u", session));
    return nullptr;
  }
  g_object_set(rtx, "max-size-time", self->keep_ms_, nullptr);
  if (self->rtx_) gst_object_unref(self->rtx_);
  self->rtx_ = rtx;
  return bin;  // rtpbin takes the floating reference
}

RtxSendStats RtxSend::stats() const {
  RtxSendStats s;
  if (rtx_) g_object_get(rtx_, "num-rtx-requests", &s.requests, "num-rtx-packets", &s.packets, nullptr);
  return s;
}

}  // namespace balance
