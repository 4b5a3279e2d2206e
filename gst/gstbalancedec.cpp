// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-balancedec
 * @title: balancedec
 *
 * Decodes balanceenc's frames (video/x-balance, docs/design/codec.md) to RGBA; it needs
 * no GPU and no OpenGL.  A delta frame whose reference never arrived is not
 * shown, and a key unit is requested upstream (rtpbin turns the request into
 * RTCP PLI).  A frame with slices that rtpbalancedepay marked missing is shown
 * with the old pixels there, flagged corrupted (`discard-corrupted-frames` drops
 * such frames), and a key unit is requested.  Corrupt input is dropped and
 * counted against the base class's `max-errors`.  The request echo of the frame
 * header is attached to the output as a GstVolrayEcho meta, which volraynav reads
 * to measure the response latency (docs/user/remote-sessions.md, "Response latency").
 * A frame that equals balanceenc's source byte for byte (a still view after its
 * lossless frames, docs/design/codec.md) carries a GstBalanceExact custom meta
 * (field `frame-number`); the decoder sets it only when the pixels match the
 * hash the encoder sent.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 filesrc location=session.gdp ! gdpdepay ! balancedec ! videoconvert ! autovideosink
 * ]| plays back a stream recorded as in balanceenc's example.
 * |[
 * gst-launch-1.0 filesrc location=session.gdp ! gdpdepay ! balancedec ! videoconvert ! pngenc ! multifilesink
 * location=frame-%05d.png
 * ]| writes its frames as PNG files instead.
 */
// balancedec: a GstVideoDecoder around balance::Decoder (codec/decoder.h).
//
// Error policy:
//  - a delta frame whose reference never arrived (lost packets, a stream joined
//    mid-way) is not shown; the decoder asks upstream for a key unit
//    (gst_video_decoder_request_sync_point, which a depayloader and rtpbin turn
//    into RTCP PLI) and waits for it.  This is not counted as an error.
//  - a corrupt frame is dropped with GST_VIDEO_DECODER_ERROR, which posts a
//    warning and fails the stream only after the base class's `max-errors`
//    consecutive errors; a key unit is requested as the reference is gone.
//  - new caps (a size change) reset the decoder; the next frame must be a key.
//  - a frame with missing slices (rtpbalancedepay marks the slices it lost) is
//    decoded and shown with the old pixels there; so is a frame whose residual
//    blocks refer to such lost blocks.  While any block is invalid the frame is
//    flagged GST_VIDEO_CODEC_FRAME_FLAG_CORRUPTED (the base class's
//    `discard-corrupted-frames` drops those) and a key unit is requested, at most
//    once per kKeyRequestInterval of running time.
#include "gst/gstbalancedec.h"

#include "gst/gst_raii.h"

#include <memory>
#include <string>

#include "codec/codec_error.h"
#include "codec/decoder.h"
#include "codec/frame_header.h"
#include "gst/buffer_pool_warm.h"
#include "gst/gstbalanceelements.h"

GST_DEBUG_CATEGORY_STATIC(gst_balance_dec_debug);

// Between two key-unit requests while blocks stay invalid: about the round
// trip of a PLI and the key frame it brings.
static const GstClockTime kKeyRequestInterval = 100 * GST_MSECOND;
#define GST_CAT_DEFAULT gst_balance_dec_debug

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-balance, width = (int) [ 1, 8192 ], height = (int) [ 1, 8192 ]"));

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-raw, format = (string) RGBA, width = (int) [ 1, 8192 ], "
                                            "height = (int) [ 1, 8192 ], framerate = (fraction) [ 0/1, MAX ]"));

namespace {
struct DecPrivate {
  std::unique_ptr<balance::Decoder> decoder;
  GstVideoCodecState *output_state = nullptr;
  guint missing_reference = 0;                      // frames not shown for lack of a reference (stats)
  guint partial = 0;                                // frames shown with invalid blocks (stats)
  GstClockTime last_request = GST_CLOCK_TIME_NONE;  // running time of the last key request for invalid blocks
  bool warm_pool = false;                           // after the next frame shown (buffer_pool_warm.h)
};
}  // namespace

