// SPDX-License-Identifier: LGPL-2.1-or-later
// rtp-server: the server of pipelines/server-udp.sh and server-tcp.sh.
// gst-launch can neither give balanceenc the rtpbin or tcpserversink that
// carries its stream (an element-valued property) nor give rtpbin its
// rtprtxsend (request-aux-sender) or set the session's RTCP interval; this
// program builds the pipeline in code (sender_pipeline.h) around a
// gst-launch description of the source, and runs it until EOS, an error or
// SIGINT/SIGTERM.  It prints a status line every --status seconds (frames,
// the bandwidth estimate and where it comes from) and, with --print-frames,
// every balanceenc-frame message.  Exit status: 0 on a clean end, 1 on an
// error, 2 on bad options.
#include <gst/gst.h>

#include <cstdio>
#include <string>

#include "tools/common/live_run.h"
#include "tools/common/plugin_find.h"
#include "tools/common/tool_options.h"
#include "tools/rtp-server/sender_pipeline.h"

namespace {

// What the status line says, from balanceenc's frame messages.
struct App {
  bool print_frames = false;
  guint64 frames = 0, bytes = 0;
  std::string last;  // the latest frame, summarised for the status line
};

void on_frame(App *app, const GstStructure *s) {
  guint64 bytes = 0;
  gdouble bw = 0, latency = 0, alpha = 0;
  const gchar *source = gst_structure_get_string(s, "bandwidth-source");
  gst_structure_get_uint64(s, "bytes", &bytes);
  gst_structure_get_double(s, "bandwidth", &bw);
  gst_structure_get_double(s, "frame-latency", &latency);
  gst_structure_get_double(s, "alpha", &alpha);
  ++app->frames;
  app->bytes += bytes;
  gchar *line = g_strdup_printf("last %" G_GUINT64_FORMAT
                                " B at alpha %.3g, estimated latency %.0f ms; "
                                "bandwidth %.3g MB/s (%s)",
                                bytes, alpha, latency * 1e3, bw / 1e6, source ? source : "?");
  app->last = line;
  g_free(line);
  if (app->print_frames) {
    gchar *str = gst_structure_to_string(s);
    std::printf("%s\n", str);
    std::fflush(stdout);
    g_free(str);
  }
}

void print_status(const App &app) {
  std::fprintf(stderr, "rtp-server: %" G_GUINT64_FORMAT " frames sent, %.3g MB; %s\n", app.frames, app.bytes / 1e6,
               app.last.empty() ? "waiting for the first frame" : app.last.c_str());
}

}  // namespace

