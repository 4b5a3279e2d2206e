// SPDX-License-Identifier: LGPL-2.1-or-later
// volraynav's sender thread: sends the newest state as a frame request
// whenever it changed, never blocking the window's thread.  A request that
// fails is sent again (the newest state then) half a second later.
//
// Over RTSP the sender also keeps rtspsrc out of two hangs: no request goes out
// before buffers flow (rtspsrc's command loop can lose a PLAY when a
// SET_PARAMETER is queued during its PLAY exchange: the stream never starts and
// its NULL state change hangs), and none while not PLAYING, leaving PLAYING
// waiting for the one in flight (rtspsrc loses its CMD_WAIT when a
// SET_PARAMETER is still queued as it leaves PLAYING: gst_rtspsrc_loop_send_cmd
// keeps the pending parameter command, yet flushes the loop and waits on the
// stream lock for a pause that never comes).  volraynav leaves PLAYING before
// the rtspsrc upstream of it.
//
// The sender shares the element's lock; methods named *_locked expect it held.
#pragma once

#include <gst/gst.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "control/frame_request.h"
#include "gst/volraynav_transport.h"

namespace balance {

// What the sender asks the element for; called with the lock held.
class RequestSource {
 public:
  virtual ~RequestSource() = default;
  virtual RequestRoute route() = 0;
  // The request for the current state (it takes the next sequence number).
  virtual FrameRequest next_request() = 0;
  // `request` goes out now (monotonic us): the latency counts from here.
  virtual void sending(const FrameRequest &request, gint64 sent_us) = 0;
};

struct RequestSenderStats {
  guint64 sent = 0, send_errors = 0, connects = 0;
};

class RequestSender {
 public:
  // Over RTSP the first request waits this long after the first buffer: rtspsrc
  // may still be finishing its PLAY exchange when data already flows.
  static constexpr gint64 kRtspSettleUs = 300 * 1000;
  static constexpr gint64 kRetryUs = G_USEC_PER_SEC / 2;

  // `owner`: the element (log messages, the RTSP source search).
  RequestSender(GstElement *owner, std::mutex &lock, RequestSource &source)
      : owner_(owner), lock_(lock), source_(source) {}
  ~RequestSender() { stop(); }
  RequestSender(const RequestSender &) = delete;
  RequestSender &operator=(const RequestSender &) = delete;

  // Lock not held.  `send_now`: send the current state once it can go.
  void start(bool send_now);
  void stop();  // joins the thread; idempotent

  void request_locked();  // the state changed: send the newest
  bool running_locked() const { return running_; }
  // PLAYING and back (the RTSP gates above); leaving waits for the request in flight.
  void set_playing_locked(bool playing, std::unique_lock<std::mutex> &guard);
  void buffer_passed();  // any thread, no lock
  const RequestSenderStats &stats_locked() const { return stats_; }

 private:
  void loop();
  bool may_send_rtsp_locked(std::unique_lock<std::mutex> &guard);

  GstElement *owner_;
  std::mutex &lock_;
  RequestSource &source_;
  bool running_ = false;
  std::atomic<bool> running_flag_{false};  // `running_` for waits outside the lock
  bool dirty_ = false;                     // the state changed since the last request was sent
  bool playing_ = false;
  bool in_flight_ = false;  // a SET_PARAMETER sent and not yet answered (or timed out)
  std::atomic<bool> flowing_{false};
  std::atomic<gint64> flowing_since_{0};  // monotonic us of the first buffer
  std::condition_variable wake_, idle_;
  std::thread thread_;
  RequestSenderStats stats_;
};

}  // namespace balance
