// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server: many viewers, each with a view of their own, over RTSP
// (docs/user/remote-sessions.md, "Many viewers: volray-server").
//
//   volray-server [--port 8554] [--http 8080] [--users FILE] [--cert PEM --key PEM] NAME=VOLUME... | DATASET...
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

#include "tools/common/plugin_find.h"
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
  std::fprintf(
      stderr,
      "volray-server: %zu media, RSS %.1f MB, %llu volumes loaded (%.1f MB); requests applied %llu, "
      "refused %llu, foreign session %llu; web sessions %llu, logins refused %llu, page messages dropped %llu\n",
      sessions.size(), balance::proc_rss_kib() / 1024.0, static_cast<unsigned long long>(live), live_bytes / 1e6,
      static_cast<unsigned long long>(c.requests_applied), static_cast<unsigned long long>(c.requests_refused),
      static_cast<unsigned long long>(c.foreign_session), static_cast<unsigned long long>(c.web_sessions),
      static_cast<unsigned long long>(c.web_refused), static_cast<unsigned long long>(c.web_dropped));
  for (const auto &s : sessions)
    std::fprintf(stderr, "  /%s %s %s: %llu frames, render %.1f s, bandwidth %.3g MB/s (%s)\n", s.mount.c_str(),
                 s.peer.empty() ? "session" : "web",
                 !s.peer.empty()        ? s.peer.c_str()
                 : s.session_id.empty() ? "-"
                                        : s.session_id.c_str(),
                 static_cast<unsigned long long>(s.frames), s.render_time, s.bandwidth / 1e6,
                 s.bandwidth_source.empty() ? "?" : s.bandwidth_source.c_str());
  balance::VolrayServer::release(sessions);
  return G_SOURCE_CONTINUE;
}

}  // namespace

int main(int argc, char **argv) {
  balance::CommandLine cl;
  try {
    cl = balance::parse_command_line(argc, argv);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "volray-server: %s\n", e.what());
    return 2;
  }
  if (!balance::find_project_plugin("volray-server")) return 1;
  const balance::ServerConfig &config = cl.config;
  const int status_s = cl.status_s;
  int status = 0;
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
    if (server.http_port() >= 0)
      for (const auto &m : config.mounts)
        std::fprintf(stderr, "volray-server: %s://%s:%d/view/%s  (the browser viewer)\n",
                     server.tls() ? "https" : "http", config.address == "0.0.0.0" ? "HOST" : config.address.c_str(),
                     server.http_port(), m.name.c_str());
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
