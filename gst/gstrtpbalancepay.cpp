// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-rtpbalancepay
 * @title: rtpbalancepay
 *
 * Payloads balanceenc's frames as RTP packets (encoding-name X-BALANCE, clock
 * rate 90000, a dynamic payload type, 96 by default): whole slices, as many as
 * fit the `mtu`, or one fragment of a larger slice per packet, every packet
 * with the frame's fields, so that rtpbalancedepay rebuilds a frame from any of
 * its packets and a lost packet costs only the slices it carried.  The packet
 * format is in codec/rtp_format.h and docs/design/codec.md ("Transport and
 * pipelines"); a remote session with it is in docs/user/remote-sessions.md.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 volraysrc is-live=true ! video/x-raw,width=640,height=360,framerate=30/1 ! balanceenc key-int-max=30 !
 * rtpbalancepay pt=96 mtu=1400 ! udpsink host=127.0.0.1 port=5000
 * ]| sends the rendered stream over RTP/UDP to port 5000; the receiving end:
 * |[
 * gst-launch-1.0 udpsrc port=5000
 * caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,payload=96" ! rtpjitterbuffer latency=20
 * ! rtpbalancedepay ! balancedec ! videoconvert ! autovideosink sync=false
 * ]| Without RTCP feedback a lost packet is repaired by the next key frame
 * (`key-int-max`); pipelines/server-udp.sh and pipelines/client-udp.sh add rtpbin
 * with TWCC, PLI and retransmission.
 *
 * With transport-wide feedback (TWCC, an `extmap` in the downstream caps and an
 * rtpbin that returns the receiver's reports upstream) the packets are paced
 * against the bandwidth it measures (`pacing`): a frame within its budget leaves
 * as one burst, spread at `pacing-factor` times the estimate, and a source that
 * sends more than the estimate (a flood of minimal frames) is held to it, the
 * streaming thread waiting (control/pacer.h, docs/design/bandwidth-estimation.md, section 7.9).
 */
// rtpbalancepay: packs each balance frame (codec/frame_header.h, version 3) into
// RTP packets so that a lost packet costs only the slices it carried
// (codec/rtp_format.h).  Slices are packed whole, as many as fit the MTU
// into one packet; a slice larger than a packet is split into fragments, one
// per packet.  Every packet repeats the frame's fields (size, number, key flag,
// alpha, request echo), so the depayloader can rebuild the frame from any subset
// of its packets.  The marker bit ends the frame.  The packing itself is
// codec/rtp_packetizer.h; this file sizes the packets and makes the buffers.
//
// Pacing: the payloader keeps its own estimate from the RTPTWCCPackets events
// that pass it upstream on the way to balanceenc (gst/balance_link_feedback.h,
// the same estimator and events as balanceenc's), and waits before pushing a
// packet until control/pacer.h lets it go.  Without TWCC events nothing waits.
//
// Upstream force-key-unit events (RTCP PLI/FIR from rtpbin) pass through to the
// encoder as in every GstRTPBasePayload.
//
// RTP header extensions (TWCC's transport-wide sequence number for the bandwidth
// estimate, docs/design/balanceenc.md) are added by GstRTPBasePayload when the
// downstream caps carry `extmap-N`, after the payloader sized the packet; so the
// packets here leave room for them, or an MTU-sized packet would come out larger
// than the MTU (with mtu=548 on a 576-byte link: 556 bytes, every packet
// fragmented in two).
#include "gst/gstrtpbalancepay.h"

#include <gst/rtp/gstrtpbuffer.h>
#include <gst/rtp/gstrtphdrext.h>

#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "codec/codec_error.h"
#include "codec/frame_header.h"
#include "codec/rtp_format.h"
#include "codec/rtp_packetizer.h"
#include "control/pacer.h"
#include "gst/balance_link_feedback.h"
#include "gst/gst_raii.h"
#include "gst/gstbalanceelements.h"

GST_DEBUG_CATEGORY_STATIC(gst_rtp_balance_pay_debug);
#define GST_CAT_DEFAULT gst_rtp_balance_pay_debug

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-balance, stream-version = (int) 4"));

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("application/x-rtp, media = (string) video, payload = (int) [ 96, 127 ], "
                                            "clock-rate = (int) 90000, encoding-name = (string) X-BALANCE"));

