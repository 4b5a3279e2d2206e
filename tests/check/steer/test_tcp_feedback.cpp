// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's TCP feedback (gst/balance_tcp_feedback.h) on loopback: the
// encoder's `tcp-sink` is the tcpserversink of an RTP/TCP stream
// (rtpbalancepay ! rtpstreampay), a client pipeline connects, and TCP_INFO of
// its socket must reach the estimate: TCP reports counted, the latency
// estimate from the connection's round trip instead of the 5 ms start value.
// A client that leaves and one that comes back are followed (the sink's
// client signals); a sink without them only warns.  The rate itself needs a
// link the stream fills (unshaped loopback never is): session_scripts_tcp
// measures it through tc.  Waits are on frame counts, bounded.
#include <gst/check/gstcheck.h>

#include <string>

#include "tests/check/steer/steer_util.h"

using namespace steer_test;

static const char *kStreamCaps =
    "application/x-rtp-stream,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,"
    "payload=(int)96";

static GstPadProbeReturn count_buffers(GstPad *, GstPadProbeInfo *, gpointer data) {
  g_atomic_int_inc(static_cast<gint *>(data));
  return GST_PAD_PROBE_OK;
}

struct Client {
  GstElement *pipe = nullptr;
  gint decoded = 0;
};

static void start_client(Client *c, int port) {
  const std::string desc = "tcpclientsrc host=127.0.0.1 port=" + std::to_string(port) + " ! " + kStreamCaps +
                           " ! rtpstreamdepay ! rtpbalancedepay ! balancedec ! fakesink name=sink sync=false "
                           "async=false";
  GError *err = nullptr;
  c->pipe = gst_parse_launch(desc.c_str(), &err);
  fail_unless(c->pipe != nullptr && err == nullptr, "%s", err ? err->message : "");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(c->pipe), "sink");
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  c->decoded = 0;
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, count_buffers, &c->decoded, nullptr);
  gst_object_unref(pad);
  gst_object_unref(sink);
  fail_unless(gst_element_set_state(c->pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
}

static void stop_client(Client *c) {
  gst_element_set_state(c->pipe, GST_STATE_NULL);
  gst_object_unref(c->pipe);
  c->pipe = nullptr;
}

// Frame messages until `frames` were decoded and a message satisfied `ok`
// (at most 30 s); returns the last message.
template <typename Ok>
static FrameMsg wait_frames(GstBus *bus, const Client &c, int frames, Ok ok) {
  FrameMsg last;
  bool seen = false;
  const gint64 end = g_get_monotonic_time() + 30 * G_USEC_PER_SEC;
  while (g_get_monotonic_time() < end) {
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 100 * GST_MSECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    if (!m) continue;
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      fail("server error: %s", e->message);
    }
    FrameMsg f;
    if (parse_frame_msg(m, &f)) {
      fail_unless(f.finite());
      last = f;
      seen = ok(f);
    }
    gst_message_unref(m);
    if (seen && g_atomic_int_get(&c.decoded) >= frames) return last;
  }
  fail("%d of %d frames decoded, last frame: %" G_GUINT64_FORMAT " TCP reports, latency %g s",
       g_atomic_int_get(&c.decoded), frames, last.tcp, last.latency);
  return last;
}

GST_START_TEST(test_tcp_feedback_loopback) {
  GError *err = nullptr;
  GstElement *server = gst_parse_launch(
      "videotestsrc is-live=true pattern=snow ! video/x-raw,format=RGBA,width=64,height=48,framerate=20/1 "
      "! balanceenc name=enc quality=50 key-int-max=5 slice-size=0 ! rtpbalancepay pt=96 mtu=1400 ! rtpstreampay "
      "! tcpserversink name=ts host=127.0.0.1 port=0 sync=false async=false sync-method=next-keyframe",
      &err);
  fail_unless(server != nullptr && err == nullptr, "%s", err ? err->message : "");
  GstElement *enc = gst_bin_get_by_name(GST_BIN(server), "enc");
  GstElement *ts = gst_bin_get_by_name(GST_BIN(server), "ts");
  g_object_set(enc, "tcp-sink", ts, nullptr);
  GstElement *back = nullptr;
  g_object_get(enc, "tcp-sink", &back, nullptr);
  fail_unless(back == ts, "tcp-sink does not read back");
  gst_object_unref(back);
  GstBus *bus = gst_element_get_bus(server);
  fail_unless(gst_element_set_state(server, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  int port = 0;
  for (int i = 0; i < 200 && port <= 0; ++i) {
    g_object_get(ts, "current-port", &port, nullptr);
    if (port <= 0) g_usleep(10000);
  }
  fail_unless(port > 0, "tcpserversink does not listen");

  Client c;
  start_client(&c, port);
  // TCP_INFO of the client's socket replaced the 5 ms start latency with
  // half the loopback round trip.
  FrameMsg f = wait_frames(bus, c, 5, [](const FrameMsg &m) { return m.tcp > 0 && m.latency < 0.004; });
  g_print("tcp loopback: %" G_GUINT64_FORMAT " TCP reports, latency estimate %.3g s, bandwidth %.3g B/s (%s)\n", f.tcp,
          f.latency, f.bandwidth, f.source.c_str());
  const guint64 reports = f.tcp;

  // The client leaves (its socket is dropped) and another one connects.
  stop_client(&c);
  g_usleep(200000);
  start_client(&c, port);
  f = wait_frames(bus, c, 5, [reports](const FrameMsg &m) { return m.tcp > reports; });
  fail_unless(f.latency < 0.004);
  stop_client(&c);

  gst_element_set_state(server, GST_STATE_NULL);
  g_object_set(enc, "tcp-sink", nullptr, nullptr);
  g_object_get(enc, "tcp-sink", &back, nullptr);
  fail_unless(back == nullptr);
  gst_object_unref(bus);
  gst_object_unref(ts);
  gst_object_unref(enc);
  gst_object_unref(server);
}
GST_END_TEST;

// A sink without client signals: a warning, frames as before, no TCP reports.
GST_START_TEST(test_tcp_sink_without_clients) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(
      "videotestsrc num-buffers=5 ! video/x-raw,format=RGBA,width=64,height=48,framerate=20/1 "
      "! balanceenc name=enc quality=50 ! fakesink name=sink",
      &err);
  fail_unless(p != nullptr && err == nullptr);
  GstElement *enc = gst_bin_get_by_name(GST_BIN(p), "enc");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  g_object_set(enc, "tcp-sink", sink, nullptr);
  std::string error;
  const std::vector<FrameMsg> msgs = run_to_eos(p, 30, &error);
  fail_unless(error.empty(), "%s", error.c_str());
  fail_unless_equals_int(static_cast<int>(msgs.size()), 5);
  for (const FrameMsg &m : msgs) fail_unless(m.tcp == 0 && m.source == "property");
  gst_object_unref(sink);
  gst_object_unref(enc);
  gst_object_unref(p);
}
GST_END_TEST;

static Suite *tcp_feedback_suite() {
  Suite *s = suite_create("tcp_feedback");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_tcp_feedback_loopback);
  tcase_add_test(tc, test_tcp_sink_without_clients);
  suite_add_tcase(s, tc);
  return s;
}

GST_CHECK_MAIN(tcp_feedback);
