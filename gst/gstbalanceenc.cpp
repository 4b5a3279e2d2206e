// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-balanceenc
 * @title: balanceenc
 *
 * Encodes RGBA frames with the balance codec (docs/design/codec.md): 8x8 blocks, each
 * transformed at its sampling level (a sparse DCT of the samples at levels 0..4,
 * the full DCT above), quantized with the JPEG tables scaled by alpha, coded as a
 * residual against the previous frame and LZ4-compressed, in slices of whole
 * block rows (`slice-size`) so that a lost RTP packet of rtpbalancepay costs only
 * its slices.  The block levels come from the GstVolrayMeta of volraysrc; without
 * one every block is coded at full level.
 *
 * balanceenc is also the controller of the paper's loop
 * (docs/design/balanceenc.md): it answers volraysrc's steering query
 * (docs/design/protocols.md), decides after every refinement iteration whether
 * to refine on or to send the frame, and with `quality` 0 (the default) chooses
 * alpha per frame from the bandwidth estimate (QoS, TWCC and RTCP feedback) and
 * the `latency` target; `quality` 1..100 fixes alpha: jpegenc's quantizer steps
 * at that quality.  It posts one "balanceenc-frame" element message per sent frame.
 * Key frames: the first, after a flush or caps change, on a force-key-unit
 * request (RTCP PLI/FIR), when a client connects to the `tcp-sink`, and every
 * `key-int-max` frames.
 *
 * The properties whose description begins with "Tuning:" (`iteration-time`,
 * `sampling`, `interrupt`, `shorter-iterations`, `latency-feedback`,
 * `measured-floor`, `post-iterations`) are the research switches the
 * evaluation compares (docs/results/evaluation.md), not user options: their defaults are
 * the measured choice.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -e volraysrc is-live=true num-buffers=300 ! video/x-raw,width=640,height=360,framerate=30/1 !
 * balanceenc key-int-max=30 ! gdppay ! filesink location=session.gdp
 * ]| renders and codes 10 s of the built-in dataset, steered by balanceenc, into
 * a file that balancedec plays back (see balancedec).
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=100 ! video/x-raw,format=RGBA,width=320,height=240 ! balanceenc quality=60 !
 * balancedec ! videoconvert ! autovideosink
 * ]| codes a test pattern at the fixed quality 60 and shows it decoded.
 */
// balanceenc: a GstVideoEncoder around balance::Encoder (codec/encoder.h).
//
// Each input frame is coded at the block levels of its GstVolrayMeta (all blocks
// at full level without one) and the alpha of the `quality` property.  A key
// frame is coded for the first frame, after a flush or caps change, on an
// upstream or downstream force-key-unit request (RTCP PLI/FIR arrive that way),
// when a client connects to the tcp-sink, and every `key-int-max` frames.
//
// Control (docs/design/balanceenc.md): gst/balance_controller_glue.h answers the
// volray-steering query, decides per iteration (plan events upstream, the
// intermediate buffers dropped), probes sizes with Encoder::compressed_size(),
// codes the final frame at the chosen alpha (`quality` 0, the default) or the
// fixed one (1..100) and posts one "balanceenc-frame" element message per sent
// frame.  The link estimate it plans with comes from gst/balance_link_feedback.h
// (TWCC and QoS events from downstream, RTCP receiver reports of the rtpbin set
// in `rtpbin` / `rtp-session` or found downstream, TCP_INFO of the clients of
// the tcpserversink set in `tcp-sink`).
#include "gst/gstbalanceenc.h"

#include "gst/gst_raii.h"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/quant_tables.h"
#include "gst/balance_controller_glue.h"
#include "gst/balance_enc_settings.h"
#include "gst/balance_link_feedback.h"
#include "gst/gstbalanceelements.h"

GST_DEBUG_CATEGORY_STATIC(gst_balance_enc_debug);
#define GST_CAT_DEFAULT gst_balance_enc_debug

#define BALANCE_CAPS_RANGE "width = (int) [ 1, 8192 ], height = (int) [ 1, 8192 ], framerate = (fraction) [ 0/1, MAX ]"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw, format = (string) RGBA, " BALANCE_CAPS_RANGE));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-balance, stream-version = (int) 4, " BALANCE_CAPS_RANGE));  // balance::kStreamVersion