struct _GstBalanceDec {
  GstVideoDecoder parent;
  DecPrivate *priv;
};

G_DEFINE_TYPE(GstBalanceDec, gst_balance_dec, GST_TYPE_VIDEO_DECODER);
GST_ELEMENT_REGISTER_DEFINE(balancedec, "balancedec", GST_RANK_PRIMARY, GST_TYPE_BALANCE_DEC);

static gboolean gst_balance_dec_start(GstVideoDecoder *dec) {
  GstBalanceDec *self = GST_BALANCE_DEC(dec);
  self->priv->decoder = std::make_unique<balance::Decoder>();
  gst_video_decoder_set_packetized(dec, TRUE);
  return TRUE;
}

static gboolean gst_balance_dec_stop(GstVideoDecoder *dec) {
  DecPrivate *p = GST_BALANCE_DEC(dec)->priv;
  p->decoder.reset();
  g_clear_pointer(&p->output_state, gst_video_codec_state_unref);
  return TRUE;
}

static gboolean gst_balance_dec_flush(GstVideoDecoder *dec) {
  DecPrivate *p = GST_BALANCE_DEC(dec)->priv;
  if (p->decoder) p->decoder->reset();
  p->last_request = GST_CLOCK_TIME_NONE;
  return TRUE;
}

static gboolean gst_balance_dec_set_format(GstVideoDecoder *dec, GstVideoCodecState *state) {
  GstBalanceDec *self = GST_BALANCE_DEC(dec);
  DecPrivate *p = self->priv;
  const GstStructure *s = gst_caps_get_structure(state->caps, 0);
  gint width = 0, height = 0, version = balance::kStreamVersion;
  if (!gst_structure_get_int(s, "width", &width) || !gst_structure_get_int(s, "height", &height)) {
    GST_ELEMENT_ERROR(self, STREAM, FORMAT, (nullptr), ("caps without width/height: %" GST_PTR_FORMAT, state->caps));
    return FALSE;
  }
  if (gst_structure_has_field(s, "stream-version") && !gst_structure_get_int(s, "stream-version", &version))
    version = -1;
  if (version < balance::kOldestStreamVersion || version > balance::kStreamVersion) {
    GST_ELEMENT_ERROR(self, STREAM, WRONG_TYPE, ("Unsupported balance stream version %d", version),
                      ("this decoder reads versions %d to %d", balance::kOldestStreamVersion, balance::kStreamVersion));
    return FALSE;
  }
  g_clear_pointer(&p->output_state, gst_video_codec_state_unref);
  p->output_state = gst_video_decoder_set_output_state(dec, GST_VIDEO_FORMAT_RGBA, width, height, state);
  if (p->decoder) p->decoder->reset();
  p->warm_pool = true;
  return gst_video_decoder_negotiate(dec);
}

// The request echo of the bitstream, as a "GstVolrayEcho" custom meta (field
// "echo", guint) on the decoded buffer: volraynav matches it against the
// requests it sent to measure the response latency.
static void attach_request_echo(GstBuffer *buffer, guint32 echo) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi = gst_meta_get_info("GstVolrayEcho");
    if (!mi) {
      static const gchar *tags[] = {nullptr};
      mi = gst_meta_register_custom("GstVolrayEcho", tags, nullptr, nullptr, nullptr);
    }
    g_once_init_leave(&info, mi);
  }
  GstCustomMeta *meta = gst_buffer_add_custom_meta(buffer, "GstVolrayEcho");
  if (meta) gst_structure_set(gst_custom_meta_get_structure(meta), "echo", G_TYPE_UINT, echo, nullptr);
}

