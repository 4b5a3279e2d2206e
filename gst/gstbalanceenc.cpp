// balanceenc: a GstVideoEncoder around balance::Encoder (codec/encoder.h).
//
// Each input frame is coded at the block levels of its GstVolrayMeta (all blocks
// at full level without one) and the alpha of the `quality` property.  A key
// frame is coded for the first frame, after a flush or caps change, on an
// upstream or downstream force-key-unit request (RTCP PLI/FIR arrive that way)
// and every `key-int-max` frames.
//
// The controller of the control work plugs in at encode_given_levels_and_alpha():
// it decides levels and alpha per frame and may probe sizes with the codec's
// Encoder::compressed_size() first.  This element does not answer the
// volray-steering query, so volraysrc refines on its own in front of it.
#include "gst/gstbalanceenc.h"

#include <memory>
#include <mutex>
#include <vector>

#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/quant_tables.h"
#include "gst/gstbalanceelements.h"
#include "gst/gstvolraymeta.h"

GST_DEBUG_CATEGORY_STATIC(gst_balance_enc_debug);
#define GST_CAT_DEFAULT gst_balance_enc_debug

enum { PROP_0, PROP_QUALITY, PROP_KEY_INT_MAX };

// quality 0 is reserved for the adaptive mode of the control work.
#define DEFAULT_QUALITY 85
#define MIN_QUALITY 1
#define DEFAULT_KEY_INT_MAX 0

#define BALANCE_CAPS_RANGE "width = (int) [ 1, 8192 ], height = (int) [ 1, 8192 ], framerate = (fraction) [ 0/1, MAX ]"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-raw, format = (string) RGBA, " BALANCE_CAPS_RANGE));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-balance, stream-version = (int) 1, " BALANCE_CAPS_RANGE));

namespace {
struct EncPrivate {
  std::unique_ptr<balance::Encoder> encoder;
  GstVideoCodecState *input_state = nullptr;
  std::vector<uint8_t> bits;
  guint frames_since_key = 0;
};
}  // namespace

struct _GstBalanceEnc {
  GstVideoEncoder parent;
  gint quality;        // under the object lock
  guint key_int_max;   // under the object lock
  EncPrivate *priv;
};

G_DEFINE_TYPE(GstBalanceEnc, gst_balance_enc, GST_TYPE_VIDEO_ENCODER);
GST_ELEMENT_REGISTER_DEFINE(balanceenc, "balanceenc", GST_RANK_NONE, GST_TYPE_BALANCE_ENC);

static void gst_balance_enc_set_property(GObject *object, guint prop_id, const GValue *value,
                                         GParamSpec *pspec) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_QUALITY: self->quality = g_value_get_int(value); break;
    case PROP_KEY_INT_MAX: self->key_int_max = g_value_get_uint(value); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec); break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_balance_enc_get_property(GObject *object, guint prop_id, GValue *value,
                                         GParamSpec *pspec) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_QUALITY: g_value_set_int(value, self->quality); break;
    case PROP_KEY_INT_MAX: g_value_set_uint(value, self->key_int_max); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec); break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void clear_state(GstBalanceEnc *self) {
  EncPrivate *p = self->priv;
  p->encoder.reset();
  g_clear_pointer(&p->input_state, gst_video_codec_state_unref);
  p->frames_since_key = 0;
}

static gboolean gst_balance_enc_stop(GstVideoEncoder *enc) {
  clear_state(GST_BALANCE_ENC(enc));
  return TRUE;
}

static gboolean gst_balance_enc_flush(GstVideoEncoder *enc) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  if (self->priv->encoder) self->priv->encoder->reset();  // the decoder lost its reference too
  return TRUE;
}