namespace {
struct EncPrivate {
  balance::EncSettings settings;  // the properties, under the object lock
  std::unique_ptr<balance::Encoder> encoder;
  GstVideoCodecState *input_state = nullptr;
  std::vector<uint8_t> bits;
  guint frames_since_key = 0;
  std::unique_ptr<balance::LinkFeedback> feedback;  // before the glue, which asks it
  std::unique_ptr<balance::ControllerGlue> glue;
  bool key_pending = false;     // a forced key unit arrived with an absorbed iteration
  bool discont_pending = true;  // the first frame sent after start or flush
};

// An intermediate iteration is absorbed into the next one, not dropped: it is
// no frame of the stream (the sent frame replaces it), so it posts no QoS drop
// message, which GstVideoEncoder's drop path does for every frame finished
// without data: a bus message per iteration, 33 of the 40 us that finishing an
// iteration took at 256x150, and 1.2 % of a 3 ms iteration (docs/results/iteration-cost.md).
// So the iteration is finished with an empty output buffer that pre_push holds
// back (pre_push's documented way not to push): the base class still pushes
// the events queued before it and releases it.  (GStreamer 1.26's
// gst_video_encoder_release_frame() would skip the events' push too.)
static constexpr GstFlowReturn kAbsorbed = GST_FLOW_CUSTOM_SUCCESS;

static GstFlowReturn absorb_iteration(GstVideoEncoder *enc, GstVideoCodecFrame *frame) {
  frame->output_buffer = gst_buffer_new();
  frame->duration = 0;  // the base class's bitrate estimate counts the sent frames' time only
  GST_VIDEO_CODEC_FRAME_UNSET_SYNC_POINT(frame);
  const GstFlowReturn ret = gst_video_encoder_finish_frame(enc, frame);
  return ret == kAbsorbed ? GST_FLOW_OK : ret;
}

static GstFlowReturn gst_balance_enc_pre_push(GstVideoEncoder *, GstVideoCodecFrame *frame) {
  // An encoded frame has a header at least: only an absorbed iteration is empty.
  return frame->output_buffer && gst_buffer_get_size(frame->output_buffer) == 0 ? kAbsorbed : GST_FLOW_OK;
}
}  // namespace

struct _GstBalanceEnc {
  GstVideoEncoder parent;
  EncPrivate *priv;
};

G_DEFINE_TYPE(GstBalanceEnc, gst_balance_enc, GST_TYPE_VIDEO_ENCODER);
GST_ELEMENT_REGISTER_DEFINE(balanceenc, "balanceenc", GST_RANK_NONE, GST_TYPE_BALANCE_ENC);

static void gst_balance_enc_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  if (prop_id == balance::PROP_RTPBIN || prop_id == balance::PROP_RTP_SESSION) {
    // Outside the object lock: the LinkFeedback logs with the element (which
    // takes that lock for its name) and has its own lock.
    GST_OBJECT_LOCK(self);
    if (prop_id == balance::PROP_RTP_SESSION) self->priv->settings.set(prop_id, value);
    const guint session = self->priv->settings.rtp_session;
    GST_OBJECT_UNLOCK(self);
    balance::LinkFeedback &feedback = *self->priv->feedback;
    if (prop_id == balance::PROP_RTPBIN) {
      feedback.set_rtpbin(GST_ELEMENT(g_value_get_object(value)), session);
    } else if (GstElement *rtpbin = feedback.rtpbin()) {  // re-aim an rtpbin already set
      feedback.set_rtpbin(rtpbin, session);
      gst_object_unref(rtpbin);
    }
    return;
  }
  if (prop_id == balance::PROP_TCP_SINK) {  // outside the object lock, as the rtpbin
    self->priv->feedback->set_tcp_sink(GST_ELEMENT(g_value_get_object(value)));
    return;
  }
  GST_OBJECT_LOCK(self);
  const bool known = self->priv->settings.set(prop_id, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
}

static void gst_balance_enc_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  if (prop_id == balance::PROP_RTPBIN) {
    g_value_take_object(value, self->priv->feedback->rtpbin());
    return;
  }
  if (prop_id == balance::PROP_TCP_SINK) {
    g_value_take_object(value, self->priv->feedback->tcp_sink());
    return;
  }
  GST_OBJECT_LOCK(self);
  const bool known = self->priv->settings.get(prop_id, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
}