enum { PROP_0, PROP_PACING, PROP_PACING_FACTOR, PROP_PACING_BURST };

#define DEFAULT_PACING TRUE
#define DEFAULT_PACING_FACTOR 2.5
#define DEFAULT_PACING_BURST (100 * GST_MSECOND)

// Pacing state; made in init, deleted in finalize.
struct GstRtpBalancePayPrivate {
  explicit GstRtpBalancePayPrivate(GstElement *self) : feedback(self) {}
  balance::LinkFeedback feedback;  // the TWCC estimate (thread-safe)
  balance::Pacer pacer;            // streaming thread
  balance::PacerConfig pacer_config;
  GMutex lock;  // guards flushing and the properties below
  GCond wake;
  bool flushing = false;
  bool pacing = DEFAULT_PACING;
  double factor = DEFAULT_PACING_FACTOR;
  GstClockTime burst = DEFAULT_PACING_BURST;
  bool config_changed = false;
};

struct _GstRtpBalancePay {
  GstRTPBasePayload parent;
  GstCaps *ext_caps;  // the src caps ext_room was computed for (streaming thread)
  guint ext_room;     // bytes the header extensions take in each packet
  GstRtpBalancePayPrivate *priv;
};

G_DEFINE_TYPE(GstRtpBalancePay, gst_rtp_balance_pay, GST_TYPE_RTP_BASE_PAYLOAD);
GST_ELEMENT_REGISTER_DEFINE(rtpbalancepay, "rtpbalancepay", GST_RANK_SECONDARY, GST_TYPE_RTP_BALANCE_PAY);

// What the header extensions of `caps` add to a packet (RFC 8285): per
// extmap-N one element, a 1-byte header and the extension's data (2 bytes of
// header where it supports only the two-byte form), then the 4-byte extension
// header, the whole padded to 32 bits.  An extension GStreamer has no
// implementation of is not written, and takes nothing.
static guint header_extension_room(const GstCaps *caps, GstBuffer *input) {
  if (caps == nullptr || gst_caps_get_size(caps) == 0) return 0;
  const GstStructure *s = gst_caps_get_structure(caps, 0);
  guint count = 0, data = 0;
  bool two_byte = false;
  for (gint i = 0; i < gst_structure_n_fields(s); ++i) {
    const gchar *name = gst_structure_nth_field_name(s, i);
    if (!g_str_has_prefix(name, "extmap-")) continue;
    const GValue *v = gst_structure_get_value(s, name);
    const gchar *uri = nullptr;
    if (G_VALUE_HOLDS_STRING(v)) {
      uri = g_value_get_string(v);
    } else if (GST_VALUE_HOLDS_ARRAY(v) && gst_value_array_get_size(v) >= 2) {  // (direction, uri, attributes)
      const GValue *u = gst_value_array_get_value(v, 1);
      if (G_VALUE_HOLDS_STRING(u)) uri = g_value_get_string(u);
    }
    if (uri == nullptr) continue;
    GstRTPHeaderExtension *ext = gst_rtp_header_extension_create_from_uri(uri);
    if (ext == nullptr) continue;
    const gsize size = gst_rtp_header_extension_get_max_size(ext, input);
    const bool one_byte = (gst_rtp_header_extension_get_supported_flags(ext) & GST_RTP_HEADER_EXTENSION_ONE_BYTE) &&
                          size >= 1 && size <= 16;
    // One element in the two-byte form makes the whole extension two-byte.
    two_byte = two_byte || !one_byte;
    data += static_cast<guint>(size);
    ++count;
    gst_object_unref(ext);
  }
  if (count == 0) return 0;
  const guint elements = data + count * (two_byte ? 2 : 1);
  return 4 + (elements + 3) / 4 * 4;
}

static gboolean gst_rtp_balance_pay_set_caps(GstRTPBasePayload *pay, GstCaps *caps) {
  (void)caps;  // the frame describes itself in band
  gst_rtp_base_payload_set_options(pay, "video", TRUE, "X-BALANCE", 90000);
  return gst_rtp_base_payload_set_outcaps(pay, nullptr);
}

