// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceshaper: buffers leave no earlier than the link model says, in order, none
// dropped; events keep their place; rate changes live; teardown with a full queue.
// Only lower bounds on time are asserted (sleeping is never shorter than asked),
// plus a generous upper bound against hangs.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <chrono>

using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

static GstBuffer *numbered_buffer(gsize size, guint8 tag) {
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, size, nullptr);
  gst_buffer_memset(buf, 0, tag, size);
  return buf;
}

static guint8 first_byte(GstBuffer *buf) {
  guint8 b = 0;
  gst_buffer_extract(buf, 0, &b, 1);
  return b;
}

GST_START_TEST(test_rate_spaces_buffers) {
  GstHarness *h = gst_harness_new("balanceshaper");
  g_object_set(h->element, "rate", (guint64)100000, nullptr);  // 1000 B take 10 ms
  gst_harness_set_src_caps_str(h, "application/x-test");
  const auto t0 = Clock::now();
  for (int i = 0; i < 5; ++i) fail_unless_equals_int(gst_harness_push(h, numbered_buffer(1000, i)), GST_FLOW_OK);
  for (int i = 0; i < 5; ++i) {
    GstBuffer *out = gst_harness_pull(h);
    fail_unless(out != nullptr);
    fail_unless_equals_int(gst_buffer_get_size(out), 1000);
    fail_unless_equals_int(first_byte(out), i);  // in order
    gst_buffer_unref(out);
  }
  const double elapsed = seconds_since(t0);
  fail_unless(elapsed >= 0.049, "5 x 1000 B at 100 kB/s took only %f s", elapsed);
  fail_unless(elapsed < 5.0, "took %f s", elapsed);
  guint64 bytes = 0, buffers = 0;
  g_object_get(h->element, "bytes", &bytes, "buffers", &buffers, nullptr);
  fail_unless_equals_uint64(bytes, 5000);
  fail_unless_equals_uint64(buffers, 5);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_delay_and_live_rate_change) {
  GstHarness *h = gst_harness_new("balanceshaper");
  g_object_set(h->element, "delay", (guint64)(30 * GST_MSECOND), nullptr);
  gst_harness_set_src_caps_str(h, "application/x-test");
  auto t0 = Clock::now();
  gst_harness_push(h, numbered_buffer(10, 1));
  gst_buffer_unref(gst_harness_pull(h));
  fail_unless(seconds_since(t0) >= 0.029);
  // Now a slow link, set while PLAYING: 2000 B at 20 kB/s = 100 ms (+ 30 ms delay).
  g_object_set(h->element, "rate", (guint64)20000, nullptr);
  t0 = Clock::now();
  gst_harness_push(h, numbered_buffer(2000, 2));
  gst_buffer_unref(gst_harness_pull(h));
  fail_unless(seconds_since(t0) >= 0.129, "took only %f s", seconds_since(t0));
  guint64 rate = 0;
  g_object_get(h->element, "rate", &rate, nullptr);
  fail_unless_equals_uint64(rate, 20000);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_events_keep_order) {
  GstHarness *h = gst_harness_new("balanceshaper");
  g_object_set(h->element, "rate", (guint64)50000, nullptr);
  gst_harness_set_src_caps_str(h, "application/x-test");
  gst_harness_push(h, numbered_buffer(500, 7));
  fail_unless(gst_harness_push_event(h, gst_event_new_eos()));
  GstBuffer *out = gst_harness_pull(h);
  fail_unless_equals_int(first_byte(out), 7);
  gst_buffer_unref(out);
  // After stream-start, caps and segment comes EOS, and only after the buffer.
  // The shaper's thread forwards EOS just after the buffer: wait for it (the
  // harness's blocking pull), a bounded number of events.
  gboolean saw_eos = FALSE;
  for (int i = 0; i < 8 && !saw_eos; ++i) {
    GstEvent *ev = gst_harness_pull_event(h);
    if (!ev) break;
    if (GST_EVENT_TYPE(ev) == GST_EVENT_EOS) saw_eos = TRUE;
    gst_event_unref(ev);
  }
  fail_unless(saw_eos);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_unlimited_and_teardown_with_queue) {
  GstHarness *h = gst_harness_new("balanceshaper");
  gst_harness_set_src_caps_str(h, "application/x-test");
  for (int i = 0; i < 20; ++i) gst_harness_push(h, numbered_buffer(100000, i));
  for (int i = 0; i < 20; ++i) {
    GstBuffer *out = gst_harness_pull(h);
    fail_unless_equals_int(first_byte(out), i);
    gst_buffer_unref(out);
  }
  // Buffers still waiting for their delay when the element is shut down are freed.
  g_object_set(h->element, "delay", (guint64)(10 * GST_SECOND), nullptr);
  for (int i = 0; i < 3; ++i) gst_harness_push(h, numbered_buffer(10, i));
  const auto t0 = Clock::now();
  gst_harness_teardown(h);
  fail_unless(seconds_since(t0) < 5.0);
}
GST_END_TEST;

// A queue in front keeps the link busy: buffers handed over back to back leave
// at the rate, however late the shaper's own wake-ups are (each one late by w
// would otherwise add w to every buffer: 0.85 of the rate for 1400-byte
// buffers at 1 MB/s on a loaded 2-core machine).  With a delay that outlasts
// the train, the spread of the due times is the model's alone: the outputs
// are pulled after all were pushed.  The bound leaves room for the pushing
// thread being preempted between two pushes (a real gap in the stream).
GST_START_TEST(test_back_to_back_at_the_rate) {
  GstHarness *h = gst_harness_new("balanceshaper");
  const double rate = 2e6, size = 1400;
  const int n = 300;  // 0.21 s at the rate
  g_object_set(h->element, "rate", (guint64)rate, "delay", (guint64)(2 * GST_SECOND), nullptr);
  gst_harness_set_src_caps_str(h, "application/x-test");
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) gst_harness_push(h, numbered_buffer(size, i));
  const double pushed = seconds_since(t0);
  Clock::time_point first{}, last{};
  for (int i = 0; i < n; ++i) {
    GstBuffer *out = gst_harness_pull(h);
    fail_unless(out != nullptr);
    (i == 0 ? first : last) = Clock::now();
    gst_buffer_unref(out);
  }
  const double nominal = (n - 1) * size / rate;
  const double spread = std::chrono::duration<double>(last - first).count();
  g_print("back to back: %d x %.0f B at %.3g B/s pushed in %.3f s, out over %.3f s (nominal %.3f s)\n", n, size, rate,
          pushed, spread, nominal);
  fail_unless(pushed >= nominal, "pushed in %f s", pushed);
  fail_unless(spread < 1.1 * nominal + 0.02, "%d back-to-back buffers left over %.3f s, at the rate %.3f s", n, spread,
              nominal);
  gst_harness_teardown(h);
}
GST_END_TEST;

static Suite *shaper_suite(void) {
  Suite *s = suite_create("balanceshaper");
  TCase *tc = tcase_create("general");
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_rate_spaces_buffers);
  tcase_add_test(tc, test_delay_and_live_rate_change);
  tcase_add_test(tc, test_events_keep_order);
  tcase_add_test(tc, test_unlimited_and_teardown_with_queue);
  tcase_add_test(tc, test_back_to_back_at_the_rate);
  return s;
}

GST_CHECK_MAIN(shaper);
