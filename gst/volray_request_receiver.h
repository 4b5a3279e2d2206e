// SPDX-License-Identifier: LGPL-2.1-or-later
// The server side of the frame request back channel (control/frame_request.h):
// listens on UDP or TCP with GSocket in its own thread, decodes and validates
// each message, drops replayed or reordered ones (per-client sequence numbers)
// and hands the rest to a callback.  Bad input is counted and logged with
// GST_WARNING; it never stops the receiver.
//
// UDP: one message per datagram; a datagram of any other size is rejected.
// TCP: messages back to back on the stream; up to kMaxTcpClients connections at
// once.  A stream whose 8-byte prefix is wrong has lost its framing and is
// closed; the client may connect again.
#pragma once

#include <gst/gst.h>
#include <gio/gio.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "control/frame_request.h"

namespace balance {

enum class RequestProtocol { Udp, Tcp };

struct RequestReceiverStats {
  guint64 accepted = 0;
  guint64 malformed = 0;    // wrong size, magic, version, range, name, flags
  guint64 replayed = 0;     // sequence number not newer than the client's last
  guint64 rejected = 0;     // valid, but refused by the callback (e.g. unknown preset)
  guint64 connections = 0;  // TCP connections accepted so far
  guint connected = 0;      // TCP connections open now
};

class RequestReceiver {
 public:
  static constexpr int kMaxTcpClients = 16;
  // Returns FALSE to refuse a valid request (it is then counted as rejected).
  using Callback = std::function<bool(const FrameRequest &)>;

  // `owner` only names the source of log messages (may be null).
  RequestReceiver(GObject *owner, Callback callback);
  ~RequestReceiver();
  RequestReceiver(const RequestReceiver &) = delete;
  RequestReceiver &operator=(const RequestReceiver &) = delete;

  // Binds address:port and starts the thread; throws std::runtime_error with
  // the socket error.  Port 0 binds an ephemeral port (see port()).
  void start(const std::string &address, guint16 port, RequestProtocol protocol);
  void stop();  // idempotent; joins the thread

  // One whole message from a channel of the caller's (volraysrc's
  // submit-request action: the RTSP server's SET_PARAMETER): validated,
  // filtered and counted like one from the socket.  Works without start();
  // thread safe.  TRUE when the request was applied.
  bool submit(const guint8 *data, gsize size, const char *peer);

  guint16 port() const { return bound_port_; }
  RequestReceiverStats stats() const;

 private:
  void run();
  void run_udp();
  void run_tcp();
  // Decodes one whole message and delivers it; counts the outcome.
  bool handle_message(const guint8 *data, gsize size, const char *peer);
  void count(guint64 RequestReceiverStats::*field, guint delta = 1);

  GObject *owner_;
  Callback callback_;
  RequestProtocol protocol_ = RequestProtocol::Udp;
  GSocket *socket_ = nullptr;
  GCancellable *cancel_ = nullptr;
  std::thread thread_;
  guint16 bound_port_ = 0;
  std::mutex filter_lock_;  // the thread and submit() decide one message at a time
  SequenceFilter filter_;
  mutable std::mutex stats_lock_;
  RequestReceiverStats stats_;
};

}  // namespace balance
