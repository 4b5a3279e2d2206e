// SPDX-License-Identifier: LGPL-2.1-or-later
// What both ends of an RTP session need (rtp_session.h).
#include "tools/common/rtp_session.h"

#include <string>
#include <utility>

namespace balance {

GstElement *make_rtx_aux_bin(const char *factory, guint session, guint pt, guint rtx_pt, GstElement **rtx_out) {
  GstElement *rtx = gst_element_factory_make(factory, nullptr);
  if (rtx == nullptr) return nullptr;
  // Maps the original payload type to its retransmission type.
  GstStructure *map = gst_structure_new_empty("application/x-rtp-pt-map");
  gst_structure_set(map, std::to_string(pt).c_str(), G_TYPE_UINT, rtx_pt, nullptr);
  g_object_set(rtx, "payload-type-map", map, nullptr);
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
  *rtx_out = GST_ELEMENT(gst_object_ref(rtx));
  return bin;
}

bool tune_rtcp_feedback(GstElement *rtpbin, guint session, double bandwidth, GstClockTime min_interval) {
  GObject *internal = nullptr;
  g_signal_emit_by_name(rtpbin, "get-internal-session", session, &internal);
  if (internal == nullptr) return false;
  g_object_set(internal, "bandwidth", bandwidth, "rtcp-min-interval", static_cast<guint64>(min_interval), nullptr);
  g_object_unref(internal);
  return true;
}

}  // namespace balance
