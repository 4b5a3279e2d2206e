// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's browser side (docs/design/servers.md, "The browser
// viewer"): an HTTP server (libsoup 3; HTTPS with the configuration's
// certificate) beside the RTSP one, on its own port (--http):
//
//   /             the served volumes, a list of links (HTML)
//   /view/NAME    the viewer page (web/index.html)
//   /web/FILE     the page's files and balance_decoder.wasm
//   /ws/NAME      a WebSocket: a session of its own (web_session.h)
//
// With a users file every path asks for HTTP Basic or Digest from it (401
// without valid credentials: no page, no socket, no frame, no steering).
// The page's files come from the source tree (the wasm from the build tree)
// when volray-server runs from the build tree, from the installed data
// directory otherwise, as balanceenc finds its error model.
#pragma once

#include <gst/gst.h>

#include <memory>
#include <string>

#include "tools/volray-server/server_config.h"
#include "tools/volray-server/session_registry.h"

namespace balance {

class WebServer {
 public:
  // Throws ServerError (users file, certificate, element options).
  WebServer(const ServerConfig &config, std::shared_ptr<SessionRegistry> registry);
  ~WebServer();
  WebServer(const WebServer &) = delete;
  WebServer &operator=(const WebServer &) = delete;

  // Listens on config.address:config.http_port with `context` (not nullptr),
  // which must be the thread-default context of the thread that iterates it
  // (libsoup attaches each connection's sources to that one); throws
  // ServerError when the port cannot be bound.
  void listen(GMainContext *context);
  int port() const;
  bool tls() const;

  // The folder the page's files are served from, and the wasm module's.
  static std::string page_dir();
  static std::string wasm_path();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace balance