static void clear_state(GstBalanceEnc *self) {
  EncPrivate *p = self->priv;
  p->encoder.reset();
  g_clear_pointer(&p->input_state, gst_video_codec_state_unref);
  p->frames_since_key = 0;
  p->key_pending = false;
  if (p->glue) p->glue->stop();
  if (p->feedback) p->feedback->reset();
}

// Loads the error model (the `model` property or the shipped one) for the stream.
static gboolean gst_balance_enc_start(GstVideoEncoder *enc) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  GST_OBJECT_LOCK(self);
  std::string path = self->priv->settings.model.value_or("");
  GST_OBJECT_UNLOCK(self);
  if (path.empty()) path = balance::ControllerGlue::default_model_path();
  try {
    self->priv->glue->load_model(path);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("Cannot load the error model \"%s\".", path.c_str()),
                      ("%s", e.what()));
    return FALSE;
  }
  GST_INFO_OBJECT(self, "error model %s", path.c_str());
  self->priv->discont_pending = true;
  return TRUE;
}

static gboolean gst_balance_enc_sink_query(GstVideoEncoder *enc, GstQuery *query) {
  if (GST_BALANCE_ENC(enc)->priv->glue->answer_steering_query(query)) return TRUE;
  return GST_VIDEO_ENCODER_CLASS(gst_balance_enc_parent_class)->sink_query(enc, query);
}

// Network feedback (QoS, TWCC) feeds the link estimate, then goes on as usual.
static gboolean gst_balance_enc_src_event(GstVideoEncoder *enc, GstEvent *event) {
  GST_BALANCE_ENC(enc)->priv->feedback->observe_upstream_event(event);
  return GST_VIDEO_ENCODER_CLASS(gst_balance_enc_parent_class)->src_event(enc, event);
}

static gboolean gst_balance_enc_stop(GstVideoEncoder *enc) {
  clear_state(GST_BALANCE_ENC(enc));
  return TRUE;
}

static gboolean gst_balance_enc_flush(GstVideoEncoder *enc) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  if (self->priv->encoder) self->priv->encoder->reset();  // the decoder lost its reference too
  self->priv->discont_pending = true;
  self->priv->glue->reset();
  self->priv->feedback->reset();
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

  GstCaps *caps = gst_caps_new_simple("video/x-balance", "width", G_TYPE_INT, GST_VIDEO_INFO_WIDTH(info), "height",
                                      G_TYPE_INT, GST_VIDEO_INFO_HEIGHT(info), "framerate", GST_TYPE_FRACTION,
                                      GST_VIDEO_INFO_FPS_N(info), GST_VIDEO_INFO_FPS_D(info), "stream-version",
                                      G_TYPE_INT, static_cast<int>(balance::kStreamVersion), nullptr);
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

