// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/rtp-client/rtx_receive.h"

#include "tools/common/rtp_session.h"

namespace balance {

RtxReceive::RtxReceive(GstElement *rtpbin, guint pt, guint rtx_pt, const GstCaps *media_caps)
    : rtpbin_(GST_ELEMENT(gst_object_ref(rtpbin))), pt_(pt), rtx_pt_(rtx_pt), media_caps_(gst_caps_copy(media_caps)) {
  // RFC 4588 section 8.6: the retransmission type carries the clock rate of
  // its original and names it in apt.
  gint clock_rate = 90000;
  if (!gst_caps_is_empty(media_caps_))
    gst_structure_get_int(gst_caps_get_structure(media_caps_, 0), "clock-rate", &clock_rate);
  rtx_caps_ = gst_caps_new_simple("application/x-rtp", "media", G_TYPE_STRING, "application", "clock-rate", G_TYPE_INT,
                                  clock_rate, "encoding-name", G_TYPE_STRING, "RTX", "payload", G_TYPE_INT,
                                  static_cast<gint>(rtx_pt), "apt", G_TYPE_INT, static_cast<gint>(pt), nullptr);
  aux_handler_ = g_signal_connect(rtpbin_, "request-aux-receiver", G_CALLBACK(on_request_aux), this);
  pt_map_handler_ = g_signal_connect(rtpbin_, "request-pt-map", G_CALLBACK(on_request_pt_map), this);
  jitterbuffer_handler_ = g_signal_connect(rtpbin_, "new-jitterbuffer", G_CALLBACK(on_new_jitterbuffer), this);
}

RtxReceive::~RtxReceive() {
  g_signal_handler_disconnect(rtpbin_, aux_handler_);
  g_signal_handler_disconnect(rtpbin_, pt_map_handler_);
  g_signal_handler_disconnect(rtpbin_, jitterbuffer_handler_);
  for (auto &r : receivers_) gst_object_unref(r.second);
  gst_caps_unref(media_caps_);
  gst_caps_unref(rtx_caps_);
  gst_object_unref(rtpbin_);
}

GstElement *RtxReceive::on_request_aux(GstElement *, guint session, gpointer self_ptr) {
  auto *self = static_cast<RtxReceive *>(self_ptr);
  GstElement *rtx = nullptr;
  GstElement *bin = make_rtx_aux_bin("rtprtxreceive", session, self->pt_, self->rtx_pt_, &rtx);
  if (bin == nullptr) {
    GST_ELEMENT_ERROR(self->rtpbin_, CORE, MISSING_PLUGIN, ("rtprtxreceive is not installed"),
                      ("needed for retransmission in session %u", session));
    return nullptr;
  }
  std::lock_guard<std::mutex> g(self->lock_);
  auto old = self->receivers_.find(session);
  if (old != self->receivers_.end()) gst_object_unref(old->second);
  self->receivers_[session] = rtx;
  return bin;  // rtpbin takes the floating reference
}

GstCaps *RtxReceive::on_request_pt_map(GstElement *, guint, guint pt, gpointer self_ptr) {
  auto *self = static_cast<RtxReceive *>(self_ptr);
  if (pt == self->pt_) return gst_caps_copy(self->media_caps_);
  if (pt == self->rtx_pt_) return gst_caps_copy(self->rtx_caps_);
  return nullptr;
}

// By default rtpjitterbuffer also requests the packet it expects next as soon
// as it is a little late (rtx-next-seqnum).  A frame's packets leave the
// encoder in a burst and frames come at the frame rate, so "late" happens at
// nearly every frame: on loopback at 30 fps almost every frame was requested
// and resent once, and after the stream ended it requested the next number in
// a loop.  Only gaps (a later packet arrived first) are real losses here.
void RtxReceive::on_new_jitterbuffer(GstElement *, GstElement *jitterbuffer, guint, guint, gpointer) {
  g_object_set(jitterbuffer, "rtx-next-seqnum", FALSE, nullptr);
}

RtxStats RtxReceive::stats() const {
  RtxStats s;
  std::lock_guard<std::mutex> g(lock_);
  for (const auto &r : receivers_) {
    guint requests = 0, packets = 0, associated = 0;
    g_object_get(r.second, "num-rtx-requests", &requests, "num-rtx-packets", &packets, "num-rtx-assoc-packets",
                 &associated, nullptr);
    s.requests += requests;
    s.packets += packets;
    s.associated += associated;
  }
  return s;
}

}  // namespace balance
