// volray-server: many viewers, each with a view of their own, over RTSP
// (docs/usage.md, "Many viewers: volray-server").
//
//   volray-server [--port 8554] [--users FILE] [--cert PEM --key PEM] NAME=VOLUME... | DATASET...
//
// serves rtsp://HOST:PORT/NAME (rtsps:// with a certificate); every client
// gets its own volraysrc ! balanceenc ! rtpbalancepay, steered by its own
// SET_PARAMETER requests (volraynav protocol=rtsp).  Prints a status line every
// --status seconds.  Exit status: 0 after SIGINT/SIGTERM, 1 on an error, 2 on
// bad options.
#include <gst/gst.h>
#include <glib-unix.h>

#include <csignal>
#include <cstdio>
#include <string>

#include "tools/common/proc_status.h"
#include "tools/volray-server/volray_server.h"

namespace {

struct App {
  GMainLoop *loop = nullptr;
  balance::VolrayServer *server = nullptr;
};

gboolean print_status(gpointer data) {
  auto *app = static_cast<App *>(data);
  auto sessions = app->server->sessions();
  const auto c = app->server->counters();
  // The plugin's process-wide volume cache, through any session's volraysrc.
  guint64 live = 0, live_bytes = 0;
  if (!sessions.empty()) {
    GstStructure *st = nullptr;
    g_object_get(sessions[0].source, "volume-cache", &st, nullptr);
    if (st) {
      gst_structure_get_uint64(st, "live", &live);
      gst_structure_get_uint64(st, "live-bytes", &live_bytes);
      gst_structure_free(st);
    }
  }
  std::fprintf(stderr,
               "volray-server: %zu media, RSS %.1f MB, %llu volumes loaded (%.1f MB); requests applied %llu, "
               "refused %llu, foreign session %llu\n",
               sessions.size(), balance::proc_rss_kib() / 1024.0, static_cast<unsigned long long>(live),
               live_bytes / 1e6, static_cast<unsigned long long>(c.requests_applied),
               static_cast<unsigned long long>(c.requests_refused), static_cast<unsigned long long>(c.foreign_session));
  for (const auto &s : sessions)
    std::fprintf(stderr, "  /%s session %s: %llu frames, render %.1f s, bandwidth %.3g MB/s (%s)\n", s.mount.c_str(),
                 s.session_id.empty() ? "-" : s.session_id.c_str(), static_cast<unsigned long long>(s.frames),
                 s.render_time, s.bandwidth / 1e6, s.bandwidth_source.empty() ? "?" : s.bandwidth_source.c_str());
  balance::VolrayServer::release(sessions);
  return G_SOURCE_CONTINUE;
}

}  // namespace

