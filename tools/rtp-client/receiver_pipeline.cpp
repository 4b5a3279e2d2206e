// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/rtp-client/receiver_pipeline.h"

#include "tools/common/pipeline_build.h"
#include "tools/common/rtp_session.h"

namespace balance {

ReceiverPipeline::ReceiverPipeline(const ReceiverConfig &c) {
  const int rtcp_port = c.rtcp_port >= 0 ? c.rtcp_port : (c.rtp_port == 0 ? 0 : c.rtp_port + 1);
  const int feedback_port = c.feedback_port >= 0 ? c.feedback_port : c.rtp_port + 5;
  GstCaps *caps = gst_caps_from_string(c.rtp_caps.c_str());
  if (caps == nullptr || gst_caps_get_size(caps) != 1 ||
      !gst_structure_has_name(gst_caps_get_structure(caps, 0), "application/x-rtp")) {
    if (caps) gst_caps_unref(caps);
    pipeline_fail("the RTP caps \"" + c.rtp_caps + "\" are not one application/x-rtp structure");
  }

  GstElement *rb = gst_element_factory_make("rtpbin", "rb");
  if (rb == nullptr) {
    gst_caps_unref(caps);
    pipeline_fail("rtpbin is not installed (gst-plugins-good)");
  }
  gst_object_ref_sink(rb);

  // Everything but rtpbin comes from a description, as in the script.
  gchar *desc = g_strdup_printf(
      "udpsrc name=rtp_src port=%d "
      "udpsrc name=rtcp_src port=%d "
      "udpsink name=fb_sink host=%s port=%d sync=false async=false "
      "%s name=depay ! balancedec name=dec ! %s",
      c.rtp_port, rtcp_port, c.server_host.c_str(), feedback_port, c.depayloader.c_str(), c.sink.c_str());
  GError *err = nullptr;
  pipeline_ = gst_parse_launch_full(desc, nullptr, GST_PARSE_FLAG_FATAL_ERRORS, &err);
  g_free(desc);
  if (pipeline_ == nullptr) {
    gst_object_unref(rb);
    gst_caps_unref(caps);
    pipeline_fail("cannot build the client pipeline", err);
  }
  gst_object_ref_sink(pipeline_);
  GstElement *rtp_src = element("rtp_src");
  g_object_set(rtp_src, "caps", caps, nullptr);
  if (c.kernel_receive_time) receive_time_ = std::make_unique<KernelReceiveTime>(rtp_src);

  gst_util_set_object_arg(G_OBJECT(rb), "rtp-profile", "avpf");
  g_object_set(rb, "latency", c.latency_ms, "do-retransmission", c.rtx ? TRUE : FALSE, nullptr);
  // Before any recv pad exists: rtpbin asks for its aux receiver only then.
  if (c.rtx) rtx_ = std::make_unique<RtxReceive>(rb, c.pt, c.rtx_pt, caps);
  gst_caps_unref(caps);
  gst_bin_add(GST_BIN(pipeline_), rb);
  gst_object_unref(rb);  // the pipeline holds it

  depay_ = element("depay");
  g_signal_connect(rb, "pad-added", G_CALLBACK(on_pad_added), this);
  GstElement *rtcp_src = element("rtcp_src"), *fb_sink = element("fb_sink"), *dec = element("dec");
  try {
    link_pads_or_fail(rtp_src, "src", rb, "recv_rtp_sink_0");
    link_pads_or_fail(rtcp_src, "src", rb, "recv_rtcp_sink_0");
    link_pads_or_fail(rb, "send_rtcp_src_0", fb_sink, "sink");
    if (!tune_rtcp_feedback(rb, 0, c.session_bandwidth, c.rtcp_min_interval)) pipeline_fail("rtpbin has no session 0");
  } catch (...) {
    for (GstElement *e : {rtp_src, rtcp_src, fb_sink, dec}) gst_object_unref(e);
    gst_element_set_state(pipeline_, GST_STATE_NULL);
    gst_object_unref(pipeline_);
    gst_object_unref(depay_);
    throw;
  }
  GstPad *dec_src = gst_element_get_static_pad(dec, "src");
  gst_pad_add_probe(dec_src, GST_PAD_PROBE_TYPE_BUFFER, on_decoded, this, nullptr);
  gst_object_unref(dec_src);
  for (GstElement *e : {rtp_src, rtcp_src, fb_sink, dec}) gst_object_unref(e);
}

void ReceiverPipeline::stop() {
  if (stopped_) return;
  final_rtx_stats_ = rtx_ ? rtx_->stats() : RtxStats{};  // rtprtxreceive clears them when it stops
  stopped_ = true;
  gst_element_set_state(pipeline_, GST_STATE_NULL);
}

RtxStats ReceiverPipeline::rtx_stats() const {
  if (stopped_) return final_rtx_stats_;
  return rtx_ ? rtx_->stats() : RtxStats{};
}

KernelReceiveStats ReceiverPipeline::receive_time_stats() const {
  return receive_time_ ? receive_time_->stats() : KernelReceiveStats{};
}

ReceiverPipeline::~ReceiverPipeline() {
  stop();
  receive_time_.reset();  // before the pipeline: it holds udpsrc's pad
  gst_object_unref(depay_);
  gst_object_unref(pipeline_);
  rtx_.reset();  // after NULL: no signal can arrive any more
}

GstElement *ReceiverPipeline::element(const char *name) const { return gst_bin_get_by_name(GST_BIN(pipeline_), name); }

int ReceiverPipeline::bound_port(const char *udpsrc_name) const {
  GstElement *e = element(udpsrc_name);
  if (e == nullptr) return 0;
  int port = 0;
  g_object_get(e, "port", &port, nullptr);
  gst_object_unref(e);
  return port;
}

void ReceiverPipeline::set_feedback_port(int port) {
  GstElement *e = element("fb_sink");
  g_object_set(e, "port", port, nullptr);
  gst_object_unref(e);
}

// rtpbin exposes recv_rtp_src_0_SSRC_PT once the first packet of a stream
// left the jitterbuffer; the first one feeds the depayloader.
void ReceiverPipeline::on_pad_added(GstElement *, GstPad *pad, gpointer self_ptr) {
  auto *self = static_cast<ReceiverPipeline *>(self_ptr);
  if (!g_str_has_prefix(GST_PAD_NAME(pad), "recv_rtp_src_0_")) return;
  GstPad *sink = gst_element_get_static_pad(self->depay_, "sink");
  if (!gst_pad_is_linked(sink) && gst_pad_link(pad, sink) != GST_PAD_LINK_OK)
    GST_ELEMENT_ERROR(self->depay_, CORE, PAD, ("cannot link %s to the depayloader", GST_PAD_NAME(pad)), (nullptr));
  gst_object_unref(sink);
}

GstPadProbeReturn ReceiverPipeline::on_decoded(GstPad *, GstPadProbeInfo *, gpointer self_ptr) {
  ++static_cast<ReceiverPipeline *>(self_ptr)->frames_decoded_;
  return GST_PAD_PROBE_OK;
}

}  // namespace balance
