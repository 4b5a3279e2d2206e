// SPDX-License-Identifier: LGPL-2.1-or-later
// One browser session of volray-server (docs/design/web-viewer.md, "The
// WebSocket protocol"): a WebSocket at /ws/NAME and a pipeline of its own,
//
//   volraysrc name=src ! video/x-raw,format=RGBA,... ! balanceenc name=enc slice-size=0 ! appsink
//
// (media_factory.h's add_render_chain, the volume shared through volraysrc's
// process-wide cache as for the RTSP media).  Each encoded frame goes to the
// page as one binary message; each binary message from the page is a frame
// request handed to the session's own volraysrc (its `submit-request` action
// signal, as SET_PARAMETER does for RTSP); the text message
// {"type":"key-frame"} becomes a force-key-unit event upstream into
// balanceenc.  balanceenc's bandwidth estimate reads TCP_INFO of this
// connection's own socket (web_socket_tap.h); its latency loop reads the
// page's reports in the requests.  Once a second the page gets
// {"type":"stats","bandwidth_bps":N}.  Anything else from the page is dropped
// and counted (ServerCounters::web_dropped); the session goes on.
//
// Lives on the server's GMainContext: made, fed and destroyed there.  The
// appsink's frames come from the streaming thread and are handed over to the
// context; the session ends (and is destroyed by its owner) when the socket
// closes or the pipeline fails.
#pragma once

#include <libsoup/soup.h>
#include <gst/gst.h>

#include <functional>
#include <memory>
#include <string>

#include "tools/volray-server/media_factory.h"
#include "tools/volray-server/server_config.h"
#include "tools/volray-server/session_registry.h"

namespace balance {

// What a text message from the page asks for.
enum class PageText { kKeyFrame, kUnknown, kMalformed };
// A JSON object with a string "type" (docs/design/web-viewer.md); only the
// type is read.
PageText parse_page_text(const std::string &text);

class WebSession : public std::enable_shared_from_this<WebSession> {
 public:
  struct Setup {
    const ServerConfig *config;
    const ServerMount *mount;
    const ElementOptions *source_options, *encoder_options;
    std::shared_ptr<SessionRegistry> registry;
    GMainContext *context;
    std::string peer;  // "ADDRESS:PORT" of the page
  };
  // Takes a reference to `ws` and to `socket` (its TCP socket, nullptr when
  // unknown).  `on_end` is called once, on the context, when the session is
  // over (the owner then drops it).  start() builds and starts the pipeline.
  WebSession(const Setup &setup, SoupWebsocketConnection *ws, GSocket *socket, std::function<void()> on_end);
  ~WebSession();
  WebSession(const WebSession &) = delete;
  WebSession &operator=(const WebSession &) = delete;

  // False (and the socket closed) when the pipeline cannot be built.
  bool start();
  // On the context: an encoded frame to the page (the appsink's, handed over).
  void deliver(GBytes *frame);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace balance