// An exact frame (codec/decoder.h exact(): the encoder's source byte for byte)
// carries the custom meta "GstBalanceExact" (field frame-number, the bitstream's
// frame number), so that a client can tell it apart, e.g. to save it.
static void attach_exact(GstBuffer *buffer, guint32 frame_number) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi = gst_meta_get_info("GstBalanceExact");
    if (!mi) {
      static const gchar *tags[] = {nullptr};
      mi = gst_meta_register_custom("GstBalanceExact", tags, nullptr, nullptr, nullptr);
    }
    g_once_init_leave(&info, mi);
  }
  GstCustomMeta *meta = gst_buffer_add_custom_meta(buffer, "GstBalanceExact");
  if (meta) gst_structure_set(gst_custom_meta_get_structure(meta), "frame-number", G_TYPE_UINT, frame_number, nullptr);
}

static GstFlowReturn gst_balance_dec_handle_frame(GstVideoDecoder *dec, GstVideoCodecFrame *frame) {
  GstBalanceDec *self = GST_BALANCE_DEC(dec);
  DecPrivate *p = self->priv;
  if (!p->output_state || !p->decoder) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, (nullptr), ("frame before caps"));
    gst_video_decoder_drop_frame(dec, frame);
    return GST_FLOW_NOT_NEGOTIATED;
  }
  // Decode with the input (and output) mapped for this scope only: the frame
  // (and its buffers) may go away in finish/drop below.
  enum class Outcome { kShown, kMissingReference, kCorrupt, kFlow } outcome = Outcome::kShown;
  GstFlowReturn ret = GST_FLOW_OK;
  std::string why;
  bool key = false, exact = false;
  guint32 echo = 0, number = 0;
  size_t invalid = 0, missing_slices = 0;
  {
    balance::BufferMap in(frame->input_buffer, GST_MAP_READ);
    if (!in) {
      GST_ELEMENT_ERROR(self, STREAM, DECODE, ("Cannot map the input buffer"), (nullptr));
      gst_video_decoder_drop_frame(dec, frame);
      return GST_FLOW_ERROR;
    }
    try {
      const balance::FrameHeader h = balance::parse_header(in.data(), in.size());
      const GstVideoInfo *info = &p->output_state->info;
      if (h.width != GST_VIDEO_INFO_WIDTH(info) || h.height != GST_VIDEO_INFO_HEIGHT(info))
        throw balance::BitstreamError("frame is " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                                      ", caps say " + std::to_string(GST_VIDEO_INFO_WIDTH(info)) + "x" +
                                      std::to_string(GST_VIDEO_INFO_HEIGHT(info)));
      ret = gst_video_decoder_allocate_output_frame(dec, frame);
      if (ret != GST_FLOW_OK) {
        outcome = Outcome::kFlow;
      } else {
        balance::VideoFrameMap out(info, frame->output_buffer, GST_MAP_WRITE);
        if (!out) throw std::runtime_error("cannot map the output frame");
        p->decoder->decode(in.data(), in.size(), out.plane(0), static_cast<size_t>(out.stride(0)));
        key = h.key;
        exact = p->decoder->exact();
        number = h.frame_number;
        echo = h.request_echo;
        invalid = p->decoder->invalid_blocks();
        missing_slices = h.missing_slices();
      }
    } catch (const balance::MissingReference &e) {
      outcome = Outcome::kMissingReference;
      why = e.what();
    } catch (const std::exception &e) {
      outcome = Outcome::kCorrupt;
      why = e.what();
    }
  }
  switch (outcome) {
    case Outcome::kShown:
      if (invalid > 0) {
        ++p->partial;
        GST_VIDEO_CODEC_FRAME_FLAG_SET(frame, GST_VIDEO_CODEC_FRAME_FLAG_CORRUPTED);
        const GstClockTime rt = gst_segment_to_running_time(&dec->input_segment, GST_FORMAT_TIME, frame->pts);
        const bool due = !GST_CLOCK_TIME_IS_VALID(rt) || !GST_CLOCK_TIME_IS_VALID(p->last_request) ||
                         rt < p->last_request || rt >= p->last_request + kKeyRequestInterval;
        GST_INFO_OBJECT(self, "frame shown with %zu invalid blocks (%zu slices missing)%s", invalid, missing_slices,
                        due ? "; requesting a key unit" : "");
        if (due) {
          p->last_request = rt;
          gst_video_decoder_request_sync_point(dec, frame, static_cast<GstVideoDecoderRequestSyncPointFlags>(0));
        }
      } else {
        p->last_request = GST_CLOCK_TIME_NONE;
      }
      if (key) GST_VIDEO_CODEC_FRAME_SET_SYNC_POINT(frame);
      if (echo != 0) attach_request_echo(frame->output_buffer, echo);
      if (exact) attach_exact(frame->output_buffer, number);
      ret = gst_video_decoder_finish_frame(dec, frame);
      // The first frame after caps is out: while the next one is awaited,
      // fault in the buffer it will be decoded into, instead of making it
      // (the viewer's first interaction) late by its page faults.
      if (p->warm_pool && ret == GST_FLOW_OK) {
        p->warm_pool = false;
        if (GstBufferPool *pool = gst_video_decoder_get_buffer_pool(dec)) {
          balance::warm_next_pool_buffer(pool);
          gst_object_unref(pool);
        }
      }
      return ret;
    case Outcome::kFlow:
      gst_video_decoder_drop_frame(dec, frame);
      return ret;
    case Outcome::kMissingReference:
      ++p->missing_reference;
      GST_INFO_OBJECT(self, "not showing frame: %s; requesting a key unit", why.c_str());
      gst_video_decoder_request_sync_point(dec, frame, static_cast<GstVideoDecoderRequestSyncPointFlags>(0));
      gst_video_decoder_drop_frame(dec, frame);
      return GST_FLOW_OK;
    case Outcome::kCorrupt:
    default:
      gst_video_decoder_request_sync_point(dec, frame, static_cast<GstVideoDecoderRequestSyncPointFlags>(0));
      gst_video_decoder_drop_frame(dec, frame);
      GST_VIDEO_DECODER_ERROR(self, 1, STREAM, DECODE, ("Corrupt balance frame dropped"), ("%s", why.c_str()), ret);
      return ret;
  }
}

