// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-rtpbalancedepay
 * @title: rtpbalancedepay
 *
 * Depayloads rtpbalancepay's RTP packets (encoding-name X-BALANCE) into
 * balanceenc's frames for balancedec.  Width, height and the stream version
 * travel in band, so the receiving caps need nothing else.  Slices with a
 * missing fragment become missing entries of the frame's slice table, which
 * balancedec shows with the old pixels; late and duplicated packets are dropped.
 * balancedec's key-unit requests pass upstream to rtpbin, which sends RTCP PLI.
 * docs/design/codec.md ("Transport and pipelines") has the packet format and the loss
 * figures, docs/user/remote-sessions.md the remote session.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 udpsrc port=5000
 * caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,payload=96" ! rtpjitterbuffer latency=20
 * ! rtpbalancedepay ! balancedec ! videoconvert ! autovideosink sync=false
 * ]| receives and shows the stream of rtpbalancepay's example, which sends it:
 * |[
 * gst-launch-1.0 volraysrc is-live=true ! video/x-raw,width=640,height=360,framerate=30/1 ! balanceenc key-int-max=30 !
 * rtpbalancepay pt=96 mtu=1400 ! udpsink host=127.0.0.1 port=5000
 * ]|
 */
// rtpbalancedepay: reassembles the slices of rtpbalancepay's packets
// (codec/rtp_format.h) and pushes one version-3 balance frame per RTP
// frame when its marker packet arrives, or when a packet of a later frame
// (or EOS) shows that the marker was lost.  Slices of which a fragment is
// missing, and rows no packet described at all, become missing entries of the
// slice table (codec/frame_header.h): balancedec decodes the rest and keeps the
// old pixels there.  A frame none of whose packets arrived is not pushed
// (balancedec sees the frame-number gap).  Packets of a frame already pushed
// (late or duplicated), or of a frame earlier than the one being assembled,
// are dropped.  The packet parsing and the reassembly are
// codec/rtp_depacketizer.h (no GStreamer types there, so they are fuzzed on
// their own); this file maps the RTP buffers, sets caps and pushes.
//
// Output caps: video/x-balance with the in-band width, height and
// stream-version.  Upstream force-key-unit events from balancedec pass on to
// rtpbin, which sends RTCP PLI (GstRTPBaseDepayload's default).
#include "gst/gstrtpbalancedepay.h"

#include <gst/rtp/gstrtpbuffer.h>

#include <vector>

#include "codec/frame_header.h"
#include "codec/rtp_depacketizer.h"
#include "gst/gstbalanceelements.h"

GST_DEBUG_CATEGORY_STATIC(gst_rtp_balance_depay_debug);
#define GST_CAT_DEFAULT gst_rtp_balance_depay_debug

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("application/x-rtp, media = (string) video, clock-rate = (int) 90000, "
                                            "encoding-name = (string) X-BALANCE"));

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-balance, stream-version = (int) 4, width = (int) [ 1, 8192 ], "
                                            "height = (int) [ 1, 8192 ]"));

namespace {
struct DepayPrivate {
  balance::RtpDepacketizer frames;  // the parsing and reassembly (codec/rtp_depacketizer.h)
  int caps_width = 0, caps_height = 0;
};
}  // namespace

struct _GstRtpBalanceDepay {
  GstRTPBaseDepayload parent;
  DepayPrivate *priv;
};

G_DEFINE_TYPE(GstRtpBalanceDepay, gst_rtp_balance_depay, GST_TYPE_RTP_BASE_DEPAYLOAD);
GST_ELEMENT_REGISTER_DEFINE(rtpbalancedepay, "rtpbalancedepay", GST_RANK_SECONDARY, GST_TYPE_RTP_BALANCE_DEPAY);

