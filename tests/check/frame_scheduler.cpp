// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's repeat wait (gst/volray_frame_scheduler.h) on a test clock, which
// never advances by itself: a wait nothing ends never returns.  A request seen
// before the wait begins ends it at once (the predicate; without it a request
// made between volraysrc's read of the requests and the wait's start found no
// wait to end and waited a whole frame period), one made during the wait ends
// it (wake_locked), and without either the wait lasts until the frame is due
// again.  The scheduler runs on a live fakesrc: it needs a GstBaseSrc, a clock
// and a frame rate only.
#include <gst/check/gstcheck.h>
#include <gst/check/gsttestclock.h>

#include <chrono>
#include <future>
#include <mutex>

#include "gst/volray_frame_scheduler.h"

// The scheduler logs into volraysrc's category, which the element defines.
GST_DEBUG_CATEGORY(gst_volray_src_debug);

using balance::FrameScheduler;
using balance::WaitResult;

namespace {

GstElement *live_fakesrc() {
  GstElement *src = gst_element_factory_make("fakesrc", nullptr);
  fail_unless(src != nullptr);
  g_object_set(src, "is-live", TRUE, nullptr);
  return src;
}

// A scheduler on a live fakesrc with a test clock at 0, at 10 frames per
// second: the first repeat is due at 100 ms.
struct LiveSource {
  GstElement *src = live_fakesrc();
  GstClock *clock = gst_test_clock_new();
  std::mutex lock;
  FrameScheduler sched{GST_BASE_SRC(src), lock};
  LiveSource() {
    gst_element_set_clock(src, clock);
    gst_element_set_base_time(src, 0);
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGBA, 8, 8);
    info.fps_n = 10;
    info.fps_d = 1;
    sched.caps_changed(info);
  }
  ~LiveSource() {
    gst_object_unref(clock);
    gst_object_unref(src);
  }
  // Ends any wait still in progress (a failed check must not leave a thread behind).
  void release() {
    gst_test_clock_set_time(GST_TEST_CLOCK(clock), 3600 * GST_SECOND);
    if (GstClockID id = gst_test_clock_process_next_clock_id(GST_TEST_CLOCK(clock))) gst_clock_id_unref(id);
  }
};

// The wait's result if it comes within 5 s; otherwise releases it and fails.
WaitResult result_of(LiveSource &live, std::future<WaitResult> &f, const char *what) {
  if (f.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    live.release();
    f.wait();
    fail("%s: the wait did not end", what);
  }
  return f.get();
}

}  // namespace

GST_START_TEST(test_request_before_the_wait_ends_it_at_once) {
  LiveSource live;
  FrameScheduler &s = live.sched;
  bool requested = false;
  auto f = std::async(std::launch::async, [&] {
    return s.wait_for_repeat([&] {
      requested = true;  // asked, under the lock
      return true;
    });
  });
  fail_unless(result_of(live, f, "request before the wait") == WaitResult::kWoken);
  fail_unless(requested);
}
GST_END_TEST;

GST_START_TEST(test_request_during_the_wait_ends_it) {
  LiveSource live;
  FrameScheduler &s = live.sched;
  auto f = std::async(std::launch::async, [&] { return s.wait_for_repeat([] { return false; }); });
  GstClockID pending = nullptr;
  gst_test_clock_wait_for_next_pending_id(GST_TEST_CLOCK(live.clock), &pending);  // the wait began
  fail_unless_equals_uint64(gst_clock_id_get_time(pending), 100 * GST_MSECOND - 1);
  gst_clock_id_unref(pending);
  {
    std::lock_guard<std::mutex> g(live.lock);
    s.wake_locked();
  }
  fail_unless(result_of(live, f, "request during the wait") == WaitResult::kWoken);
}
GST_END_TEST;

GST_START_TEST(test_without_a_request_the_frame_is_due_again) {
  LiveSource live;
  FrameScheduler &s = live.sched;
  auto f = std::async(std::launch::async, [&] { return s.wait_for_repeat([] { return false; }); });
  // Advance to the wait's time and release it.
  fail_unless(gst_test_clock_crank(GST_TEST_CLOCK(live.clock)));
  fail_unless_equals_uint64(gst_clock_get_time(live.clock), 100 * GST_MSECOND - 1);
  fail_unless(result_of(live, f, "frame period") == WaitResult::kReached);
}
GST_END_TEST;

static Suite *frame_scheduler_suite() {
  GST_DEBUG_CATEGORY_INIT(gst_volray_src_debug, "volraysrc", 0, "volraysrc's frame schedule");
  Suite *s = suite_create("frame_scheduler");
  TCase *tc = tcase_create("general");
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_request_before_the_wait_ends_it_at_once);
  tcase_add_test(tc, test_request_during_the_wait_ends_it);
  tcase_add_test(tc, test_without_a_request_the_frame_is_due_again);
  return s;
}

GST_CHECK_MAIN(frame_scheduler);
