// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraynav_sender.h"

#include <array>
#include <chrono>

#include "gst/volraynav_rtsp.h"
#include "gst/volraynav_socket.h"

GST_DEBUG_CATEGORY_EXTERN(gst_volray_nav_debug);
#define GST_CAT_DEFAULT gst_volray_nav_debug

namespace balance {

void RequestSender::start(bool send_now) {
  std::lock_guard<std::mutex> guard(lock_);
  dirty_ = send_now;
  stats_ = RequestSenderStats();
  running_ = true;
  running_flag_ = true;
  playing_ = in_flight_ = false;
  flowing_ = false;
  thread_ = std::thread(&RequestSender::loop, this);
}

void RequestSender::stop() {
  {
    std::lock_guard<std::mutex> guard(lock_);
    running_ = false;
    running_flag_ = false;
    wake_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void RequestSender::request_locked() {
  dirty_ = true;
  wake_.notify_all();
}

void RequestSender::set_playing_locked(bool playing, std::unique_lock<std::mutex> &guard) {
  playing_ = playing;
  if (playing)
    wake_.notify_all();
  else
    idle_.wait(guard, [this] { return !in_flight_; });
}

void RequestSender::buffer_passed() {
  if (flowing_.load()) return;
  flowing_since_ = g_get_monotonic_time();
  flowing_ = true;
}

// Over RTSP: PLAYING, and buffers flowing for kRtspSettleUs.  Otherwise waits
// a little (the state stays dirty) and says no.
bool RequestSender::may_send_rtsp_locked(std::unique_lock<std::mutex> &guard) {
  if (!playing_) {
    wake_.wait(guard);  // sent once PLAYING again
    return false;
  }
  if (!flowing_.load() || g_get_monotonic_time() - flowing_since_.load() < kRtspSettleUs) {
    wake_.wait_for(guard, std::chrono::milliseconds(50));  // sent once frames come
    return false;
  }
  return true;
}

void RequestSender::loop() {
  SocketTransport socket;
  RtspTransport rtsp(owner_, running_flag_);
  gint64 retry_after = 0;
  std::unique_lock<std::mutex> guard(lock_);
  while (running_) {
    const gint64 now = g_get_monotonic_time();
    if (!dirty_ || now < retry_after) {
      if (dirty_)
        wake_.wait_for(guard, std::chrono::microseconds(retry_after - now));
      else
        wake_.wait(guard);
      continue;
    }
    const RequestRoute route = source_.route();
    const bool over_rtsp = route.protocol == NavProtocol::Rtsp;
    if (over_rtsp && !may_send_rtsp_locked(guard)) continue;
    dirty_ = false;
    if (route.port == 0 && !over_rtsp) continue;
    FrameRequest r;
    std::array<uint8_t, kFrameRequestSize> bytes;
    try {
      r = source_.next_request();
      bytes = encode_frame_request(r);
    } catch (const RequestError &e) {
      // Only a bad transfer-function property can get here; tell and keep going.
      GST_WARNING_OBJECT(owner_, "not sending: %s", e.what());
      continue;
    }
    source_.sending(r, g_get_monotonic_time());
    in_flight_ = over_rtsp;
    guard.unlock();
    std::string error;
    bool connected_now = false;
    RequestTransport &transport = over_rtsp ? static_cast<RequestTransport &>(rtsp) : socket;
    const bool ok = transport.send(route, bytes.data(), bytes.size(), error, connected_now);
    guard.lock();
    in_flight_ = false;
    idle_.notify_all();
    if (connected_now) stats_.connects++;
    if (ok) {
      stats_.sent++;
      GST_LOG_OBJECT(owner_, "sent request %u", r.sequence);
    } else {
      stats_.send_errors++;
      dirty_ = true;  // send the newest state again once the server is back
      retry_after = g_get_monotonic_time() + kRetryUs;
      GST_WARNING_OBJECT(owner_, "sending frame request %u: %s", r.sequence, error.c_str());
    }
  }
}

}  // namespace balance
