// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's properties (see the header).
#include "gst/balance_enc_settings.h"

#include "codec/encoder.h"

namespace balance {
namespace {

static_assert(DEFAULT_SLICE_SIZE == Encoder::kDefaultSliceBytes, "one default slice size");

#define GST_TYPE_BALANCE_SAMPLING (gst_balance_sampling_get_type())
GType gst_balance_sampling_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {kSamplingPredicted, "Rank blocks by the predicted error sigma_r", "predicted-error"},
      {kSamplingLevel, "Rank blocks by sigma_l", "level-error"},
      {kSamplingGradient, "Rank blocks by sigma_{l-1} - sigma_l", "error-gradient"},
      {kSamplingLevelOnly, "Rank blocks by level only (l_max - l)", "level-only"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstBalanceSampling", values));
  return type;
}

#define GST_TYPE_BALANCE_INTERRUPT (gst_balance_interrupt_get_type())
GType gst_balance_interrupt_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {{kInterruptStandard, "Continue while E_next < E_now", "standard"},
                                      {kInterruptBias05, "Continue while 0.5 E_next < E_now", "bias-0.5"},
                                      {kInterruptBias2, "Continue while 2 E_next < E_now", "bias-2"},
                                      {kInterruptHalfTime, "Continue while t < 0.5 latency", "half-time"},
                                      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstBalanceInterrupt", values));
  return type;
}

constexpr GParamFlags kLive =
    static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
constexpr GParamFlags kReady =
    static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);

void install_stream_properties(GObjectClass *k) {
  g_object_class_install_property(
      k, PROP_QUALITY,
      g_param_spec_int("quality", "Quality",
                       "0: alpha chosen per frame by the controller; 1..100: a fixed JPEG quality, quantized "
                       "with libjpeg's (jpegenc's) steps at that quality (1..4 as 5, 100 as 99), the baselines",
                       0, 100, DEFAULT_QUALITY, kLive));
  g_object_class_install_property(
      k, PROP_KEY_INT_MAX,
      g_param_spec_uint("key-int-max", "Key frame interval",
                        "Maximum number of frames from one key frame to the next (0 = only the first and on "
                        "request)",
                        0, G_MAXUINT, DEFAULT_KEY_INT_MAX, kLive));
  g_object_class_install_property(
      k, PROP_LATENCY,
      g_param_spec_uint("latency", "Latency",
                        "Target frame latency in milliseconds, from the request to the frame's arrival at the client",
                        1, 60000, DEFAULT_LATENCY, kLive));
  g_object_class_install_property(
      k, PROP_BANDWIDTH,
      g_param_spec_double("bandwidth", "Bandwidth",
                          "Start value and fallback of the bandwidth estimate in bytes per second, until network "
                          "feedback (TWCC, QoS, TCP) arrives, and what it returns to through silence",
                          0.0, 1e13, DEFAULT_BANDWIDTH, kLive));
  g_object_class_install_property(
      k, PROP_SLICE_SIZE,
      g_param_spec_uint("slice-size", "Slice size",
                        "Target size in bytes of an independently decodable slice of whole block rows (about two "
                        "slices to an RTP packet of MTU 1400 with rtpbalancepay, so a lost packet costs only its "
                        "slices); 0: one slice per frame (smallest output, for TCP or files)",
                        0, G_MAXINT32, DEFAULT_SLICE_SIZE, kLive));
  g_object_class_install_property(
      k, PROP_RTPBIN,
      g_param_spec_object("rtpbin", "RTP bin",
                          "The rtpbin that sends this stream: its RTCP receiver reports (on-ssrc-active) feed the "
                          "latency and loss estimate.  NULL: look for an rtpbin send_rtp_sink pad downstream",
                          GST_TYPE_ELEMENT, kLive));
  g_object_class_install_property(k, PROP_RTP_SESSION,
                                  g_param_spec_uint("rtp-session", "RTP session",
                                                    "The session (the N of send_rtp_sink_N) of this stream in `rtpbin`",
                                                    0, G_MAXUINT, DEFAULT_RTP_SESSION, kLive));
  g_object_class_install_property(
      k, PROP_TCP_SINK,
      g_param_spec_object("tcp-sink", "TCP sink",
                          "The tcpserversink that sends this stream over TCP (rtpstreampay): TCP_INFO of its "
                          "clients (delivery rate, round trip, backlog) feeds the bandwidth and latency "
                          "estimate.  NULL: none",
                          GST_TYPE_ELEMENT, kLive));
  g_object_class_install_property(
      k, PROP_MODEL,
      g_param_spec_string("model", "Model", "Error model file (tools/train-model); NULL: the shipped default model",
                          nullptr, kReady));
}

// The research switches: "Tuning:" in the blurb (the header says why).
void install_tuning_properties(GObjectClass *k) {
  g_object_class_install_property(
      k, PROP_ITERATION_TIME,
      g_param_spec_double("iteration-time", "Iteration time",
                          "Tuning: render time per refinement iteration (the paper's delta-t) in milliseconds", 0.1,
                          10000.0, DEFAULT_ITERATION_TIME, kLive));
  g_object_class_install_property(
      k, PROP_SAMPLING,
      g_param_spec_enum("sampling", "Sampling", "Tuning: block ranking criterion of the sampling control",
                        GST_TYPE_BALANCE_SAMPLING, DEFAULT_SAMPLING, kLive));
  g_object_class_install_property(
      k, PROP_INTERRUPT,
      g_param_spec_enum("interrupt", "Interrupt", "Tuning: when to stop refining and send the frame",
                        GST_TYPE_BALANCE_INTERRUPT, DEFAULT_INTERRUPT, kLive));
  g_object_class_install_property(
      k, PROP_POST_ITERATIONS,
      g_param_spec_boolean("post-iterations", "Post iterations",
                           "Tuning: post a balanceenc-iteration element message for every controller decision "
                           "(predicted errors, alphas, budgets), for plots like the paper's Fig. 1",
                           DEFAULT_POST_ITERATIONS, kLive));
  g_object_class_install_property(
      k, PROP_SHORTER_ITERATIONS,
      g_param_spec_boolean("shorter-iterations", "Shorter iterations",
                           "Tuning: near the end of the latency budget, where a refinement iteration of "
                           "iteration-time would leave the frame only a much coarser quantization, try shorter ones "
                           "before sending (false: every iteration is planned for iteration-time, as in the paper)",
                           DEFAULT_SHORTER_ITERATIONS, kLive));
  g_object_class_install_property(
      k, PROP_LATENCY_FEEDBACK,
      g_param_spec_boolean("latency-feedback", "Latency feedback",
                           "Tuning: hold back as much of the latency target as the client's latency reports "
                           "(volraynav, in its frame requests) say the plan misses for 95 % of the frames: the "
                           "request's trip, the client's decode, queues not modelled (false: plan every frame for "
                           "the target)",
                           DEFAULT_LATENCY_FEEDBACK, kLive));
  g_object_class_install_property(
      k, PROP_MEASURED_FLOOR,
      g_param_spec_boolean("measured-floor", "Measured floor",
                           "Tuning: count a fully refined block's error as its measured quantization error at the "
                           "alpha considered, not the error model's prediction of it (false: the model's level-7 "
                           "fits, as in the paper)",
                           DEFAULT_MEASURED_FLOOR, kLive));
}

}  // namespace