static double monotonic_s() { return static_cast<double>(g_get_monotonic_time()) / G_USEC_PER_SEC; }

// Once per frame, under the lock: whether to pace, and a fresh pacer after a
// property change or a flush.
static bool pacing_begin_frame(GstRtpBalancePay *self) {
  GstRtpBalancePayPrivate *priv = self->priv;
  g_mutex_lock(&priv->lock);
  const bool pacing = priv->pacing;
  if (priv->config_changed) {
    priv->pacer_config.factor = priv->factor;
    priv->pacer_config.burst_s = static_cast<double>(priv->burst) / GST_SECOND;
    priv->pacer = balance::Pacer(priv->pacer_config);
    priv->config_changed = false;
  }
  g_mutex_unlock(&priv->lock);
  return pacing;
}

// The TWCC estimate the pacer holds the packets to (0: none yet, no pacing).
static double pacing_rate(GstRtpBalancePay *self, double now) {
  const balance::LinkReport r = self->priv->feedback.report(now);
  return std::strcmp(r.source, "twcc") == 0 ? r.bandwidth_Bps : 0.0;
}

// Waits until `when` (monotonic seconds); false when flushing.
static bool wait_until(GstRtpBalancePay *self, double when) {
  GstRtpBalancePayPrivate *priv = self->priv;
  const gint64 end = static_cast<gint64>(when * G_USEC_PER_SEC);
  g_mutex_lock(&priv->lock);
  while (!priv->flushing && g_get_monotonic_time() < end) g_cond_wait_until(&priv->wake, &priv->lock, end);
  const bool ok = !priv->flushing;
  g_mutex_unlock(&priv->lock);
  return ok;
}

static void set_flushing(GstRtpBalancePay *self, bool flushing) {
  g_mutex_lock(&self->priv->lock);
  self->priv->flushing = flushing;
  if (!flushing) self->priv->config_changed = true;  // a fresh pacer: no debt from before
  g_cond_broadcast(&self->priv->wake);
  g_mutex_unlock(&self->priv->lock);
}

