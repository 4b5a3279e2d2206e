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
#include <string>
#include <vector>

#include "codec/codec_error.h"
#include "codec/frame_header.h"
#include "codec/rtp_format.h"
#include "codec/rtp_packetizer.h"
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

struct _GstRtpBalancePay {
  GstRTPBasePayload parent;
  GstCaps *ext_caps;  // the src caps ext_room was computed for (streaming thread)
  guint ext_room;     // bytes the header extensions take in each packet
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

  GstBufferList *list = gst_buffer_list_new_sized(packets.size());
  for (size_t i = 0; i < packets.size(); ++i) {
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
    gst_buffer_list_add(list, out);
  }
  GST_LOG_OBJECT(pay, "frame of %zu bytes in %zu packets", static_cast<size_t>(gst_buffer_get_size(buffer)),
                 packets.size());
  gst_buffer_unref(buffer);
  return gst_rtp_base_payload_push_list(pay, list);
}

static void gst_rtp_balance_pay_init(GstRtpBalancePay *self) {
  self->ext_caps = nullptr;
  self->ext_room = 0;
}

static void gst_rtp_balance_pay_finalize(GObject *object) {
  gst_caps_replace(&GST_RTP_BALANCE_PAY(object)->ext_caps, nullptr);
  G_OBJECT_CLASS(gst_rtp_balance_pay_parent_class)->finalize(object);
}

static void gst_rtp_balance_pay_class_init(GstRtpBalancePayClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstRTPBasePayloadClass *pay_class = GST_RTP_BASE_PAYLOAD_CLASS(klass);
  gobject_class->finalize = gst_rtp_balance_pay_finalize;
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "RTP balance payloader", "Codec/Payloader/Network/RTP",
                                        "Packs balance frames into RTP packets by slices, so that a lost packet "
                                        "costs only its slices",
                                        "gst-balance");
  pay_class->set_caps = gst_rtp_balance_pay_set_caps;
  pay_class->handle_buffer = gst_rtp_balance_pay_handle_buffer;
  GST_DEBUG_CATEGORY_INIT(gst_rtp_balance_pay_debug, "rtpbalancepay", 0, "balance RTP payloader");
}
