// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's frame schedule (see volray_frame_scheduler.h).
#include "gst/volray_frame_scheduler.h"

#include <chrono>
#include <utility>

#include "gst/steering.h"

// volraysrc's category: these are its messages.
GST_DEBUG_CATEGORY_EXTERN(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

namespace balance {

bool parse_plan_event(GstEvent *event, SteeringPlan &plan) {
  const GstStructure *st = gst_event_get_structure(event);
  gboolean done = FALSE;
  if (!st || !gst_structure_get_uint64(st, "request-id", &plan.request_id) ||
      !gst_structure_get_uint(st, "iteration", &plan.iteration) || !gst_structure_get_boolean(st, "done", &done))
    return false;
  plan.done = done;
  gst_structure_get_uint64(st, "ray-budget", &plan.ray_budget);
  GBytes *bytes = nullptr;
  if (gst_structure_get(st, "blocks", G_TYPE_BYTES, &bytes, nullptr) && bytes) {
    gsize size = 0;
    const auto *data = static_cast<const guint8 *>(g_bytes_get_data(bytes, &size));
    for (gsize i = 0; i + 4 <= size; i += 4) plan.blocks.push_back(static_cast<int>(GST_READ_UINT32_LE(data + i)));
    g_bytes_unref(bytes);
  }
  return true;
}

GstClockTime frame_duration(const GstVideoInfo &info) {
  return info.fps_n > 0 ? gst_util_uint64_scale(GST_SECOND, info.fps_d, info.fps_n) : GST_CLOCK_TIME_NONE;
}

// ---- steering ----------------------------------------------------------------

void FrameScheduler::query_steering() {
  if (steering_checked_) return;
  steering_checked_ = true;
  GstQuery *q = volray_steering_query_new();
  steered_ = gst_pad_peer_query(GST_BASE_SRC_PAD(src_), q) && volray_steering_query_parse(q);
  samples_only_ = steered_ && volray_steering_query_samples_only(q);
  gst_query_unref(q);
  GST_INFO_OBJECT(src_, "downstream %s refinement%s", steered_ ? "steers" : "does not steer",
                  samples_only_ ? " and reads only the samples of sparse blocks" : "");
}

bool FrameScheduler::wait_for_plan(guint timeout_ms, std::optional<SteeringPlan> &plan) {
  plan.reset();
  if (!awaiting_plan_) return true;  // only this thread sets it: no lock needed to read it
  std::unique_lock<std::mutex> guard(lock_);
  plan_cond_.wait_for(guard, std::chrono::milliseconds(timeout_ms), [this] { return plan_ready_ || flushing_; });
  if (flushing_) return false;
  awaiting_plan_ = false;
  if (plan_ready_) plan = std::move(plan_);
  plan_ready_ = false;
  if (!plan) GST_INFO_OBJECT(src_, "no plan within %u ms: refining on our own", timeout_ms);
  if (plan && plan->done) {
    frame_done_ = true;  // the controller sent the last iteration
    frame_valid_ = true;
  }
  return true;
}

void FrameScheduler::store_plan_locked(SteeringPlan plan) {
  if (!awaiting_plan_ || plan.request_id != frame_request_ || plan.iteration + 1 != iteration_) {
    GST_DEBUG_OBJECT(src_, "ignoring stale plan for request %" G_GUINT64_FORMAT " iteration %u", plan.request_id,
                     plan.iteration);
    return;
  }
  plan_ = std::move(plan);
  plan_ready_ = true;
  plan_cond_.notify_all();
}

// ---- the frame ---------------------------------------------------------------

void FrameScheduler::caps_changed(const GstVideoInfo &info) {
  frame_duration_ = frame_duration(info);
  invalidate();
}

void FrameScheduler::invalidate() {
  frame_done_ = true;
  frame_valid_ = false;
}

void FrameScheduler::begin_frame(guint64 serial, guint64 request_time, guint64 remote_tag) {
  frame_request_++;
  frame_serial_ = serial;
  frame_request_time_ = request_time;
  frame_remote_tag_ = remote_tag;
  iteration_ = 0;
  frame_done_ = false;
  frame_valid_ = false;
}

void FrameScheduler::answer_again(guint64 serial, guint64 request_time, guint64 remote_tag) {
  frame_serial_ = serial;
  frame_request_time_ = request_time;
  frame_remote_tag_ = remote_tag;
}

void FrameScheduler::iteration_done(bool final) {
  if (final) {
    frame_done_ = true;
    frame_valid_ = true;
    return;
  }
  std::lock_guard<std::mutex> guard(lock_);
  awaiting_plan_ = true;
  plan_ready_ = false;
}

// ---- showing a finished frame again ------------------------------------------

WaitResult FrameScheduler::wait_for_repeat(const std::function<bool()> &requested) {
  if (!gst_base_src_is_live(src_) || !GST_CLOCK_TIME_IS_VALID(frame_duration_)) return WaitResult::kReached;
  return wait_until(next_pts_ + frame_duration_ - 1, requested);
}

void FrameScheduler::wake_locked() {
  if (!clock_id_) return;
  woken_ = true;
  gst_clock_id_unschedule(clock_id_);
}

void FrameScheduler::set_flushing_locked(bool flushing) {
  flushing_ = flushing;
  if (!flushing) return;
  plan_cond_.notify_all();
  if (clock_id_) gst_clock_id_unschedule(clock_id_);
}

GstClockTime FrameScheduler::running_time_now() const {
  GstClock *clock = gst_element_get_clock(GST_ELEMENT(src_));
  if (!clock) return GST_CLOCK_TIME_NONE;
  const GstClockTime now = gst_clock_get_time(clock);
  gst_object_unref(clock);
  const GstClockTime base = gst_element_get_base_time(GST_ELEMENT(src_));
  return now > base ? now - base : 0;
}

WaitResult FrameScheduler::wait_until(GstClockTime target, const std::function<bool()> &requested) {
  GstClock *clock = gst_element_get_clock(GST_ELEMENT(src_));
  if (!clock) return WaitResult::kReached;
  GstClockID id = gst_clock_new_single_shot_id(clock, gst_element_get_base_time(GST_ELEMENT(src_)) + target);
  gst_object_unref(clock);
  {
    std::lock_guard<std::mutex> guard(lock_);
    if (flushing_) {
      gst_clock_id_unref(id);
      return WaitResult::kFlushing;
    }
    // Under the lock a request bumps its serial under: one that came before
    // this point is seen here, one after it finds clock_id_ and ends the wait.
    if (requested && requested()) {
      gst_clock_id_unref(id);
      return WaitResult::kWoken;
    }
    clock_id_ = id;
    woken_ = false;
  }
  const GstClockReturn ret = gst_clock_id_wait(id, nullptr);
  WaitResult result = WaitResult::kReached;
  {
    std::lock_guard<std::mutex> guard(lock_);
    clock_id_ = nullptr;
    if (ret == GST_CLOCK_UNSCHEDULED) result = flushing_ || !woken_ ? WaitResult::kFlushing : WaitResult::kWoken;
  }
  gst_clock_id_unref(id);
  return result;
}

// ---- output buffers ----------------------------------------------------------

GstClockTime FrameScheduler::next_output_time() const {
  return gst_base_src_is_live(src_) ? running_time_now() : next_pts_;
}

void FrameScheduler::stamp(GstBuffer *buf, bool final, GstClockTime render_time) {
  const GstClockTime dur = frame_duration_;
  if (gst_base_src_is_live(src_)) {
    // Strictly increasing, even for two buffers within one clock tick.
    const GstClockTime now = running_time_now();
    GST_BUFFER_PTS(buf) = GST_CLOCK_TIME_IS_VALID(now) ? std::max(now, next_pts_) : next_pts_;
    next_pts_ = GST_BUFFER_PTS(buf) + 1;
  } else {
    GST_BUFFER_PTS(buf) = next_pts_;
    const GstClockTime step =
        final ? (GST_CLOCK_TIME_IS_VALID(dur) ? dur : GST_MSECOND) : std::max<GstClockTime>(render_time, GST_USECOND);
    next_pts_ += step;
  }
  GST_BUFFER_DURATION(buf) = final ? dur : GST_CLOCK_TIME_NONE;
  GST_BUFFER_OFFSET(buf) = buffers_out_;
  GST_BUFFER_OFFSET_END(buf) = ++buffers_out_;
  if (iteration_ == 0) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
  iteration_++;
}

}  // namespace balance
