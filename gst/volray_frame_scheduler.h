// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's frame schedule: when a frame refines, waits or is shown again, and
// how its buffers are stamped.  GStreamer glue without rendering:
//
//  * steering (gst/steering.h): the steering query once per stream; while
//    steered, every iteration but a frame's last awaits the controller's plan
//    for the next one (at most plan-timeout, then volraysrc refines on its own);
//  * a finished frame that nothing new was asked for is shown again at the
//    frame rate (live), unless a request arrives during the wait;
//  * output buffers: PTS (live: the running time now; otherwise a virtual
//    timeline on which a frame lasts one frame duration and an iteration its
//    render time), duration, offsets, DISCONT on a frame's first iteration.
//
// Threads: the streaming thread drives it (create(), set_caps()).  Requests
// (properties, navigation, remote requests), plans (upstream events) and
// unlock() come from other threads; they find the scheduler under the element's
// lock and call the *_locked methods with it held.  The scheduler shares that
// lock so that a request bumps its serial and ends a repeat wait in one step.
#pragma once

#include <gst/base/gstbasesrc.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <algorithm>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

namespace balance {

// One volray-plan event (gst/steering.h).
struct SteeringPlan {
  guint64 request_id = 0;
  guint iteration = 0;
  bool done = false;
  std::vector<int> blocks;
  guint64 ray_budget = 0;
};

// Reads a volray-plan event; false when request-id, iteration or done is missing.
bool parse_plan_event(GstEvent *event, SteeringPlan &plan);

// Duration of one frame at the caps' frame rate; NONE for a variable rate (0/1).
GstClockTime frame_duration(const GstVideoInfo &info);

enum class WaitResult { kReached, kWoken, kFlushing };

class FrameScheduler {
 public:
  // `src`: the element (clock, pad, logs); `lock`: its lock (see above).
  FrameScheduler(GstBaseSrc *src, std::mutex &lock) : src_(src), lock_(lock) {}
  FrameScheduler(const FrameScheduler &) = delete;
  FrameScheduler &operator=(const FrameScheduler &) = delete;

  // ---- steering ----------------------------------------------------------
  // Asks downstream whether it steers, on the first call of a stream.
  void query_steering();
  bool steered() const { return steered_; }
  // The controller reads only the samples of blocks at levels 0..4 (gst/steering.h).
  bool samples_only() const { return samples_only_; }
  // If the last iteration awaits a plan, waits up to `timeout_ms` for it.
  // FALSE: flushing.  Otherwise `plan` holds the plan, or nothing when none was
  // awaited or none came in time.  A done plan finishes the frame.
  bool wait_for_plan(guint timeout_ms, std::optional<SteeringPlan> &plan);
  // Keeps `plan` when it answers the iteration awaited (older plans are stale).
  void store_plan_locked(SteeringPlan plan);

  // ---- the frame being refined or shown ----------------------------------
  // New caps: the next create() starts a new frame at the new frame rate.
  void caps_changed(const GstVideoInfo &info);
  // The renderer was resized: its frame is gone.
  void invalidate();
  bool frame_done() const { return frame_done_; }
  // The finished frame answers request serial `serial`: it can be shown again.
  bool shows(guint64 serial) const { return frame_valid_ && serial == frame_serial_; }
  // A new frame for the request of `serial` (its time and remote tag go into the meta).
  void begin_frame(guint64 serial, guint64 request_time, guint64 remote_tag);
  // The image holds a finished frame (none before the first, after a resize).
  bool valid() const { return frame_valid_; }
  // The finished frame answers the request of `serial` too (a request for the
  // view it shows, gst/volraysrc_view.h): its buffers carry that request's
  // time and remote tag from now on, under the same request-id, so that the
  // encoder codes them as repeats of the frame it sent, refined on.
  void answer_again(guint64 serial, guint64 request_time, guint64 remote_tag);
  // After an iteration's buffer: a final one finishes the frame, another awaits a plan.
  void iteration_done(bool final);
  guint64 frame_request() const { return frame_request_; }  // meta request-id
  guint iteration() const { return iteration_; }            // index of the next buffer
  guint64 request_time() const { return frame_request_time_; }
  guint64 remote_tag() const { return frame_remote_tag_; }

  // ---- showing a finished frame again -------------------------------------
  // Live with a frame rate: waits until the finished frame is due again.
  // kWoken: a request came meanwhile; otherwise returns kReached at once.
  // `requested` is asked under the lock just before the wait begins: true (a
  // request came after the caller last read the requests) returns kWoken at
  // once.  Without it, a request made between the caller's read and the wait
  // found no wait to end (wake_locked() ends only a wait in progress): it
  // waited a whole frame period and a repeat of the old frame went out first.
  WaitResult wait_for_repeat(const std::function<bool()> &requested);
  // The next buffer repeats the finished frame: it keeps the last iteration's index.
  void repeat() { iteration_ = std::max(iteration_, 1u) - 1; }
  // A new request: ends a repeat wait.
  void wake_locked();
  // The element's unlock() (true) and unlock_stop() (false).
  void set_flushing_locked(bool flushing);

  // ---- output buffers ----------------------------------------------------
  // The time the next buffer is for: the running time now (live) or the next PTS.
  GstClockTime next_output_time() const;
  // PTS, duration, offsets and DISCONT of the buffer of the current iteration
  // (`render_time`: what casting it took); counts the iteration.
  void stamp(GstBuffer *buf, bool final, GstClockTime render_time);

 private:
  GstClockTime running_time_now() const;  // NONE without a clock
  // Waits on the clock until running time `target`; a request ends it early
  // (kWoken), a flush too (kFlushing).
  WaitResult wait_until(GstClockTime target, const std::function<bool()> &requested);

  GstBaseSrc *src_;
  std::mutex &lock_;

  // Under lock_: the plan handshake and the waits other threads end.
  bool awaiting_plan_ = false;  // written by the streaming thread only
  bool plan_ready_ = false;
  SteeringPlan plan_;
  std::condition_variable plan_cond_;
  bool flushing_ = false;
  GstClockID clock_id_ = nullptr;  // the repeat wait in progress
  bool woken_ = false;             // a request unscheduled it

  // Streaming thread only.  store_plan_locked() reads frame_request_ and
  // iteration_ too, but only while a plan is awaited, when they do not change.
  bool steering_checked_ = false, steered_ = false, samples_only_ = false;
  GstClockTime frame_duration_ = GST_CLOCK_TIME_NONE;
  guint64 frame_request_ = 0;  // id of the frame being refined or shown
  guint64 frame_serial_ = 0;   // request serial the frame was built from
  bool frame_done_ = true;
  bool frame_valid_ = false;        // the image holds a finished frame of frame_request_
  guint iteration_ = 0;             // iterations pushed for frame_request_
  guint64 frame_request_time_ = 0;  // time of the frame's newest request (ns, monotonic)
  guint64 frame_remote_tag_ = 0;    // the remote request the frame answers
  guint64 buffers_out_ = 0;
  GstClockTime next_pts_ = 0;
};

}  // namespace balance
