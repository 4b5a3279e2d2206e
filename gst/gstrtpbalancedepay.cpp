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
 * docs/codec.md ("Transport and pipelines") has the packet format and the loss
 * figures, docs/usage.md the remote session.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 udpsrc port=5000 caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,payload=96" ! rtpjitterbuffer latency=20 ! rtpbalancedepay ! balancedec ! videoconvert ! autovideosink sync=false
 * ]| receives and shows the stream of rtpbalancepay's example, which sends it:
 * |[
 * gst-launch-1.0 volraysrc is-live=true ! video/x-raw,width=640,height=360,framerate=30/1 ! balanceenc key-int-max=30 ! rtpbalancepay pt=96 mtu=1400 ! udpsink host=127.0.0.1 port=5000
 * ]|
 */
// rtpbalancedepay: reassembles the slices of rtpbalancepay's packets
// (gst/rtp_balance_format.h) and pushes one version-3 balance frame per RTP
// frame when its marker packet arrives, or when a packet of a later frame
// (or EOS) shows that the marker was lost.  Slices of which a fragment is
// missing, and rows no packet described at all, become missing entries of the
// slice table (codec/frame_header.h): balancedec decodes the rest and keeps the
// old pixels there.  A frame none of whose packets arrived is not pushed
// (balancedec sees the frame-number gap).  Packets of a frame already pushed
// (late or duplicated) are dropped.
//
// Output caps: video/x-balance with the in-band width, height and
// stream-version.  Upstream force-key-unit events from balancedec pass on to
// rtpbin, which sends RTCP PLI (GstRTPBaseDepayload's default).
#include "gst/gstrtpbalancedepay.h"

#include <gst/base/gstbytereader.h>
#include <gst/rtp/gstrtpbuffer.h>
#include <lz4.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <vector>

#include "codec/frame_header.h"
#include "gst/gstbalanceelements.h"
#include "gst/rtp_balance_format.h"

GST_DEBUG_CATEGORY_STATIC(gst_rtp_balance_depay_debug);
#define GST_CAT_DEFAULT gst_rtp_balance_depay_debug

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("application/x-rtp, media = (string) video, clock-rate = (int) 90000, "
                    "encoding-name = (string) X-BALANCE"));

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-balance, stream-version = (int) 3, width = (int) [ 1, 8192 ], "
                                            "height = (int) [ 1, 8192 ]"));

namespace {
// A frame's fragments are kept as they arrive (memory grows with the bytes
// received, not with the sizes a packet claims), up to this many bytes.
constexpr size_t kMaxFrameBytes = 256u << 20;

struct SliceAssembly {
  balance::SliceEntry entry;
  std::map<uint32_t, std::vector<uint8_t>> fragments;  // by offset
  bool complete() const {
    uint32_t end = 0;
    for (const auto &[off, bytes] : fragments) {
      if (off > end) return false;
      end = std::max<uint32_t>(end, off + static_cast<uint32_t>(bytes.size()));
    }
    return end == entry.packed_size;
  }
  // The slice's bytes, in `out` (entry.packed_size of them); complete() first.
  void copy_to(uint8_t *out) const {
    for (const auto &[off, bytes] : fragments) std::memcpy(out + off, bytes.data(), bytes.size());
  }
};

struct FrameAssembly {
  bool active = false;
  balance::FrameHeader header;  // the frame fields; slices filled when pushed
  GstClockTime pts = GST_CLOCK_TIME_NONE;
  uint32_t rtptime = 0;
  std::map<uint16_t, SliceAssembly> slices;  // by first row
  size_t bytes = 0;                          // received so far
};

struct DepayPrivate {
  FrameAssembly frame;
  bool have_pushed = false;
  uint32_t last_pushed = 0;          // frame number
  uint32_t last_pushed_rtptime = 0;  // and RTP timestamp of the last frame pushed
  int caps_width = 0, caps_height = 0;
  guint frames_pushed = 0, frames_partial = 0;
};
}  // namespace

struct _GstRtpBalanceDepay {
  GstRTPBaseDepayload parent;
  DepayPrivate *priv;
};

G_DEFINE_TYPE(GstRtpBalanceDepay, gst_rtp_balance_depay, GST_TYPE_RTP_BASE_DEPAYLOAD);
GST_ELEMENT_REGISTER_DEFINE(rtpbalancedepay, "rtpbalancedepay", GST_RANK_SECONDARY, GST_TYPE_RTP_BALANCE_DEPAY);

