// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's core (docs/user/remote-sessions.md, "Many viewers: volray-server"): an RTSP
// server on gst-rtsp-server that gives every client a session of its own,
//
//   volraysrc name=src ! video/x-raw,... ! balanceenc name=enc ! rtpbalancepay name=pay0
//
// one media per client (gst_rtsp_media_factory_set_shared(FALSE)), so each
// has its own camera, controller and bandwidth estimate (rtpbin's RTCP and
// TWCC of that session).  The volume is loaded once per process and shared by
// the sessions showing it (render/volume_cache.h).
//
// The frame-request back channel is RTSP itself: a SET_PARAMETER
// "volray-request: <base64 of the 120-byte message>" (text/parameters) in the
// session (volraynav protocol=rtsp sends it through rtspsrc).  The server hands
// it to that session's volraysrc only (submit-request), and only when the
// SET_PARAMETER comes on the RTSP connection that set the session up: a
// session id seen by someone else moves nothing (454).  volraysrc checks and
// counts it like a request on its request-port (malformed, replayed; its
// request-stats).
//
// Access control: users from a file (basic and digest), TLS (rtsps://) with
// a certificate; without credentials a client gets 401.
//
// With --http (and libsoup 3) a browser viewer beside it on a port of its
// own (web_server.h): the viewer page and a WebSocket session per page
// (web_session.h), with the same users, certificate and registry.
//
// Plain C++ interface over its parts: server_config.h (what to serve, to
// whom), media_factory.h (a media per client, built element by element),
// rtsp_client.h (a connection, its sessions, SET_PARAMETER),
// set_parameter_body.h (what a SET_PARAMETER body asks for) and
// session_registry.h (the media while they live, the counters).  Runs on a
// GMainContext the caller iterates (attach()).
#pragma once

#include <gst/gst.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tools/volray-server/server_config.h"
#include "tools/volray-server/session_registry.h"
#include "tools/volray-server/set_parameter_body.h"

namespace balance {

// A media's figures (session_registry.h: its mount, its volraysrc and
// balanceenc as new references, what its balanceenc-frame messages said) and
// the RTSP session showing it.
struct SessionInfo : MediaFigures {
  std::string session_id;  // RTSP session id, empty before SETUP
};

class VolrayServer {
 public:
  // Builds the server; throws ServerError (bad configuration, users file,
  // certificate, element options, ...).
  explicit VolrayServer(const ServerConfig &config);
  ~VolrayServer();
  VolrayServer(const VolrayServer &) = delete;
  VolrayServer &operator=(const VolrayServer &) = delete;

  // Starts listening on `context` (nullptr: the default one; with --http,
  // it must be the thread-default context of the thread iterating it); throws
  // ServerError when the port cannot be bound.
  void attach(GMainContext *context = nullptr);
  int port() const;
  // The browser viewer's port (--http; web_server.h), -1 without one.
  int http_port() const;
  bool tls() const { return tls_; }
  const ServerConfig &config() const;

  // The sessions' media that exist now (unref the elements: release()).
  std::vector<SessionInfo> sessions() const;
  static void release(std::vector<SessionInfo> &sessions);

  using Counters = ServerCounters;
  Counters counters() const;

  static constexpr size_t kMaxBody = kMaxSetParameterBody;  // SET_PARAMETER body, bytes

 private:
  struct Impl;  // the GObject side
  bool tls_ = false;
  std::unique_ptr<Impl> impl_;
};

}  // namespace balance