static void gst_balance_dec_finalize(GObject *object) {
  GstBalanceDec *self = GST_BALANCE_DEC(object);
  gst_balance_dec_stop(GST_VIDEO_DECODER(self));
  delete self->priv;
  G_OBJECT_CLASS(gst_balance_dec_parent_class)->finalize(object);
}

static void gst_balance_dec_init(GstBalanceDec *self) {
  self->priv = new DecPrivate();
  gst_video_decoder_set_packetized(GST_VIDEO_DECODER(self), TRUE);
  gst_video_decoder_set_needs_format(GST_VIDEO_DECODER(self), TRUE);
  GST_PAD_SET_ACCEPT_TEMPLATE(GST_VIDEO_DECODER_SINK_PAD(self));
}

static void gst_balance_dec_class_init(GstBalanceDecClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstVideoDecoderClass *vdec_class = GST_VIDEO_DECODER_CLASS(klass);

  gobject_class->finalize = gst_balance_dec_finalize;
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "Balanced block-DCT decoder", "Codec/Decoder/Video",
                                        "Decodes balanceenc's sparse block-DCT residual frames to RGBA", "gst-balance");
  vdec_class->start = gst_balance_dec_start;
  vdec_class->stop = gst_balance_dec_stop;
  vdec_class->flush = gst_balance_dec_flush;
  vdec_class->set_format = gst_balance_dec_set_format;
  vdec_class->handle_frame = gst_balance_dec_handle_frame;

  GST_DEBUG_CATEGORY_INIT(gst_balance_dec_debug, "balancedec", 0, "balance decoder");
}