static gboolean gst_balance_enc_set_format(GstVideoEncoder *enc, GstVideoCodecState *state) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  EncPrivate *p = self->priv;
  const GstVideoInfo *info = &state->info;
  try {
    p->encoder = std::make_unique<balance::Encoder>(GST_VIDEO_INFO_WIDTH(info), GST_VIDEO_INFO_HEIGHT(info));
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Cannot encode this format"), ("%s", e.what()));
    return FALSE;
  }
  g_clear_pointer(&p->input_state, gst_video_codec_state_unref);
  p->input_state = gst_video_codec_state_ref(state);
  p->frames_since_key = 0;

  GstCaps *caps = gst_caps_new_simple("video/x-balance", "width", G_TYPE_INT, GST_VIDEO_INFO_WIDTH(info),
                                      "height", G_TYPE_INT, GST_VIDEO_INFO_HEIGHT(info), "framerate",
                                      GST_TYPE_FRACTION, GST_VIDEO_INFO_FPS_N(info), GST_VIDEO_INFO_FPS_D(info),
                                      "stream-version", G_TYPE_INT, static_cast<int>(balance::kStreamVersion),
                                      nullptr);
  GstVideoCodecState *out = gst_video_encoder_set_output_state(enc, caps, state);
  gst_video_codec_state_unref(out);

  // Each frame is coded when it arrives and leaves before the next one: at most
  // one frame interval of latency (none is claimed without a frame rate).
  GstClockTime latency = 0;
  if (GST_VIDEO_INFO_FPS_N(info) > 0)
    latency = gst_util_uint64_scale_int(GST_SECOND, GST_VIDEO_INFO_FPS_D(info), GST_VIDEO_INFO_FPS_N(info));
  gst_video_encoder_set_latency(enc, latency, latency);
  return gst_video_encoder_negotiate(enc);
}

static gboolean gst_balance_enc_propose_allocation(GstVideoEncoder *enc, GstQuery *query) {
  gst_query_add_allocation_meta(query, GST_VIDEO_META_API_TYPE, nullptr);
  return GST_VIDEO_ENCODER_CLASS(gst_balance_enc_parent_class)->propose_allocation(enc, query);
}

// The controller's entry point: codes one mapped RGBA frame at the given block
// levels (null: all full) and alpha into priv->bits.  Throws what the codec throws.
static balance::EncodedFrameInfo encode_given_levels_and_alpha(GstBalanceEnc *self, const GstVideoFrame *frame,
                                                               const guint8 *levels, float alpha, bool key) {
  EncPrivate *p = self->priv;
  return p->encoder->encode(static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(frame, 0)),
                            static_cast<size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0)), levels, alpha, key,
                            p->bits);
}

// Levels of the buffer's GstVolrayMeta, if it describes this frame's blocks.
static const guint8 *meta_levels(GstBalanceEnc *self, GstBuffer *buffer) {
  GstVolrayMeta *meta = gst_buffer_get_volray_meta(buffer);
  if (meta == nullptr || meta->levels == nullptr) return nullptr;
  const balance::Encoder &e = *self->priv->encoder;
  if (meta->blocks_x != static_cast<guint>(e.blocks_x()) || meta->blocks_y != static_cast<guint>(e.blocks_y())) {
    GST_WARNING_OBJECT(self, "volray meta has %ux%u blocks, frame %dx%d: coding all blocks at full level",
                       meta->blocks_x, meta->blocks_y, e.blocks_x(), e.blocks_y());
    return nullptr;
  }
  return meta->levels;
}

