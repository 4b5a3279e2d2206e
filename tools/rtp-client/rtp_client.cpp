// SPDX-License-Identifier: LGPL-2.1-or-later
// rtp-client: the RTP/UDP client of pipelines/client-udp.sh with retransmission.
// gst-launch cannot give rtpbin its rtprtxreceive (request-aux-receiver) nor
// set the session's RTCP bandwidth; this program builds the same pipeline in
// code (receiver_pipeline.h) and runs it until EOS, an error, --frames decoded
// frames or SIGINT/SIGTERM.  With --print-latency it prints volraynav's
// volraynav-latency messages (when the sink description has a volraynav) on
// stdout.  With --rtsp URL it is an RTSP client of tools/volray-server instead:
// rtspsrc (--user/--password; rtsps:// accepts a self-signed certificate with
// --insecure-tls) ! rtpbalancedepay ! balancedec ! SINK, where the default SINK
// starts with volraynav protocol=rtsp (the requests go in the RTSP session).
// Its defaults receive this project's stream as pipelines/server-udp.sh sends
// it (rtpbalancepay's X-BALANCE caps with the transport-wide sequence number,
// rtpbalancedepay), so that `rtp-client` by hand shows that server's frames.
// Exit status: 0 on a clean end, 1 on an error, 2 on bad options.
#include <gst/gst.h>

#include <atomic>
#include <cstdio>
#include <functional>
#include <string>

#include "tools/common/live_run.h"
#include "tools/common/plugin_find.h"
#include "tools/common/rtp_session.h"
#include "tools/common/tool_options.h"
#include "tools/rtp-client/receiver_pipeline.h"

namespace {

// volraynav's latency messages on stdout (--print-latency).
void print_latency_message(GstMessage *msg) {
  if (!gst_message_has_name(msg, "volraynav-latency")) return;
  gchar *str = gst_structure_to_string(gst_message_get_structure(msg));
  std::printf("element message from %s: %s\n", GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), str);
  std::fflush(stdout);
  g_free(str);
}

// Runs `pipeline` until EOS, an error, `max_frames` decoded frames (0: no
// limit) or a signal.  False on an error.
bool run_live(GstElement *pipeline, guint max_frames, bool print_latency, std::function<guint()> frames_decoded,
              const std::string &start_failure) {
  balance::LiveRun run("rtp-client", pipeline);
  if (print_latency) run.on_element(print_latency_message);
  if (max_frames > 0) run.finish_when(50, [&] { return frames_decoded() >= max_frames; });
  return run.run(start_failure);
}

// --output: "window", "fake" or a directory for numbered PNGs.
std::string sink_for(const std::string &output) {
  if (output == "window") return "videoconvert ! autovideosink sync=false";
  if (output == "fake") return "fakesink sync=false";
  g_mkdir_with_parents(output.c_str(), 0755);
  gchar *location = g_build_filename(output.c_str(), "frame-%05d.png", nullptr);
  std::string sink = std::string("videoconvert ! pngenc ! multifilesink location=\"") + location + "\"";
  g_free(location);
  return sink;
}

