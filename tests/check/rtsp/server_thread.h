// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server for the server tests: a 96x64 marschner-lobb mount "lobb" with
// a users file (by default alice, bob, mallory) in a temporary directory, on a main loop
// of its own thread, RTSP (and with `http`, the web side) on free ports.
#pragma once

#include <gst/check/gstcheck.h>

#include <glib/gstdio.h>

#include <cstdlib>
#include <string>
#include <thread>

#include "tools/volray-server/volray_server.h"

struct ServerThreadOptions {
  bool login = true;  // the users file guards the mounts
  int quality = 90;
  bool tls = false;  // a self-signed certificate made with openssl (rtsps://, https://, wss://)
  bool http = false;
  const char *users = "# test users\nalice:wonderland\nbob:builder\nmallory:evil\n";  // the users file
};

class ServerThread {
 public:
  static constexpr int kWidth = 96, kHeight = 64;

  explicit ServerThread(const ServerThreadOptions &o = {}) {
    gchar *dir = g_dir_make_tmp("volray-server-XXXXXX", nullptr);
    dir_ = dir;
    g_free(dir);
    users_ = dir_ + "/users";
    fail_unless(g_file_set_contents(users_.c_str(), o.users, -1, nullptr));
    if (o.tls) {
      cert_ = dir_ + "/cert.pem";
      key_ = dir_ + "/key.pem";
      const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=localhost -keyout " + key_ +
                              " -out " + cert_ + " 2>/dev/null";
      fail_unless(std::system(cmd.c_str()) == 0, "openssl failed");
    }
    balance::ServerConfig c;
    c.address = "127.0.0.1";
    c.port = 0;
    if (o.http) c.http_port = 0;
    c.mounts.push_back(balance::parse_mount("lobb=dataset:marschner-lobb"));
    c.width = kWidth;
    c.height = kHeight;
    c.fps = 15;
    c.latency_ms = 400;
    c.quality = o.quality;
    c.source_options = "dataset-size=32";
    if (o.login) c.users_file = users_;
    c.cert_file = cert_;
    c.key_file = key_;
    server_ = new balance::VolrayServer(c);
    context_ = g_main_context_new();
    loop_ = g_main_loop_new(context_, FALSE);
    server_->attach(context_);
    // libsoup attaches a connection's sources to the thread-default context.
    thread_ = std::thread([this] {
      g_main_context_push_thread_default(context_);
      g_main_loop_run(loop_);
      g_main_context_pop_thread_default(context_);
    });
  }
  ~ServerThread() {
    g_main_loop_quit(loop_);
    thread_.join();
    delete server_;
    g_main_loop_unref(loop_);
    g_main_context_unref(context_);
    for (const std::string &f : {users_, cert_, key_})
      if (!f.empty()) g_unlink(f.c_str());
    g_rmdir(dir_.c_str());
  }
  ServerThread(const ServerThread &) = delete;
  ServerThread &operator=(const ServerThread &) = delete;

  balance::VolrayServer &server() { return *server_; }
  std::string rtsp_url(const char *mount = "lobb", const char *scheme = "rtsp") const {
    return std::string(scheme) + "://127.0.0.1:" + std::to_string(server_->port()) + "/" + mount;
  }
  std::string http_url(const std::string &path, const char *scheme = "http") const {
    return std::string(scheme) + "://127.0.0.1:" + std::to_string(server_->http_port()) + path;
  }
  size_t media_count() {
    auto s = server_->sessions();
    const size_t n = s.size();
    balance::VolrayServer::release(s);
    return n;
  }

 private:
  std::string dir_, users_, cert_, key_;
  balance::VolrayServer *server_ = nullptr;
  GMainContext *context_ = nullptr;
  GMainLoop *loop_ = nullptr;
  std::thread thread_;
};