int main(int argc, char **argv) {
  balance::ServerConfig config;
  gchar *address = nullptr, *users = nullptr, *cert = nullptr, *key = nullptr, *source_opts = nullptr,
        *encoder_opts = nullptr;
  gint port = config.port, width = config.width, height = config.height, fps = config.fps, latency = config.latency_ms,
       quality = config.quality, max_sessions = config.max_sessions, status_s = 10;
  gdouble bandwidth = config.bandwidth;
  gboolean no_twcc = FALSE;
  gchar **volumes = nullptr;
  const GOptionEntry entries[] = {
      {"address", 'a', 0, G_OPTION_ARG_STRING, &address, "address to listen on (default 0.0.0.0)", "ADDR"},
      {"port", 'p', 0, G_OPTION_ARG_INT, &port, "RTSP port (default 8554; 0: any, printed)", "PORT"},
      {"users", 'u', 0, G_OPTION_ARG_FILENAME, &users, "\"user:password\" lines: only they may connect", "FILE"},
      {"cert", 0, 0, G_OPTION_ARG_FILENAME, &cert, "TLS certificate (PEM): rtsps://", "FILE"},
      {"key", 0, 0, G_OPTION_ARG_FILENAME, &key, "its private key (PEM)", "FILE"},
      {"width", 0, 0, G_OPTION_ARG_INT, &width, "frame width (1024)", "W"},
      {"height", 0, 0, G_OPTION_ARG_INT, &height, "frame height (600)", "H"},
      {"fps", 0, 0, G_OPTION_ARG_INT, &fps, "frame rate (30)", "N"},
      {"latency", 0, 0, G_OPTION_ARG_INT, &latency, "balanceenc's target latency in ms (150)", "MS"},
      {"quality", 0, 0, G_OPTION_ARG_INT, &quality, "0: adaptive (default); 1..100 fixed", "Q"},
      {"bandwidth", 0, 0, G_OPTION_ARG_DOUBLE, &bandwidth, "start bandwidth estimate, bytes/s (2e6)", "BPS"},
      {"source-options", 0, 0, G_OPTION_ARG_STRING, &source_opts,
       "more volraysrc properties, e.g. \"transfer-function=bone shading=true\"", "PROPS"},
      {"encoder-options", 0, 0, G_OPTION_ARG_STRING, &encoder_opts,
       "more balanceenc properties, e.g. \"iteration-time=20 latency-feedback=false\"", "PROPS"},
      {"max-sessions", 0, 0, G_OPTION_ARG_INT, &max_sessions, "sessions at once (16); more get 503", "N"},
      {"no-twcc", 0, 0, G_OPTION_ARG_NONE, &no_twcc, "no transport-wide congestion control feedback", nullptr},
      {"status", 0, 0, G_OPTION_ARG_INT, &status_s, "seconds between status lines (10; 0: none)", "S"},
      {G_OPTION_REMAINING, 0, 0, G_OPTION_ARG_STRING_ARRAY, &volumes, nullptr, "NAME=FILE|NAME=dataset:SET|DATASET"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext *ctx = g_option_context_new("NAME=FILE... - an RTSP server with a view per client");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  g_option_context_add_group(ctx, gst_init_get_option_group());
  GError *err = nullptr;
  if (!g_option_context_parse(ctx, &argc, &argv, &err)) {
    std::fprintf(stderr, "volray-server: %s\n", err->message);
    g_error_free(err);
    g_option_context_free(ctx);
    return 2;
  }
  g_option_context_free(ctx);
  int status = 0;
  try {
    if (!volumes || !volumes[0])
      throw balance::ServerError("no volume to serve (e.g. head=/data/head.nii.gz or supernova)");
    for (gchar **v = volumes; *v; ++v) config.mounts.push_back(balance::parse_mount(*v));
    if (address) config.address = address;
    config.port = port;
    if (users) config.users_file = users;
    if (cert) config.cert_file = cert;
    if (key) config.key_file = key;
    if (source_opts) config.source_options = source_opts;
    if (encoder_opts) config.encoder_options = encoder_opts;
    config.width = width;
    config.height = height;
    config.fps = fps;
    config.latency_ms = latency;
    config.quality = quality;
    config.bandwidth = bandwidth;
    config.max_sessions = max_sessions;
    config.twcc = !no_twcc;
    if (quality < 0 || quality > 100 || bandwidth <= 0 || status_s < 0)
      throw balance::ServerError("bad --quality, --bandwidth or --status");
  } catch (const std::exception &e) {
    std::fprintf(stderr, "volray-server: %s\n", e.what());
    status = 2;
  }
  g_strfreev(volumes);
  for (gchar *s : {address, users, cert, key, source_opts}) g_free(s);
  if (status != 0) return status;

  try {
    balance::VolrayServer server(config);
    App app;
    app.server = &server;
    app.loop = g_main_loop_new(nullptr, FALSE);
    server.attach(nullptr);
    const char *scheme = server.tls() ? "rtsps" : "rtsp";
    for (const auto &m : config.mounts)
      std::fprintf(stderr, "volray-server: %s://%s:%d/%s  (%s%s)\n", scheme,
                   config.address == "0.0.0.0" ? "HOST" : config.address.c_str(), server.port(), m.name.c_str(),
                   m.location.empty() ? "dataset " : "", m.location.empty() ? m.dataset.c_str() : m.location.c_str());
    if (config.users_file.empty())
      std::fprintf(stderr, "volray-server: no --users: anyone who reaches the port may watch and steer\n");
    const guint sigint = g_unix_signal_add(
        SIGINT,
        [](gpointer l) -> gboolean {
          g_main_loop_quit(static_cast<GMainLoop *>(l));
          return G_SOURCE_CONTINUE;
        },
        app.loop);
    const guint sigterm = g_unix_signal_add(
        SIGTERM,
        [](gpointer l) -> gboolean {
          g_main_loop_quit(static_cast<GMainLoop *>(l));
          return G_SOURCE_CONTINUE;
        },
        app.loop);
    const guint timer = status_s > 0 ? g_timeout_add_seconds(static_cast<guint>(status_s), print_status, &app) : 0;
    g_main_loop_run(app.loop);
    std::fprintf(stderr, "volray-server: stopping\n");
    g_source_remove(sigint);
    g_source_remove(sigterm);
    if (timer) g_source_remove(timer);
    g_main_loop_unref(app.loop);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "volray-server: %s\n", e.what());
    status = 1;
  }
  gst_deinit();
  return status;
}
