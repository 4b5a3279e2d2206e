// SPDX-License-Identifier: LGPL-2.1-or-later
// tools/common/kernel_receive_time.h on a real socket: udpsrc ! fakesink on
// loopback, the sink's handoff holding the streaming thread on the first
// datagram until a second one has been sent and then for kHold more, so the
// second sits in the socket for at least kHold before udpsrc reads it.
// Asserted: without the probe its DTS is at least kHold after it was sent (the
// read time); with it, within kHold / 2 of the send (the kernel's time), and
// never before it. The bound is a third of the hold wide on each side, so a
// slow machine only lengthens the hold.
#include <gio/gio.h>
#include <gst/check/gstcheck.h>

#include <mutex>
#include <vector>

#include "tools/common/kernel_receive_time.h"

namespace {

constexpr GstClockTime kHold = 150 * GST_MSECOND;

struct Run {
  GstClock *clock = nullptr;
  GstClockTime base = 0;
  std::mutex lock;
  std::vector<GstClockTime> arrivals;  // DTS as clock time, in order
  GMutex sent_lock;
  GCond sent_cond;
  bool second_sent = false;
};

void on_handoff(GstElement *, GstBuffer *buf, GstPad *, gpointer run_ptr) {
  auto *run = static_cast<Run *>(run_ptr);
  size_t n;
  {
    std::lock_guard<std::mutex> g(run->lock);
    run->arrivals.push_back(GST_BUFFER_DTS_OR_PTS(buf) + run->base);
    n = run->arrivals.size();
  }
  if (n != 1) return;
  g_mutex_lock(&run->sent_lock);
  while (!run->second_sent) g_cond_wait(&run->sent_cond, &run->sent_lock);
  g_mutex_unlock(&run->sent_lock);
  g_usleep(kHold / GST_USECOND);
}

void send_to(GSocket *s, int port) {
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *to = g_inet_socket_address_new(lo, static_cast<guint16>(port));
  const char payload[32] = "kernel receive time";
  GError *err = nullptr;
  fail_unless(g_socket_send_to(s, to, payload, sizeof payload, nullptr, &err) == sizeof payload, "send: %s",
              err ? err->message : "?");
  g_object_unref(to);
  g_object_unref(lo);
}

// Returns the second datagram's DTS less its send time (clock time), and the
// probe's counts.
GstClockTimeDiff second_datagram_delay(bool with_probe, balance::KernelReceiveStats *stats) {
  Run run;
  g_mutex_init(&run.sent_lock);
  g_cond_init(&run.sent_cond);
  GstElement *pipe = gst_parse_launch(
      "udpsrc name=src address=127.0.0.1 port=0 ! "
      "fakesink name=sink signal-handoffs=true sync=false async=false",
      nullptr);
  fail_unless(pipe != nullptr);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src"), *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  g_signal_connect(sink, "handoff", G_CALLBACK(on_handoff), &run);
  auto *probe = with_probe ? new balance::KernelReceiveTime(src) : nullptr;
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(gst_element_get_state(pipe, nullptr, nullptr, 5 * GST_SECOND) == GST_STATE_CHANGE_SUCCESS);
  run.clock = gst_pipeline_get_clock(GST_PIPELINE(pipe));
  run.base = gst_element_get_base_time(pipe);
  int port = 0;
  g_object_get(src, "port", &port, nullptr);
  fail_unless(port > 0);

  GSocket *out = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, nullptr);
  send_to(out, port);
  for (int i = 0; i < 500; ++i) {  // the first is in the handoff
    {
      std::lock_guard<std::mutex> g(run.lock);
      if (!run.arrivals.empty()) break;
    }
    g_usleep(10000);
  }
  const GstClockTime sent = gst_clock_get_time(run.clock);
  send_to(out, port);
  g_mutex_lock(&run.sent_lock);
  run.second_sent = true;
  g_cond_signal(&run.sent_cond);
  g_mutex_unlock(&run.sent_lock);
  GstClockTime second = GST_CLOCK_TIME_NONE;
  for (int i = 0; i < 500 && !GST_CLOCK_TIME_IS_VALID(second); ++i) {
    {
      std::lock_guard<std::mutex> g(run.lock);
      if (run.arrivals.size() >= 2) second = run.arrivals[1];
    }
    g_usleep(10000);
  }
  fail_unless(GST_CLOCK_TIME_IS_VALID(second), "the second datagram never reached the sink");
  gst_element_set_state(pipe, GST_STATE_NULL);
  if (probe) *stats = probe->stats();
  delete probe;
  g_object_unref(out);
  gst_object_unref(run.clock);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  g_cond_clear(&run.sent_cond);
  g_mutex_clear(&run.sent_lock);
  return GST_CLOCK_DIFF(sent, second);
}

}  // namespace

GST_START_TEST(test_read_time_is_late) {
  const GstClockTimeDiff d = second_datagram_delay(false, nullptr);
  fail_unless(d >= static_cast<GstClockTimeDiff>(kHold), "udpsrc's own stamp %" GST_STIME_FORMAT " after the send",
              GST_STIME_ARGS(d));
}
GST_END_TEST;

GST_START_TEST(test_kernel_time_is_the_arrival) {
  balance::KernelReceiveStats stats;
  const GstClockTimeDiff d = second_datagram_delay(true, &stats);
  fail_unless(d >= -static_cast<GstClockTimeDiff>(GST_MSECOND) && d < static_cast<GstClockTimeDiff>(kHold / 2),
              "the kernel's stamp %" GST_STIME_FORMAT " after the send", GST_STIME_ARGS(d));
  fail_unless_equals_uint64(stats.stamped + stats.unstamped, 2);
  fail_unless(stats.stamped >= 1);
  fail_unless(stats.max_queued >= kHold / 2, "longest in the socket %" GST_TIME_FORMAT,
              GST_TIME_ARGS(stats.max_queued));
}
GST_END_TEST;

static Suite *kernel_receive_time_suite() {
  Suite *s = suite_create("kernel_receive_time");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 30);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_read_time_is_late);
  tcase_add_test(tc, test_kernel_time_is_the_arrival);
  return s;
}

GST_CHECK_MAIN(kernel_receive_time);
