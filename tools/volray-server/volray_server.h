// volray-server's core (docs/usage.md, "Many viewers: volray-server"): an RTSP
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
// "volray-request: <base64 of the 96-byte message>" (text/parameters) in the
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
// Plain C++ interface; the GObject subclasses of GstRTSPServer and
// GstRTSPClient it needs live in the .cpp.  Runs on a GMainContext the caller
// iterates (attach()).
#pragma once

#include <gst/gst.h>

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace balance {

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServerMount {
  std::string name;      // rtsp://HOST:PORT/NAME
  std::string location;  // a volume file for volraysrc, or empty
  std::string dataset;   // a built-in dataset when location is empty
};

struct ServerConfig {
  std::string address = "0.0.0.0";
  int port = 8554;  // 0: any free port (see VolrayServer::port())
  std::vector<ServerMount> mounts;
  int width = 1024, height = 600, fps = 30;
  int latency_ms = 150;             // balanceenc latency
  int quality = 0;                  // balanceenc quality (0: adaptive)
  double bandwidth = 2e6;           // balanceenc's start estimate, bytes/s
  int key_int_max = 30;             // a key frame at least this often (a joining client)
  int slice_size = 600;             // balanceenc slice-size
  std::string source_options;       // more volraysrc properties ("shading=true ...")
  std::string encoder_options;      // more balanceenc properties ("iteration-time=20 ...")
  std::string users_file;           // "user:password" lines; empty: no login
  std::string cert_file, key_file;  // PEM; both or none: TLS (rtsps)
  int max_sessions = 16;            // more get 503
  bool twcc = true;                 // transport-wide congestion control feedback
};

// "user:password" lines ('#' comments, blank lines); throws ServerError naming
// the line for anything else (no colon, empty name, duplicate user).
std::vector<std::pair<std::string, std::string>> parse_users(const std::string &text, const std::string &file);

// NAME=LOCATION (a file), NAME=dataset:SET, or a bare built-in dataset name
// (mounted under its own name).  Throws ServerError.
ServerMount parse_mount(const std::string &arg);

struct SessionInfo {
  std::string mount;
  std::string session_id;         // RTSP session id, empty before SETUP
  GstElement *source = nullptr;   // the session's volraysrc (a new reference)
  GstElement *encoder = nullptr;  // its balanceenc (a new reference)
  // From its balanceenc-frame messages (the media's bus):
  uint64_t frames = 0;           // frames sent (repeats included)
  double render_time = 0;        // seconds of rendering of those frames
  double bandwidth = 0;          // the controller's latest estimate, bytes/s
  std::string bandwidth_source;  // where it came from: twcc, qos, property
};

class VolrayServer {
 public:
  // Builds the server; throws ServerError (bad users file, certificate, ...).
  explicit VolrayServer(const ServerConfig &config);
  ~VolrayServer();
  VolrayServer(const VolrayServer &) = delete;
  VolrayServer &operator=(const VolrayServer &) = delete;

  // Starts listening on `context` (nullptr: the default one); throws
  // ServerError when the port cannot be bound.
  void attach(GMainContext *context = nullptr);
  int port() const;
  bool tls() const { return tls_; }
  const ServerConfig &config() const;

  // The sessions' media that exist now (unref the elements: release()).
  std::vector<SessionInfo> sessions() const;
  static void release(std::vector<SessionInfo> &sessions);

  struct Counters {
    uint64_t medias_made = 0, medias_gone = 0;
    uint64_t requests_applied = 0, requests_refused = 0;  // SET_PARAMETER volray-request
    uint64_t foreign_session = 0;                         // a session id of another connection
    uint64_t oversized = 0;                               // bodies over kMaxBody
  };
  Counters counters() const;

  static constexpr size_t kMaxBody = 1024;  // SET_PARAMETER body, bytes

  struct Impl;  // the GObject side (public for the .cpp's callbacks)

 private:
  bool tls_ = false;
  // Shared with the media callbacks: a media may go after the server.
  std::shared_ptr<Impl> impl_;
};

}  // namespace balance