// --rtsp: rtspsrc ! rtpbalancedepay ! balancedec ! SINK, frames counted at
// balancedec's src pad.  Returns the exit status.
int run_rtsp(guint max_frames, bool print_latency, const std::string &url, const char *user, const char *password,
             bool insecure, guint latency, const std::string &sink) {
  std::string desc =
      "rtspsrc name=rtsp latency=" + std::to_string(latency) + " ! rtpbalancedepay ! balancedec name=dec ! " + sink;
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch_full(desc.c_str(), nullptr, GST_PARSE_FLAG_FATAL_ERRORS, &err);
  if (!pipeline) {
    std::fprintf(stderr, "rtp-client: cannot build \"%s\": %s\n", desc.c_str(), err ? err->message : "?");
    g_clear_error(&err);
    return 1;
  }
  GstElement *rtsp = gst_bin_get_by_name(GST_BIN(pipeline), "rtsp");
  g_object_set(rtsp, "location", url.c_str(), nullptr);  // no quoting in a launch line
  if (user) g_object_set(rtsp, "user-id", user, nullptr);
  if (password) g_object_set(rtsp, "user-pw", password, nullptr);
  if (insecure) g_object_set(rtsp, "tls-validation-flags", 0, nullptr);
  gst_object_unref(rtsp);
  auto *count = new std::atomic<guint>(0);
  GstElement *dec = gst_bin_get_by_name(GST_BIN(pipeline), "dec");
  GstPad *pad = gst_element_get_static_pad(dec, "src");
  gst_pad_add_probe(
      pad, GST_PAD_PROBE_TYPE_BUFFER,
      [](GstPad *, GstPadProbeInfo *, gpointer c) {
        ++*static_cast<std::atomic<guint> *>(c);
        return GST_PAD_PROBE_OK;
      },
      count, nullptr);
  gst_object_unref(pad);
  gst_object_unref(dec);
  std::fprintf(stderr, "rtp-client: RTSP session at %s\n", url.c_str());
  const bool ok = run_live(
      pipeline, max_frames, print_latency, [count] { return count->load(); }, "the pipeline does not start");
  gst_element_set_state(pipeline, GST_STATE_NULL);
  std::fprintf(stderr, "rtp-client: %u frames decoded\n", count->load());
  gst_object_unref(pipeline);
  delete count;
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char **argv) {
  balance::ReceiverConfig config;
  gchar *host = nullptr, *caps = nullptr, *output = nullptr, *sink = nullptr, *depay = nullptr;
  gint port = 5000, latency = static_cast<gint>(config.latency_ms), pt = 96, rtx_pt = 97, frames = 0;
  gint min_interval_ms = 50;
  gdouble bandwidth = config.session_bandwidth;
  gboolean no_rtx = FALSE, print_latency = FALSE, insecure_tls = FALSE, read_time = FALSE;
  gchar *rtsp_url = nullptr, *user = nullptr, *password = nullptr;
  const GOptionEntry entries[] = {
      {"host", 0, 0, G_OPTION_ARG_STRING, &host, "server host (receives our RTCP on PORT+5)", "HOST"},
      {"port", 'p', 0, G_OPTION_ARG_INT, &port, "RTP port (RTCP on PORT+1), default 5000", "PORT"},
      {"caps", 0, 0, G_OPTION_ARG_STRING, &caps,
       "application/x-rtp caps of the stream (default: rtpbalancepay's, X-BALANCE with TWCC)", "CAPS"},
      {"pt", 0, 0, G_OPTION_ARG_INT, &pt, "payload type, default 96", "PT"},
      {"rtx-pt", 0, 0, G_OPTION_ARG_INT, &rtx_pt, "retransmission payload type, default 97", "PT"},
      {"no-rtx", 0, 0, G_OPTION_ARG_NONE, &no_rtx, "no NACKs, no retransmission (PLI only)", nullptr},
      {"read-time", 0, 0, G_OPTION_ARG_NONE, &read_time,
       "report RTP arrival times as udpsrc read the packets, not as the kernel received them", nullptr},
      {"latency", 'l', 0, G_OPTION_ARG_INT, &latency, "jitterbuffer latency in ms, default 200", "MS"},
      {"bandwidth", 0, 0, G_OPTION_ARG_DOUBLE, &bandwidth, "session bandwidth for the RTCP interval, bit/s", "BPS"},
      {"rtcp-min-interval", 0, 0, G_OPTION_ARG_INT, &min_interval_ms, "minimum RTCP interval in ms, default 50", "MS"},
      {"depayloader", 0, 0, G_OPTION_ARG_STRING, &depay, "depayloader element, default rtpbalancedepay", "NAME"},
      {"output", 'o', 0, G_OPTION_ARG_STRING, &output, "window, fake or a PNG directory (default fake)", "OUT"},
      {"sink", 0, 0, G_OPTION_ARG_STRING, &sink, "gst-launch description after balancedec (overrides --output)",
       "DESC"},
      {"frames", 'n', 0, G_OPTION_ARG_INT, &frames, "stop after this many decoded frames", "N"},
      {"print-latency", 0, 0, G_OPTION_ARG_NONE, &print_latency, "print volraynav's latency messages on stdout",
       nullptr},
      {"rtsp", 0, 0, G_OPTION_ARG_STRING, &rtsp_url,
       "an RTSP client of tools/volray-server (rtsp:// or rtsps://) instead of RTP/UDP", "URL"},
      {"user", 0, 0, G_OPTION_ARG_STRING, &user, "RTSP user name", "NAME"},
      {"password", 0, 0, G_OPTION_ARG_STRING, &password, "RTSP password", "PW"},
      {"insecure-tls", 0, 0, G_OPTION_ARG_NONE, &insecure_tls, "rtsps: accept any certificate (self-signed)", nullptr},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  std::string option_error;
  if (!balance::parse_tool_options(argc, argv, "- balanced-sampling RTP/UDP client with retransmission", entries,
                                   nullptr, &option_error)) {
    std::fprintf(stderr, "rtp-client: %s\n", option_error.c_str());
    return 2;
  }
  if (port <= 0 || port > 65530 || latency < 0 || pt < 0 || pt > 127 || rtx_pt < 0 || rtx_pt > 127 || pt == rtx_pt ||
      frames < 0 || min_interval_ms < 0 || bandwidth <= 0) {
    std::fprintf(stderr, "rtp-client: bad option value (see --help)\n");
    return 2;
  }
  if (!balance::find_project_plugin("rtp-client", "balancedec")) return 1;
  if (rtsp_url) {
    if (std::string(rtsp_url).rfind("rtsp", 0) != 0) {
      std::fprintf(stderr, "rtp-client: --rtsp wants an rtsp:// or rtsps:// URL\n");
      return 2;
    }
    const std::string out_sink = sink ? sink : "volraynav protocol=rtsp ! " + sink_for(output ? output : "fake");
    const int status = run_rtsp(static_cast<guint>(frames), print_latency, rtsp_url, user, password, insecure_tls,
                                static_cast<guint>(latency), out_sink);
    for (gchar *p : {rtsp_url, user, password, host, caps, output, sink, depay}) g_free(p);
    gst_deinit();
    return status;
  }
  if (host) config.server_host = host;
  config.rtp_port = port;
  config.pt = static_cast<guint>(pt);
  config.rtx_pt = static_cast<guint>(rtx_pt);
  // pipelines/common.sh's RTP_CAPS: the extmap makes rtpbin send TWCC feedback.
  config.rtp_caps = caps ? caps
                         : "application/x-rtp,media=(string)video,clock-rate=(int)90000,"
                           "encoding-name=(string)X-BALANCE,payload=(int)" +
                               std::to_string(pt) +
                               ",rtcp-fb-nack=(boolean)true,rtcp-fb-nack-pli=(boolean)true,extmap-1=(string)\"" +
                               balance::kTwccUri + "\"";
  config.rtx = !no_rtx;
  config.kernel_receive_time = !read_time;
  config.latency_ms = static_cast<guint>(latency);
  config.session_bandwidth = bandwidth;
  config.rtcp_min_interval = static_cast<GstClockTime>(min_interval_ms) * GST_MSECOND;
  config.depayloader = depay ? depay : "rtpbalancedepay";
  config.sink = sink ? sink : sink_for(output ? output : "fake");
  g_free(host);
  g_free(caps);
  g_free(output);
  g_free(sink);
  g_free(depay);

  int status = 0;
  try {
    balance::ReceiverPipeline receiver(config);
    std::fprintf(stderr, "rtp-client: listening on port %d, feedback to %s:%d, retransmission %s\n", config.rtp_port,
                 config.server_host.c_str(), config.rtp_port + 5, config.rtx ? "on" : "off");
    const bool ok = run_live(
        receiver.pipeline(), static_cast<guint>(frames), print_latency,
        [&receiver] { return receiver.frames_decoded(); },
        "the pipeline does not start (port " + std::to_string(config.rtp_port) + " in use?)");
    receiver.stop();
    const balance::KernelReceiveStats k = receiver.receive_time_stats();
    if (config.kernel_receive_time)
      std::fprintf(stderr,
                   "rtp-client: %" G_GUINT64_FORMAT
                   " packets at the kernel's arrival time (longest %.2f ms in the socket), %" G_GUINT64_FORMAT
                   " at the read time\n",
                   k.stamped, k.max_queued / 1e6, k.unstamped);
    const balance::RtxStats s = receiver.rtx_stats();
    std::fprintf(stderr,
                 "rtp-client: %u frames decoded; retransmission requests %u, packets received %u, "
                 "associated %u\n",
                 receiver.frames_decoded(), s.requests, s.packets, s.associated);
    status = ok ? 0 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "rtp-client: %s\n", e.what());
    status = 1;
  }
  gst_deinit();
  return status;
}