// Pushes the open frame, first setting caps when its size is new.  A frame whose
// caps are refused is dropped and does not count as pushed.
static GstFlowReturn push_frame(GstRtpBalanceDepay *self) {
  DepayPrivate *p = self->priv;
  if (!p->frames.open()) return GST_FLOW_OK;
  GstRTPBaseDepayload *depay = GST_RTP_BASE_DEPAYLOAD(self);
  const balance::FrameHeader &open = p->frames.open_header();
  if (open.width != p->caps_width || open.height != p->caps_height) {
    GstCaps *caps = gst_caps_new_simple("video/x-balance", "width", G_TYPE_INT, static_cast<int>(open.width), "height",
                                        G_TYPE_INT, static_cast<int>(open.height), "stream-version", G_TYPE_INT,
                                        static_cast<int>(balance::kStreamVersion), nullptr);
    const gboolean ok = gst_pad_set_caps(GST_RTP_BASE_DEPAYLOAD_SRCPAD(depay), caps);
    gst_caps_unref(caps);
    if (!ok) {
      p->frames.drop();
      return GST_FLOW_NOT_NEGOTIATED;
    }
    p->caps_width = open.width;
    p->caps_height = open.height;
  }
  balance::DepacketizedFrame frame = p->frames.finish();
  const size_t missing = frame.header.missing_slices();
  if (missing)
    GST_INFO_OBJECT(self, "frame %u: %zu of %zu table entries missing", frame.header.frame_number, missing,
                    frame.header.slices.size());
  // The buffer takes the frame's bytes without a copy.
  auto *bytes = new std::vector<uint8_t>(std::move(frame.bytes));
  GstBuffer *out =
      gst_buffer_new_wrapped_full(static_cast<GstMemoryFlags>(0), bytes->data(), bytes->size(), 0, bytes->size(), bytes,
                                  [](gpointer v) { delete static_cast<std::vector<uint8_t> *>(v); });
  GST_BUFFER_PTS(out) = frame.pts;
  if (!frame.header.key) GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DELTA_UNIT);
  return gst_rtp_base_depayload_push(depay, out);
}

static GstBuffer *gst_rtp_balance_depay_process(GstRTPBaseDepayload *depay, GstRTPBuffer *rtp) {
  GstRtpBalanceDepay *self = GST_RTP_BALANCE_DEPAY(depay);
  GstFlowReturn ret = GST_FLOW_OK;
  const bool ok = self->priv->frames.add_packet(static_cast<const uint8_t *>(gst_rtp_buffer_get_payload(rtp)),
                                                gst_rtp_buffer_get_payload_len(rtp), gst_rtp_buffer_get_timestamp(rtp),
                                                GST_BUFFER_PTS(rtp->buffer), [&] { ret = push_frame(self); });
  if (!ok) {
    GST_ELEMENT_WARNING(
        self, STREAM, DECODE, ("Malformed balance RTP packet dropped"),
        ("seqnum %u, %u payload bytes", gst_rtp_buffer_get_seq(rtp), gst_rtp_buffer_get_payload_len(rtp)));
    return nullptr;
  }
  if (ret == GST_FLOW_OK && self->priv->frames.open() && gst_rtp_buffer_get_marker(rtp)) push_frame(self);
  return nullptr;
}

static gboolean gst_rtp_balance_depay_set_caps(GstRTPBaseDepayload *, GstCaps *) {
  return TRUE;  // output caps follow the in-band frame size
}

static gboolean gst_rtp_balance_depay_handle_event(GstRTPBaseDepayload *depay, GstEvent *event) {
  GstRtpBalanceDepay *self = GST_RTP_BALANCE_DEPAY(depay);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_EOS:
      push_frame(self);
      break;  // a frame whose marker was lost
    case GST_EVENT_FLUSH_STOP:
      self->priv->frames.reset();
      break;
    default:
      break;
  }
  return GST_RTP_BASE_DEPAYLOAD_CLASS(gst_rtp_balance_depay_parent_class)->handle_event(depay, event);
}

static GstStateChangeReturn gst_rtp_balance_depay_change_state(GstElement *element, GstStateChange transition) {
  GstRtpBalanceDepay *self = GST_RTP_BALANCE_DEPAY(element);
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) {
    *self->priv = DepayPrivate();
  }
  return GST_ELEMENT_CLASS(gst_rtp_balance_depay_parent_class)->change_state(element, transition);
}

static void gst_rtp_balance_depay_finalize(GObject *object) {
  delete GST_RTP_BALANCE_DEPAY(object)->priv;
  G_OBJECT_CLASS(gst_rtp_balance_depay_parent_class)->finalize(object);
}

static void gst_rtp_balance_depay_init(GstRtpBalanceDepay *self) { self->priv = new DepayPrivate(); }

static void gst_rtp_balance_depay_class_init(GstRtpBalanceDepayClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstRTPBaseDepayloadClass *depay_class = GST_RTP_BASE_DEPAYLOAD_CLASS(klass);
  gobject_class->finalize = gst_rtp_balance_depay_finalize;
  element_class->change_state = gst_rtp_balance_depay_change_state;
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "RTP balance depayloader", "Codec/Depayloader/Network/RTP",
                                        "Reassembles balance frames from RTP packets of slices; lost slices are "
                                        "marked missing",
                                        "gst-balance");
  depay_class->set_caps = gst_rtp_balance_depay_set_caps;
  depay_class->process_rtp_packet = gst_rtp_balance_depay_process;
  depay_class->handle_event = gst_rtp_balance_depay_handle_event;
  GST_DEBUG_CATEGORY_INIT(gst_rtp_balance_depay_debug, "rtpbalancedepay", 0, "balance RTP depayloader");
}
