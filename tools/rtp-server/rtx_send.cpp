#include "tools/rtp-server/rtx_send.h"

#include <string>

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

// rtpbin wants a bin whose pads are named after the session: sink_N and src_N.
GstElement *RtxSend::on_request_aux(GstElement *, guint session, gpointer self_ptr) {
  auto *self = static_cast<RtxSend *>(self_ptr);
  GstElement *rtx = gst_element_factory_make("rtprtxsend", nullptr);
  if (rtx == nullptr) {
    GST_ELEMENT_ERROR(self->rtpbin_, CORE, MISSING_PLUGIN, ("rtprtxsend is not installed"),
                      ("needed for retransmission in session %u", session));
    return nullptr;
  }
  GstStructure *map = gst_structure_new_empty("application/x-rtp-pt-map");
  gst_structure_set(map, std::to_string(self->pt_).c_str(), G_TYPE_UINT, self->rtx_pt_, nullptr);
  g_object_set(rtx, "payload-type-map", map, "max-size-time", self->keep_ms_, nullptr);
  gst_structure_free(map);

  GstElement *bin = gst_bin_new(nullptr);
  gst_bin_add(GST_BIN(bin), rtx);
  const std::pair<const char *, const char *> pads[] = {{"sink", "sink_%u"}, {"src", "src_%u"}};
  for (const auto &p : pads) {
    GstPad *target = gst_element_get_static_pad(rtx, p.first);
    gchar *name = g_strdup_printf(p.second, session);
    gst_element_add_pad(bin, gst_ghost_pad_new(name, target));
    g_free(name);
    gst_object_unref(target);
  }
  if (self->rtx_) gst_object_unref(self->rtx_);
  self->rtx_ = GST_ELEMENT(gst_object_ref(rtx));
  return bin;  // rtpbin takes the floating reference
}

RtxSendStats RtxSend::stats() const {
  RtxSendStats s;
  if (rtx_) g_object_get(rtx_, "num-rtx-requests", &s.requests, "num-rtx-packets", &s.packets, nullptr);
  return s;
}

}  // namespace balance