static GstFlowReturn gst_rtp_balance_pay_handle_buffer(GstRTPBasePayload *pay, GstBuffer *buffer) {
  GstRtpBalancePay *self = GST_RTP_BALANCE_PAY(pay);
  const guint mtu = GST_RTP_BASE_PAYLOAD_MTU(pay);
  if (GstCaps *caps = gst_pad_get_current_caps(GST_RTP_BASE_PAYLOAD_SRCPAD(pay))) {
    if (self->ext_caps == nullptr || !gst_caps_is_equal(caps, self->ext_caps)) {
      self->ext_room = header_extension_room(caps, buffer);
      gst_caps_replace(&self->ext_caps, caps);
      GST_DEBUG_OBJECT(pay, "%u bytes of header extensions per packet", self->ext_room);
    }
    gst_caps_unref(caps);
  }
  const guint full = gst_rtp_buffer_calc_payload_len(mtu, 0, 0);
  const guint room = full > self->ext_room ? full - self->ext_room : 0;
  if (room < balance::kPacketHeaderSize + balance::kChunkHeaderSize + 1) {
    GST_ELEMENT_ERROR(pay, STREAM, ENCODE, ("MTU %u too small for a balance RTP packet", mtu), (nullptr));
    gst_buffer_unref(buffer);
    return GST_FLOW_ERROR;
  }
  std::vector<std::vector<uint8_t>> packets;
  {
    balance::BufferMap in(buffer, GST_MAP_READ);
    if (!in) {
      GST_ELEMENT_ERROR(pay, STREAM, ENCODE, ("Cannot map the input buffer"), (nullptr));
      gst_buffer_unref(buffer);
      return GST_FLOW_ERROR;
    }
    balance::FrameHeader h;
    try {
      h = balance::parse_header(in.data(), in.size());
    } catch (const balance::BitstreamError &e) {
      GST_ELEMENT_ERROR(pay, STREAM, FORMAT, ("Not a balance version %d frame", balance::kStreamVersion),
                        ("%s", e.what()));
      gst_buffer_unref(buffer);
      return GST_FLOW_ERROR;
    }
    packets = balance::rtp_packetize(h, in.data(), room);
  }

  // Packets due now go out together as one list; before a packet that must
  // wait, what is collected is pushed.
  GstBufferList *list = gst_buffer_list_new_sized(packets.size());
  GstFlowReturn ret = GST_FLOW_OK;
  // The settings once per frame; the estimate once per frame and after each
  // wait (it only changes when feedback arrives, which takes time).
  const bool pacing = pacing_begin_frame(self);
  double rate = pacing ? pacing_rate(self, monotonic_s()) : 0.0;
  for (size_t i = 0; i < packets.size() && ret == GST_FLOW_OK; ++i) {
    GstBuffer *out = gst_rtp_base_payload_allocate_output_buffer(pay, packets[i].size(), 0, 0);
    {
      GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
      gst_rtp_buffer_map(out, GST_MAP_WRITE, &rtp);
      std::memcpy(gst_rtp_buffer_get_payload(&rtp), packets[i].data(), packets[i].size());
      gst_rtp_buffer_set_marker(&rtp, i + 1 == packets.size());
      gst_rtp_buffer_unmap(&rtp);
    }
    GST_BUFFER_PTS(out) = GST_BUFFER_PTS(buffer);
    GST_BUFFER_DTS(out) = GST_BUFFER_DTS(buffer);
    if (GST_BUFFER_FLAG_IS_SET(buffer, GST_BUFFER_FLAG_DELTA_UNIT))
      GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DELTA_UNIT);
    // TWCC counts the payload: the estimate is in payload bytes per second.
    const double now = monotonic_s();
    const double when = pacing ? self->priv->pacer.schedule(static_cast<double>(packets[i].size()), now, rate) : now;
    if (when > now) {
      if (gst_buffer_list_length(list) > 0) {
        ret = gst_rtp_base_payload_push_list(pay, list);
        list = gst_buffer_list_new_sized(packets.size() - i);
      }
      if (ret == GST_FLOW_OK && !wait_until(self, when)) ret = GST_FLOW_FLUSHING;
      if (ret != GST_FLOW_OK) {
        gst_buffer_unref(out);
        break;
      }
      if (pacing) rate = pacing_rate(self, monotonic_s());  // feedback may have come while waiting
    }
    gst_buffer_list_add(list, out);
  }
  GST_LOG_OBJECT(pay, "frame of %zu bytes in %zu packets", static_cast<size_t>(gst_buffer_get_size(buffer)),
                 packets.size());
  gst_buffer_unref(buffer);
  if (ret == GST_FLOW_OK && gst_buffer_list_length(list) > 0) return gst_rtp_base_payload_push_list(pay, list);
  gst_buffer_list_unref(list);
  return ret;
}

static gboolean gst_rtp_balance_pay_src_event(GstRTPBasePayload *pay, GstEvent *event) {
  GST_RTP_BALANCE_PAY(pay)->priv->feedback.observe_upstream_event(event);
  return GST_RTP_BASE_PAYLOAD_CLASS(gst_rtp_balance_pay_parent_class)->src_event(pay, event);
}

static gboolean gst_rtp_balance_pay_sink_event(GstRTPBasePayload *pay, GstEvent *event) {
  GstRtpBalancePay *self = GST_RTP_BALANCE_PAY(pay);
  if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_START) set_flushing(self, true);
  if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) set_flushing(self, false);
  return GST_RTP_BASE_PAYLOAD_CLASS(gst_rtp_balance_pay_parent_class)->sink_event(pay, event);
}

static GstStateChangeReturn gst_rtp_balance_pay_change_state(GstElement *element, GstStateChange transition) {
  GstRtpBalancePay *self = GST_RTP_BALANCE_PAY(element);
  // A waiting streaming thread must let the pads deactivate.
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) set_flushing(self, true);
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) set_flushing(self, false);
  return GST_ELEMENT_CLASS(gst_rtp_balance_pay_parent_class)->change_state(element, transition);
}