void install_enc_properties(GObjectClass *klass) {
  install_stream_properties(klass);
  install_tuning_properties(klass);
}

bool EncSettings::set(guint prop_id, const GValue *value) {
  switch (prop_id) {
    case PROP_QUALITY:
      quality = g_value_get_int(value);
      return true;
    case PROP_KEY_INT_MAX:
      key_int_max = g_value_get_uint(value);
      return true;
    case PROP_LATENCY:
      latency_ms = g_value_get_uint(value);
      return true;
    case PROP_BANDWIDTH:
      bandwidth_Bps = g_value_get_double(value);
      return true;
    case PROP_SLICE_SIZE:
      slice_size = g_value_get_uint(value);
      return true;
    case PROP_RTP_SESSION:
      rtp_session = g_value_get_uint(value);
      return true;
    case PROP_MODEL:
      if (const gchar *m = g_value_get_string(value))
        model = m;
      else
        model.reset();
      return true;
    case PROP_ITERATION_TIME:
      tuning.iteration_time_ms = g_value_get_double(value);
      return true;
    case PROP_SAMPLING:
      tuning.sampling = g_value_get_enum(value);
      return true;
    case PROP_INTERRUPT:
      tuning.interrupt = g_value_get_enum(value);
      return true;
    case PROP_POST_ITERATIONS:
      tuning.post_iterations = g_value_get_boolean(value);
      return true;
    case PROP_SHORTER_ITERATIONS:
      tuning.shorter_iterations = g_value_get_boolean(value);
      return true;
    case PROP_LATENCY_FEEDBACK:
      tuning.latency_feedback = g_value_get_boolean(value);
      return true;
    case PROP_MEASURED_FLOOR:
      tuning.measured_floor = g_value_get_boolean(value);
      return true;
    default:
      return false;
  }
}

bool EncSettings::get(guint prop_id, GValue *value) const {
  switch (prop_id) {
    case PROP_QUALITY:
      g_value_set_int(value, quality);
      return true;
    case PROP_KEY_INT_MAX:
      g_value_set_uint(value, key_int_max);
      return true;
    case PROP_LATENCY:
      g_value_set_uint(value, latency_ms);
      return true;
    case PROP_BANDWIDTH:
      g_value_set_double(value, bandwidth_Bps);
      return true;
    case PROP_SLICE_SIZE:
      g_value_set_uint(value, slice_size);
      return true;
    case PROP_RTP_SESSION:
      g_value_set_uint(value, rtp_session);
      return true;
    case PROP_MODEL:
      g_value_set_string(value, model ? model->c_str() : nullptr);
      return true;
    case PROP_ITERATION_TIME:
      g_value_set_double(value, tuning.iteration_time_ms);
      return true;
    case PROP_SAMPLING:
      g_value_set_enum(value, tuning.sampling);
      return true;
    case PROP_INTERRUPT:
      g_value_set_enum(value, tuning.interrupt);
      return true;
    case PROP_POST_ITERATIONS:
      g_value_set_boolean(value, tuning.post_iterations);
      return true;
    case PROP_SHORTER_ITERATIONS:
      g_value_set_boolean(value, tuning.shorter_iterations);
      return true;
    case PROP_LATENCY_FEEDBACK:
      g_value_set_boolean(value, tuning.latency_feedback);
      return true;
    case PROP_MEASURED_FLOOR:
      g_value_set_boolean(value, tuning.measured_floor);
      return true;
    default:
      return false;
  }
}

ControlSettings EncSettings::control() const {
  ControlSettings cs;
  cs.quality = quality;
  cs.latency_s = latency_ms / 1000.0;
  cs.iteration_time_s = tuning.iteration_time_ms / 1000.0;
  cs.sampling = tuning.sampling;
  cs.interrupt = tuning.interrupt;
  cs.post_iterations = tuning.post_iterations;
  cs.shorter_iterations = tuning.shorter_iterations;
  cs.latency_feedback = tuning.latency_feedback;
  cs.measured_floor = tuning.measured_floor;
  return cs;
}

}  // namespace balance