static GstFlowReturn gst_balance_enc_handle_frame(GstVideoEncoder *enc, GstVideoCodecFrame *frame) {
  GstBalanceEnc *self = GST_BALANCE_ENC(enc);
  EncPrivate *p = self->priv;
  if (!p->encoder || !p->input_state) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, (nullptr), ("frame before caps"));
    gst_video_codec_frame_unref(frame);
    return GST_FLOW_NOT_NEGOTIATED;
  }
  GST_OBJECT_LOCK(self);
  const balance::EncSettings settings = self->priv->settings;
  GST_OBJECT_UNLOCK(self);
  const guint key_int_max = settings.key_int_max;
  p->encoder->set_slice_bytes(settings.slice_size);
  p->feedback->set_start_bandwidth(settings.bandwidth_Bps);
  p->glue->set_settings(settings.control());

  // A client that just joined the tcp-sink waits for a key frame: it gets
  // the next one, without a key-int-max (which would also restart a still
  // view's lossless frames, docs/design/codec.md).
  const bool forced = GST_VIDEO_CODEC_FRAME_IS_FORCE_KEYFRAME(frame) || p->feedback->take_tcp_client_joined();
  const bool key = forced || p->key_pending || (key_int_max > 0 && p->frames_since_key + 1 >= key_int_max);
  balance::FrameResult res;
  bool failed = false;
  {
    balance::VideoFrameMap vframe(&p->input_state->info, frame->input_buffer, GST_MAP_READ);
    if (!vframe) {
      GST_ELEMENT_ERROR(self, STREAM, ENCODE, ("Cannot map the input frame"), (nullptr));
      gst_video_codec_frame_unref(frame);
      return GST_FLOW_ERROR;
    }
    try {
      balance::FrameInput in;
      in.buffer = frame->input_buffer;
      in.rgba = vframe.plane(0);
      in.stride = static_cast<size_t>(vframe.stride(0));
      in.width = GST_VIDEO_FRAME_WIDTH(vframe.get());
      in.height = GST_VIDEO_FRAME_HEIGHT(vframe.get());
      in.key = key;
      res = p->glue->process(in, *p->encoder, p->bits, GST_VIDEO_ENCODER_SINK_PAD(enc));
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR(self, STREAM, ENCODE, ("Encoding failed"), ("%s", e.what()));
      failed = true;
    }
  }
  if (failed) {
    gst_video_codec_frame_unref(frame);
    return GST_FLOW_ERROR;
  }

  if (!res.send) {
    // An intermediate iteration: the controller asked volraysrc for another one.
    p->key_pending = key;
    return absorb_iteration(enc, frame);
  }
  p->key_pending = false;
  p->frames_since_key = res.key ? 0 : p->frames_since_key + 1;
  frame->output_buffer = gst_video_encoder_allocate_output_buffer(enc, p->bits.size());
  gst_buffer_fill(frame->output_buffer, 0, p->bits.data(), p->bits.size());
  // The base class marks its first frame discontinuous; that may have been an
  // absorbed iteration.
  if (p->discont_pending) GST_BUFFER_FLAG_SET(frame->output_buffer, GST_BUFFER_FLAG_DISCONT);
  p->discont_pending = false;
  if (res.key)
    GST_VIDEO_CODEC_FRAME_SET_SYNC_POINT(frame);
  else
    GST_VIDEO_CODEC_FRAME_UNSET_SYNC_POINT(frame);
  GST_LOG_OBJECT(self, "%s frame, %zu bytes", res.key ? "key" : "delta", res.bytes);
  const GstClockTime rt = gst_segment_to_running_time(&enc->output_segment, GST_FORMAT_TIME, frame->pts);
  const size_t bytes = res.bytes;
  const GstFlowReturn ret = gst_video_encoder_finish_frame(enc, frame);
  p->feedback->frame_sent(rt, bytes);
  p->glue->frame_pushed();
  return ret;
}

static void gst_balance_enc_finalize(GObject *object) {
  GstBalanceEnc *self = GST_BALANCE_ENC(object);
  clear_state(self);
  delete self->priv;
  G_OBJECT_CLASS(gst_balance_enc_parent_class)->finalize(object);
}

static void gst_balance_enc_init(GstBalanceEnc *self) {
  self->priv = new EncPrivate();
  self->priv->feedback = std::make_unique<balance::LinkFeedback>(GST_ELEMENT(self));
  balance::LinkFeedback *feedback = self->priv->feedback.get();
  self->priv->glue = std::make_unique<balance::ControllerGlue>(GST_ELEMENT(self), [feedback](double now) {
    feedback->poll_transport(now);  // TCP's state is read, not pushed
    return feedback->report(now);
  });
  GST_PAD_SET_ACCEPT_TEMPLATE(GST_VIDEO_ENCODER_SINK_PAD(self));
}

static void gst_balance_enc_class_init(GstBalanceEncClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstVideoEncoderClass *venc_class = GST_VIDEO_ENCODER_CLASS(klass);

  gobject_class->set_property = gst_balance_enc_set_property;
  gobject_class->get_property = gst_balance_enc_get_property;
  gobject_class->finalize = gst_balance_enc_finalize;

  balance::install_enc_properties(gobject_class);

  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "Balanced block-DCT encoder", "Codec/Encoder/Video",
                                        "Sparse block DCT + residual + LZ4 coding of progressively "
                                        "sampled frames (Frey, Sadlo, Ertl)",
                                        "gst-balance");

  venc_class->start = gst_balance_enc_start;
  venc_class->sink_query = gst_balance_enc_sink_query;
  venc_class->src_event = gst_balance_enc_src_event;
  venc_class->stop = gst_balance_enc_stop;
  venc_class->flush = gst_balance_enc_flush;
  venc_class->set_format = gst_balance_enc_set_format;
  venc_class->propose_allocation = gst_balance_enc_propose_allocation;
  venc_class->handle_frame = gst_balance_enc_handle_frame;
  venc_class->pre_push = gst_balance_enc_pre_push;

  GST_DEBUG_CATEGORY_INIT(gst_balance_enc_debug, "balanceenc", 0, "balance encoder");
}