static void gst_rtp_balance_pay_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec) {
  GstRtpBalancePayPrivate *priv = GST_RTP_BALANCE_PAY(object)->priv;
  g_mutex_lock(&priv->lock);
  switch (prop_id) {
    case PROP_PACING:
      priv->pacing = g_value_get_boolean(value);
      break;
    case PROP_PACING_FACTOR:
      priv->factor = g_value_get_double(value);
      break;
    case PROP_PACING_BURST:
      priv->burst = g_value_get_uint64(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  priv->config_changed = true;
  g_mutex_unlock(&priv->lock);
}

static void gst_rtp_balance_pay_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  GstRtpBalancePayPrivate *priv = GST_RTP_BALANCE_PAY(object)->priv;
  g_mutex_lock(&priv->lock);
  switch (prop_id) {
    case PROP_PACING:
      g_value_set_boolean(value, priv->pacing);
      break;
    case PROP_PACING_FACTOR:
      g_value_set_double(value, priv->factor);
      break;
    case PROP_PACING_BURST:
      g_value_set_uint64(value, priv->burst);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  g_mutex_unlock(&priv->lock);
}

static void gst_rtp_balance_pay_init(GstRtpBalancePay *self) {
  self->ext_caps = nullptr;
  self->ext_room = 0;
  self->priv = new GstRtpBalancePayPrivate(GST_ELEMENT(self));
  g_mutex_init(&self->priv->lock);
  g_cond_init(&self->priv->wake);
  // Unknown start value: no pacing until TWCC measured the link.
  self->priv->feedback.set_start_bandwidth(std::numeric_limits<double>::infinity());
  self->priv->config_changed = true;
}

static void gst_rtp_balance_pay_finalize(GObject *object) {
  GstRtpBalancePay *self = GST_RTP_BALANCE_PAY(object);
  gst_caps_replace(&self->ext_caps, nullptr);
  g_mutex_clear(&self->priv->lock);
  g_cond_clear(&self->priv->wake);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS(gst_rtp_balance_pay_parent_class)->finalize(object);
}

static void gst_rtp_balance_pay_class_init(GstRtpBalancePayClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstRTPBasePayloadClass *pay_class = GST_RTP_BASE_PAYLOAD_CLASS(klass);
  gobject_class->finalize = gst_rtp_balance_pay_finalize;
  gobject_class->set_property = gst_rtp_balance_pay_set_property;
  gobject_class->get_property = gst_rtp_balance_pay_get_property;
  element_class->change_state = gst_rtp_balance_pay_change_state;
  g_object_class_install_property(
      gobject_class, PROP_PACING,
      g_param_spec_boolean(
          "pacing", "Pacing", "Pace the packets against the bandwidth the transport-wide feedback (TWCC) measures",
          DEFAULT_PACING,
          static_cast<GParamFlags>(G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_PACING_FACTOR,
      g_param_spec_double(
          "pacing-factor", "Pacing factor",
          "The packets of a burst leave at most at this multiple of the estimate (0: as fast "
          "as the average allows)",
          0.0, 100.0, DEFAULT_PACING_FACTOR,
          static_cast<GParamFlags>(G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_PACING_BURST,
      g_param_spec_uint64(
          "pacing-burst", "Pacing burst",
          "What may leave at once after a pause, in nanoseconds of the estimate; beyond it the "
          "average is held to the estimate",
          0, 10 * GST_SECOND, DEFAULT_PACING_BURST,
          static_cast<GParamFlags>(G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING | G_PARAM_STATIC_STRINGS)));
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "RTP balance payloader", "Codec/Payloader/Network/RTP",
                                        "Packs balance frames into RTP packets by slices, so that a lost packet "
                                        "costs only its slices",
                                        "gst-balance");
  pay_class->set_caps = gst_rtp_balance_pay_set_caps;
  pay_class->handle_buffer = gst_rtp_balance_pay_handle_buffer;
  pay_class->src_event = gst_rtp_balance_pay_src_event;
  pay_class->sink_event = gst_rtp_balance_pay_sink_event;
  GST_DEBUG_CATEGORY_INIT(gst_rtp_balance_pay_debug, "rtpbalancepay", 0, "balance RTP payloader");
}
