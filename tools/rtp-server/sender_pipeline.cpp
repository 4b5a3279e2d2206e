// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/rtp-server/sender_pipeline.h"

#include <stdexcept>

#include "tools/common/pipeline_build.h"
#include "tools/common/rtp_session.h"

namespace balance {

SenderPipeline::SenderPipeline(const SenderConfig &c) {
  std::string desc = c.source;
  if (c.tcp) {
    // next-keyframe: a client that connects mid-stream starts at the first
    // packet of a key frame (there is no PLI over TCP to ask for one).
    gchar *tail = g_strdup_printf(
        " ! rtpstreampay ! tcpserversink name=tcp_sink host=%s port=%d sync=false async=false "
        "sync-method=next-keyframe",
        c.host.c_str(), c.port);
    desc += tail;
    g_free(tail);
  } else {
    const int rtcp_port = c.rtcp_port >= 0 ? c.rtcp_port : c.port + 5;
    gchar *tail = g_strdup_printf(
        " ! capsfilter name=twcc_caps "
        "udpsink name=rtp_sink host=%s port=%d sync=false async=false "
        "udpsink name=rtcp_sink host=%s port=%d sync=false async=false "
        "udpsrc name=rtcp_src port=%d caps=application/x-rtcp",
        c.host.c_str(), c.port, c.host.c_str(), c.port + 1, rtcp_port);
    desc += tail;
    g_free(tail);
    if (c.loss > 0.0) {
      gchar *loss = g_strdup_printf(" netsim name=loss drop-probability=%g", c.loss);
      desc += loss;
      g_free(loss);
    }
  }
  GError *err = nullptr;
  pipeline_ = gst_parse_launch_full(desc.c_str(), nullptr, GST_PARSE_FLAG_FATAL_ERRORS, &err);
  if (pipeline_ == nullptr) pipeline_fail("cannot build the server pipeline \"" + desc + "\"", err);
  gst_object_ref_sink(pipeline_);
  GstElement *enc = element("enc");
  try {
    if (enc == nullptr) pipeline_fail("the source description has no element named enc (balanceenc)");
    if (c.tcp)
      build_tcp(c, enc);
    else
      build_udp(c, enc);
  } catch (...) {
    if (enc) gst_object_unref(enc);
    rtx_.reset();
    gst_object_unref(pipeline_);
    throw;
  }
  gst_object_unref(enc);
}

void SenderPipeline::build_tcp(const SenderConfig &, GstElement *enc) {
  GstElement *sink = element("tcp_sink");
  g_object_set(enc, "tcp-sink", sink, nullptr);
  gst_object_unref(sink);
}

void SenderPipeline::build_udp(const SenderConfig &c, GstElement *enc) {
  // The payloader adds the transport-wide sequence number extension when its
  // downstream caps carry the extmap; the capsfilter also splits its buffer
  // lists, so each packet is stamped on its own (docs/design/balanceenc.md).
  GstElement *twcc = element("twcc_caps");
  gchar *caps_str = g_strdup_printf("application/x-rtp,extmap-1=(string)\"%s\"", kTwccUri);
  GstCaps *caps = gst_caps_from_string(caps_str);
  g_free(caps_str);
  g_object_set(twcc, "caps", caps, nullptr);
  gst_caps_unref(caps);

  GstElement *rb = gst_element_factory_make("rtpbin", "rb");
  if (rb == nullptr) {
    gst_object_unref(twcc);
    pipeline_fail("rtpbin is not installed (gst-plugins-good)");
  }
  gst_util_set_object_arg(G_OBJECT(rb), "rtp-profile", "avpf");
  // Before send_rtp_sink_0 is requested: rtpbin asks for its aux sender then.
  if (c.rtx) rtx_ = std::make_unique<RtxSend>(rb, c.pt, c.rtx_pt, c.rtx_keep_ms);
  gst_bin_add(GST_BIN(pipeline_), rb);  // the pipeline takes the floating reference

  GstElement *rtp_sink = element("rtp_sink"), *rtcp_sink = element("rtcp_sink"), *rtcp_src = element("rtcp_src");
  GstElement *loss = element("loss");
  try {
    link_pads_or_fail(twcc, "src", rb, "send_rtp_sink_0");
    if (loss) {
      link_pads_or_fail(rb, "send_rtp_src_0", loss, "sink");
      link_pads_or_fail(loss, "src", rtp_sink, "sink");
    } else {
      link_pads_or_fail(rb, "send_rtp_src_0", rtp_sink, "sink");
    }
    link_pads_or_fail(rb, "send_rtcp_src_0", rtcp_sink, "sink");
    link_pads_or_fail(rtcp_src, "src", rb, "recv_rtcp_sink_0");
    // Sender reports often enough that receiver reports carry a round trip
    // within the first second, not after rtpbin's 5 s minimum.
    if (!tune_rtcp_feedback(rb, 0, c.session_bandwidth, c.rtcp_min_interval)) pipeline_fail("rtpbin has no session 0");
  } catch (...) {
    for (GstElement *e : {twcc, rtp_sink, rtcp_sink, rtcp_src, loss})
      if (e) gst_object_unref(e);
    throw;
  }
  for (GstElement *e : {twcc, rtp_sink, rtcp_sink, rtcp_src, loss})
    if (e) gst_object_unref(e);
  // RTCP receiver reports from this rtpbin, explicitly (no walk downstream).
  g_object_set(enc, "rtpbin", rb, "rtp-session", 0u, nullptr);
}

SenderPipeline::~SenderPipeline() {
  stop();
  gst_object_unref(pipeline_);
  rtx_.reset();  // after NULL: rtpbin asks for nothing any more
}

GstElement *SenderPipeline::element(const char *name) const { return gst_bin_get_by_name(GST_BIN(pipeline_), name); }

void SenderPipeline::stop() {
  if (stopped_) return;
  stopped_ = true;
  gst_element_set_state(pipeline_, GST_STATE_NULL);
}

}  // namespace balance