// Builds the version-3 frame of what arrived: complete slices in row order, the
// rows between them as missing entries.
static GstBuffer *build_frame(FrameAssembly &f) {
  balance::FrameHeader &h = f.header;
  h.slices.clear();
  const int rows = h.blocks_y();
  int cursor = 0;
  size_t payload = 0;
  std::vector<const SliceAssembly *> used;
  for (const auto &[first, s] : f.slices) {
    if (!s.complete() || first < cursor) continue;  // incomplete, or overlaps one taken (inconsistent sender)
    if (first > cursor) {
      balance::SliceEntry gap;
      gap.first_row = static_cast<uint16_t>(cursor);
      gap.rows = static_cast<uint16_t>(first - cursor);
      h.slices.push_back(gap);
    }
    h.slices.push_back(s.entry);
    used.push_back(&s);
    payload += s.entry.packed_size;
    cursor = first + s.entry.rows;
  }
  if (cursor < rows) {
    balance::SliceEntry gap;
    gap.first_row = static_cast<uint16_t>(cursor);
    gap.rows = static_cast<uint16_t>(rows - cursor);
    h.slices.push_back(gap);
  }
  GstBuffer *out = gst_buffer_new_allocate(nullptr, h.header_size() + payload, nullptr);
  GstMapInfo map;
  gst_buffer_map(out, &map, GST_MAP_WRITE);
  balance::write_header(h, map.data);
  uint8_t *p = map.data + h.header_size();
  for (const SliceAssembly *s : used) {
    s->copy_to(p);
    p += s->entry.packed_size;
  }
  gst_buffer_unmap(out, &map);
  GST_BUFFER_PTS(out) = f.pts;
  if (!h.key) GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DELTA_UNIT);
  return out;
}

static GstFlowReturn push_frame(GstRtpBalanceDepay *self) {
  DepayPrivate *p = self->priv;
  FrameAssembly &f = p->frame;
  if (!f.active) return GST_FLOW_OK;
  f.active = false;
  GstRTPBaseDepayload *depay = GST_RTP_BASE_DEPAYLOAD(self);
  if (f.header.width != p->caps_width || f.header.height != p->caps_height) {
    GstCaps *caps = gst_caps_new_simple("video/x-balance", "width", G_TYPE_INT, static_cast<int>(f.header.width),
                                        "height", G_TYPE_INT, static_cast<int>(f.header.height), "stream-version",
                                        G_TYPE_INT, static_cast<int>(balance::kStreamVersion), nullptr);
    const gboolean ok = gst_pad_set_caps(GST_RTP_BASE_DEPAYLOAD_SRCPAD(depay), caps);
    gst_caps_unref(caps);
    if (!ok) return GST_FLOW_NOT_NEGOTIATED;
    p->caps_width = f.header.width;
    p->caps_height = f.header.height;
  }
  GstBuffer *out = build_frame(f);
  const size_t missing = f.header.missing_slices();
  p->have_pushed = true;
  p->last_pushed = f.header.frame_number;
  p->last_pushed_rtptime = f.rtptime;
  ++p->frames_pushed;
  if (missing) {
    ++p->frames_partial;
    GST_INFO_OBJECT(self, "frame %u: %zu of %zu table entries missing", f.header.frame_number, missing,
                    f.header.slices.size());
  }
  f.slices.clear();
  f.bytes = 0;
  return gst_rtp_base_depayload_push(depay, out);
}