static GstFlowReturn gst_balance_enc_handle_frame(GstVideoEncoder *enc, GstVideoCodecFrame *frame) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  EncPrivate *p = self->priv;
  if (!p->encoder || !p->input_state) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, (nullptr), ("frame before caps"));
    gst_video_codec_frame_unref(frame);
    return GST_FLOW_NOT_NEGOTIATED;
  }
  GST_OBJECT_LOCK(self);
  const int quality = self->quality;
  const guint key_int_max = self->key_int_max;
  GST_OBJECT_UNLOCK(self);

  const bool key = GST_VIDEO_CODEC_FRAME_IS_FORCE_KEYFRAME(frame) ||
                   (key_int_max > 0 && p->frames_since_key + 1 >= key_int_max);
  GstVideoFrame vframe;
  if (!gst_video_frame_map(&vframe, &p->input_state->info, frame->input_buffer, GST_MAP_READ)) {
    GST_ELEMENT_ERROR(self, STREAM, ENCODE, ("Cannot map the input frame"), (nullptr));
    gst_video_codec_frame_unref(frame);
    return GST_FLOW_ERROR;
  }
  balance::EncodedFrameInfo info;
  try {
    info = encode_given_levels_and_alpha(self, &vframe, meta_levels(self, frame->input_buffer),
                                         balance::alpha_from_quality(quality), key);
  } catch (const std::exception &e) {
    gst_video_frame_unmap(&vframe);
    GST_ELEMENT_ERROR(self, STREAM, ENCODE, ("Encoding failed"), ("%s", e.what()));
    gst_video_codec_frame_unref(frame);
    return GST_FLOW_ERROR;
  }
  gst_video_frame_unmap(&vframe);

  p->frames_since_key = info.key ? 0 : p->frames_since_key + 1;
  frame->output_buffer = gst_video_encoder_allocate_output_buffer(enc, p->bits.size());
  gst_buffer_fill(frame->output_buffer, 0, p->bits.data(), p->bits.size());
  if (info.key)
    GST_VIDEO_CODEC_FRAME_SET_SYNC_POINT(frame);
  else
    GST_VIDEO_CODEC_FRAME_UNSET_SYNC_POINT(frame);
  GST_LOG_OBJECT(self, "frame %u: %s, %zu bytes", info.frame_number, info.key ? "key" : "delta", info.size);
  return gst_video_encoder_finish_frame(enc, frame);
}

static void gst_balance_enc_finalize(GObject *object) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  clear_state(self);
  delete self->priv;
  G_OBJECT_CLASS(gst_balance_enc_parent_class)->finalize(object);
}

static void gst_balance_enc_init(GstBalanceEnc *self) {
  self->priv = new EncPrivate();
  self->quality = DEFAULT_QUALITY;
  self->key_int_max = DEFAULT_KEY_INT_MAX;
  GST_PAD_SET_ACCEPT_TEMPLATE(GST_VIDEO_ENCODER_SINK_PAD(self));
}

static void gst_balance_enc_class_init(GstBalanceEncClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstVideoEncoderClass *venc_class = GST_VIDEO_ENCODER_CLASS(klass);

  gobject_class->set_property = gst_balance_enc_set_property;
  gobject_class->get_property = gst_balance_enc_get_property;
  gobject_class->finalize = gst_balance_enc_finalize;

  g_object_class_install_property(
      gobject_class, PROP_QUALITY,
      g_param_spec_int("quality", "Quality",
                       "JPEG-like quality of the coefficients (alpha = (200 - 2q)/100 for q >= 50, "
                       "50/q below; 0 is reserved for the adaptive mode)",
                       MIN_QUALITY, 100, DEFAULT_QUALITY,
                       static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_KEY_INT_MAX,
      g_param_spec_uint("key-int-max", "Key frame interval",
                        "Code a key frame at least every this many frames (0 = only the first "
                        "and on request)",
                        0, G_MAXUINT, DEFAULT_KEY_INT_MAX,
                        static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                 GST_PARAM_MUTABLE_PLAYING)));

  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "Balanced block-DCT encoder", "Codec/Encoder/Video",
                                        "Sparse block DCT + residual + LZ4 coding of progressively "
                                        "sampled frames (Frey, Sadlo, Ertl)",
                                        "gst-balance");

  venc_class->stop = gst_balance_enc_stop;
  venc_class->flush = gst_balance_enc_flush;
  venc_class->set_format = gst_balance_enc_set_format;
  venc_class->propose_allocation = gst_balance_enc_propose_allocation;
  venc_class->handle_frame = gst_balance_enc_handle_frame;

  GST_DEBUG_CATEGORY_INIT(gst_balance_enc_debug, "balanceenc", 0, "balance encoder");
}