int main(int argc, char **argv) {
  balance::SenderConfig config;
  gchar *transport = nullptr, *host = nullptr, *source = nullptr;
  gint port = config.port, rtcp_port = -1, pt = 96, rtx_pt = 97, min_interval_ms = 100, status_s = 5;
  gdouble bandwidth = config.session_bandwidth, loss = 0.0;
  gboolean no_rtx = FALSE, print_frames = FALSE;
  const GOptionEntry entries[] = {
      {"transport", 't', 0, G_OPTION_ARG_STRING, &transport, "udp (default) or tcp", "T"},
      {"host", 0, 0, G_OPTION_ARG_STRING, &host, "UDP: the client's host; TCP: the address to listen on", "HOST"},
      {"port", 'p', 0, G_OPTION_ARG_INT, &port, "UDP: RTP to PORT, RTCP to PORT+1; TCP: listen on PORT (default 5000)",
       "PORT"},
      {"rtcp-port", 0, 0, G_OPTION_ARG_INT, &rtcp_port, "UDP: receive the client's RTCP here (default PORT+5)", "PORT"},
      {"source", 's', 0, G_OPTION_ARG_STRING, &source,
       "gst-launch description up to the RTP payloader, with a balanceenc named enc", "DESC"},
      {"pt", 0, 0, G_OPTION_ARG_INT, &pt, "payload type, default 96", "PT"},
      {"rtx-pt", 0, 0, G_OPTION_ARG_INT, &rtx_pt, "retransmission payload type, default 97", "PT"},
      {"no-rtx", 0, 0, G_OPTION_ARG_NONE, &no_rtx, "UDP: no retransmission", nullptr},
      {"loss", 0, 0, G_OPTION_ARG_DOUBLE, &loss, "UDP: drop outgoing RTP packets with this probability (netsim)", "P"},
      {"bandwidth", 0, 0, G_OPTION_ARG_DOUBLE, &bandwidth, "UDP: session bandwidth for the RTCP interval, bit/s",
       "BPS"},
      {"rtcp-min-interval", 0, 0, G_OPTION_ARG_INT, &min_interval_ms, "UDP: minimum RTCP interval in ms, default 100",
       "MS"},
      {"print-frames", 0, 0, G_OPTION_ARG_NONE, &print_frames, "print every balanceenc-frame message on stdout",
       nullptr},
      {"status", 0, 0, G_OPTION_ARG_INT, &status_s, "seconds between status lines on stderr (0: none), default 5", "S"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  std::string option_error;
  if (!balance::parse_tool_options(argc, argv, "- balanced-sampling RTP server (UDP with TWCC and RTX, or TCP)",
                                   entries, nullptr, &option_error)) {
    std::fprintf(stderr, "rtp-server: %s\n", option_error.c_str());
    return 2;
  }
  const std::string t = transport ? transport : "udp";
  if ((t != "udp" && t != "tcp") || source == nullptr || port < 0 || port > 65530 || rtcp_port > 65535 || pt < 0 ||
      pt > 127 || rtx_pt < 0 || rtx_pt > 127 || pt == rtx_pt || min_interval_ms < 0 || bandwidth <= 0 || loss < 0 ||
      loss > 1 || status_s < 0) {
    std::fprintf(stderr, "rtp-server: bad or missing option (see --help; --source is required)\n");
    return 2;
  }
  if (!balance::find_project_plugin("rtp-server", "balanceenc")) return 1;
  config.tcp = t == "tcp";
  config.host = host ? host : (config.tcp ? "0.0.0.0" : "127.0.0.1");
  config.port = port;
  config.rtcp_port = rtcp_port;
  config.source = source;
  config.pt = static_cast<guint>(pt);
  config.rtx_pt = static_cast<guint>(rtx_pt);
  config.rtx = !no_rtx;
  config.loss = loss;
  config.session_bandwidth = bandwidth;
  config.rtcp_min_interval = static_cast<GstClockTime>(min_interval_ms) * GST_MSECOND;
  g_free(transport);
  g_free(host);
  g_free(source);

  App app;
  app.print_frames = print_frames;
  int status = 0;
  try {
    balance::SenderPipeline sender(config);
    bool ok = false;
    balance::RtxSendStats rtx;
    {
      balance::LiveRun run("rtp-server", sender.pipeline());
      run.on_element([&app](GstMessage *msg) {
        const GstStructure *s = gst_message_get_structure(msg);
        if (s && gst_structure_has_name(s, "balanceenc-frame")) on_frame(&app, s);
      });
      if (status_s > 0) run.every_seconds(static_cast<guint>(status_s), [&app] { print_status(app); });
      if (config.tcp)
        std::fprintf(stderr, "rtp-server: RTP over TCP, listening on %s:%d\n", config.host.c_str(), config.port);
      else
        std::fprintf(stderr, "rtp-server: RTP/UDP to %s:%d (RTCP to %d), client RTCP on %d, retransmission %s\n",
                     config.host.c_str(), config.port, config.port + 1,
                     config.rtcp_port >= 0 ? config.rtcp_port : config.port + 5, config.rtx ? "on" : "off");
      ok = run.run("the pipeline does not start (a port in use?)");
      rtx = sender.rtx_stats();
    }
    sender.stop();
    std::fprintf(stderr, "rtp-server: %" G_GUINT64_FORMAT " frames sent, %.3g MB", app.frames, app.bytes / 1e6);
    if (!config.tcp) std::fprintf(stderr, "; retransmission requests %u, packets resent %u", rtx.requests, rtx.packets);
    std::fprintf(stderr, "\n");
    status = ok ? 0 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "rtp-server: %s\n", e.what());
    status = 1;
  }
  gst_deinit();
  return status;
}