// Reads the packet; false (and a warning) if it is malformed.
static bool add_packet(GstRtpBalanceDepay *self, GstRTPBuffer *rtp, GstFlowReturn *ret) {
  DepayPrivate *p = self->priv;
  GstByteReader r;
  gst_byte_reader_init(&r, static_cast<const guint8 *>(gst_rtp_buffer_get_payload(rtp)),
                       gst_rtp_buffer_get_payload_len(rtp));
  guint8 version = 0, flags = 0;
  guint16 width = 0, height = 0, reserved = 0;
  guint32 number = 0, alpha_bits = 0, echo = 0;
  if (!gst_byte_reader_get_uint8(&r, &version) || !gst_byte_reader_get_uint8(&r, &flags) ||
      !gst_byte_reader_get_uint16_be(&r, &width) || !gst_byte_reader_get_uint16_be(&r, &height) ||
      !gst_byte_reader_get_uint16_be(&r, &reserved) || !gst_byte_reader_get_uint32_be(&r, &number) ||
      !gst_byte_reader_get_uint32_be(&r, &alpha_bits) || !gst_byte_reader_get_uint32_be(&r, &echo))
    return false;
  if (version != balance::kStreamVersion || (flags & ~balance::kPacketFlagKey) || reserved || width == 0 ||
      height == 0 || width > balance::kMaxDimension || height > balance::kMaxDimension)
    return false;
  // Late or repeated packets of a frame already pushed: not a later frame
  // number, not a later timestamp (a restarted encoder counts from 0 again, but
  // its timestamps go on).
  const uint32_t rtptime = gst_rtp_buffer_get_timestamp(rtp);
  if (p->have_pushed && static_cast<int32_t>(number - p->last_pushed) <= 0 &&
      static_cast<int32_t>(rtptime - p->last_pushed_rtptime) <= 0)
    return true;

  FrameAssembly &f = p->frame;
  if (f.active && (number != f.header.frame_number || rtptime != f.rtptime))
    *ret = push_frame(self);  // a later frame: the marker of this one was lost
  if (!f.active) {
    f.active = true;
    f.slices.clear();
    f.bytes = 0;
    f.header = balance::FrameHeader();
    f.header.width = width;
    f.header.height = height;
    f.header.frame_number = number;
    f.header.key = (flags & balance::kPacketFlagKey) != 0;
    std::memcpy(&f.header.alpha, &alpha_bits, 4);
    f.header.request_echo = echo;
    f.pts = GST_BUFFER_PTS(rtp->buffer);
    f.rtptime = rtptime;
  } else if (width != f.header.width || height != f.header.height ||
             ((flags & balance::kPacketFlagKey) != 0) != f.header.key) {
    return false;  // disagrees with the frame's other packets
  }

  const int rows_total = f.header.blocks_y();
  const size_t row_blocks = static_cast<size_t>(f.header.blocks_x());
  while (gst_byte_reader_get_remaining(&r) > 0) {
    guint16 first = 0, rows = 0;
    guint32 raw = 0, packed = 0, offset = 0;
    if (!gst_byte_reader_get_uint16_be(&r, &first) || !gst_byte_reader_get_uint16_be(&r, &rows) ||
        !gst_byte_reader_get_uint32_be(&r, &raw) || !gst_byte_reader_get_uint32_be(&r, &packed) ||
        !gst_byte_reader_get_uint32_be(&r, &offset))
      return false;
    const size_t max_raw = std::min<size_t>(balance::max_raw_size(rows * row_blocks), LZ4_MAX_INPUT_SIZE);
    if (rows == 0 || first + rows > rows_total || packed == 0 || offset >= packed || raw == 0 || raw > max_raw ||
        packed > static_cast<guint32>(LZ4_compressBound(static_cast<int>(raw))))
      return false;
    const guint32 len = std::min<guint32>(packed - offset, gst_byte_reader_get_remaining(&r));
    const guint8 *data = nullptr;
    if (len == 0 || !gst_byte_reader_get_data(&r, len, &data)) return false;
    if (f.bytes + len > kMaxFrameBytes) return false;
    SliceAssembly &s = f.slices[first];
    if (s.fragments.empty()) {
      s.entry.first_row = first;
      s.entry.rows = rows;
      s.entry.raw_size = raw;
      s.entry.packed_size = packed;
    } else if (s.entry.rows != rows || s.entry.raw_size != raw || s.entry.packed_size != packed) {
      return false;
    }
    std::vector<uint8_t> &frag = s.fragments[offset];
    f.bytes += len - std::min<size_t>(frag.size(), len);
    frag.assign(data, data + len);  // a duplicate replaces its first copy
  }
  return true;
}

static GstBuffer *gst_rtp_balance_depay_process(GstRTPBaseDepayload *depay, GstRTPBuffer *rtp) {
  GstRtpBalanceDepay *self = GST_RTP_BALANCE_DEPAY(depay);
  GstFlowReturn ret = GST_FLOW_OK;
  if (!add_packet(self, rtp, &ret)) {
    GST_ELEMENT_WARNING(self, STREAM, DECODE, ("Malformed balance RTP packet dropped"),
                        ("seqnum %u, %u payload bytes", gst_rtp_buffer_get_seq(rtp),
                         gst_rtp_buffer_get_payload_len(rtp)));
    return nullptr;
  }
  if (ret == GST_FLOW_OK && self->priv->frame.active && gst_rtp_buffer_get_marker(rtp)) push_frame(self);
  return nullptr;
}

static gboolean gst_rtp_balance_depay_set_caps(GstRTPBaseDepayload *, GstCaps *) {
  return TRUE;  // output caps follow the in-band frame size
}

static gboolean gst_rtp_balance_depay_handle_event(GstRTPBaseDepayload *depay, GstEvent *event) {
  GstRtpBalanceDepay *self = GST_RTP_BALANCE_DEPAY(depay);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_EOS: push_frame(self); break;  // a frame whose marker was lost
    case GST_EVENT_FLUSH_STOP:
      self->priv->frame = FrameAssembly();
      self->priv->have_pushed = false;
      break;
    default: break;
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
