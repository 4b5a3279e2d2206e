// SPDX-License-Identifier: LGPL-2.1-or-later
// Whole remote sessions on loopback (127.0.0.1), server and clients as separate
// pipelines in one process, the frame request path of pipelines/server-*.sh and
// client-*.sh without their RTCP (test_session_scripts.py runs the scripts):
//   server: volraysrc (request-port) ! balanceenc ! rtpgstpay ! multiudpsink / tcpserversink
//   client: udpsrc / tcpclientsrc ! rtpgstdepay ! balancedec ! volraynav ! appsink
// Navigation events pushed upstream from the client's sink (as a window does)
// must change the frames that arrive; the latency is measured in the client.
// Several clients share one view (the newest request wins); a client may leave
// and come back.
#include <gst/app/gstappsink.h>
#include <gst/check/gstcheck.h>
#include <gst/video/navigation.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/check/remote/remote_util.h"

static const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)96";
static const char *kRtpStreamCaps =
    "application/x-rtp-stream,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,"
    "payload=(int)96";

struct Pipeline {
  GstElement *pipe = nullptr;
  GstElement *nav = nullptr;   // clients
  GstElement *sink = nullptr;  // clients
  GstElement *src = nullptr;   // server
};

static Pipeline launch(const std::string &desc) {
  GError *err = nullptr;
  Pipeline p;
  p.pipe = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p.pipe != nullptr && !err, "%s: %s", desc.c_str(), err ? err->message : "");
  p.nav = gst_bin_get_by_name(GST_BIN(p.pipe), "nav");
  p.sink = gst_bin_get_by_name(GST_BIN(p.pipe), "sink");
  p.src = gst_bin_get_by_name(GST_BIN(p.pipe), "src");
  fail_unless(gst_element_set_state(p.pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  return p;
}

static void close_pipeline(Pipeline &p) {
  GstMessage *err = gst_bus_pop_filtered(GST_ELEMENT_BUS(p.pipe), GST_MESSAGE_ERROR);
  if (err) {
    GError *e = nullptr;
    gst_message_parse_error(err, &e, nullptr);
    fail("pipeline error: %s", e->message);
  }
  gst_element_set_state(p.pipe, GST_STATE_NULL);
  for (GstElement *e : {p.nav, p.sink, p.src})
    if (e) gst_object_unref(e);
  gst_object_unref(p.pipe);
  p = Pipeline();
}

static std::string server_desc(bool tcp, guint request_port, const std::vector<guint> &video_ports) {
  std::string d =
      "volraysrc name=src is-live=true dataset-size=16 frame-time=0 request-address=127.0.0.1 "
      "request-protocol=" +
      std::string(tcp ? "tcp" : "udp") + " request-port=" + std::to_string(request_port) +
      " ! video/x-raw,format=RGBA,width=64,height=48,framerate=30/1 ! balanceenc key-int-max=1"
      " ! rtpgstpay config-interval=1 ! ";
  if (tcp) return d + "rtpstreampay ! tcpserversink host=127.0.0.1 sync=false port=" + std::to_string(video_ports[0]);
  std::string clients;
  for (guint v : video_ports) clients += (clients.empty() ? "" : ",") + std::string("127.0.0.1:") + std::to_string(v);
  return d + "multiudpsink sync=false clients=" + clients;
}

static std::string client_desc(bool tcp, guint request_port, guint video_port) {
  const std::string in = tcp ? "tcpclientsrc host=127.0.0.1 port=" + std::to_string(video_port) + " ! " +
                                   kRtpStreamCaps + " ! rtpstreamdepay"
                             : "udpsrc port=" + std::to_string(video_port) + " caps=\"" + kRtpCaps + "\"";
  return in + " ! rtpgstdepay ! balancedec ! volraynav name=nav host=127.0.0.1 protocol=" +
         std::string(tcp ? "tcp" : "udp") + " port=" + std::to_string(request_port) +
         " ! appsink name=sink sync=false max-buffers=2 drop=true";
}

static std::vector<guint8> pull_pixels(const Pipeline &c) {
  GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(c.sink), 10 * GST_SECOND);
  fail_unless(s != nullptr, "no frame arrived at the client");
  GstMapInfo map;
  GstBuffer *b = gst_sample_get_buffer(s);
  fail_unless(gst_buffer_map(b, &map, GST_MAP_READ));
  std::vector<guint8> v(map.data, map.data + map.size);
  gst_buffer_unmap(b, &map);
  gst_sample_unref(s);
  return v;
}

// Pulls until a frame differs from `before` (bounded); TRUE if one did.
static bool frame_changes(const Pipeline &c, const std::vector<guint8> &before) {
  for (int i = 0; i < 300; ++i)
    if (pull_pixels(c) != before) return true;
  return false;
}

// The window's part: navigation events travel upstream from the sink.
static void navigate(const Pipeline &c, GstEvent *event) {
  GstPad *pad = gst_element_get_static_pad(c.sink, "sink");
  fail_unless(gst_pad_push_event(pad, event));
  gst_object_unref(pad);
}

static void drag(const Pipeline &c, double dx) {
  navigate(c, gst_navigation_event_new_mouse_button_press(1, 10, 10, GST_NAVIGATION_MODIFIER_NONE));
  navigate(c, gst_navigation_event_new_mouse_move(10 + dx, 10, GST_NAVIGATION_MODIFIER_NONE));
  navigate(c, gst_navigation_event_new_mouse_button_release(1, 10 + dx, 10, GST_NAVIGATION_MODIFIER_NONE));
}

static bool server_azimuth_becomes(const Pipeline &server, double want) {
  for (int i = 0; i < 4000; ++i) {
    gdouble az = 0;
    g_object_get(server.src, "azimuth", &az, nullptr);
    if (az == want) return true;
    g_usleep(5000);
  }
  return false;
}

// A frame settled at the client (a few frames in, so the stream is running).
static std::vector<guint8> settled(const Pipeline &c) {
  for (int i = 0; i < 3; ++i) pull_pixels(c);
  return pull_pixels(c);
}

static void check_session(bool tcp) {
  const guint req = free_port(tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM);
  const guint video = free_port(tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM);
  Pipeline client, server;
  if (tcp) {
    server = launch(server_desc(tcp, req, {video}));
    g_usleep(100000);  // tcpserversink listens once PLAYING
    client = launch(client_desc(tcp, req, video));
  } else {
    client = launch(client_desc(tcp, req, video));  // listen before the first key frame goes out
    server = launch(server_desc(tcp, req, {video}));
  }
  const auto before = settled(client);
  drag(client, 60);  // azimuth 30 - 30 = 0
  fail_unless(server_azimuth_becomes(server, 0.0), "the server's camera did not follow the client");
  fail_unless(frame_changes(client, before), "the frames at the client did not change");
  fail_unless(stat(client.nav, "stats", "sent") >= 1);
  fail_unless_equals_uint64(stat(client.nav, "stats", "send-errors"), 0);
  fail_unless_equals_uint64(stat(server.src, "request-stats", "accepted"), stat(client.nav, "stats", "sent"));
  // The request echo crossed encoder, network and decoder: the latency is measured.
  for (int i = 0; i < 200 && stat(client.nav, "stats", "answered") < 1; ++i) pull_pixels(client);
  fail_unless(stat(client.nav, "stats", "answered") >= 1, "no frame at the client answered the request");
  close_pipeline(client);
  close_pipeline(server);
}

GST_START_TEST(test_session_rtp_udp) { check_session(false); }
GST_END_TEST;

GST_START_TEST(test_session_rtp_tcp) { check_session(true); }
GST_END_TEST;

GST_START_TEST(test_two_clients_share_a_view) {
  const guint req = free_port(G_SOCKET_TYPE_DATAGRAM);
  const guint v1 = free_port(G_SOCKET_TYPE_DATAGRAM), v2 = free_port(G_SOCKET_TYPE_DATAGRAM);
  Pipeline a = launch(client_desc(false, req, v1));
  Pipeline b = launch(client_desc(false, req, v2));
  Pipeline server = launch(server_desc(false, req, {v1, v2}));
  auto a0 = settled(a), b0 = settled(b);
  fail_unless(a0 == b0, "both clients see the same view");

  // A steers: both see the change.
  drag(a, 40);  // 30 - 20 = 10
  fail_unless(server_azimuth_becomes(server, 10.0));
  fail_unless(frame_changes(a, a0));
  fail_unless(frame_changes(b, b0));
  // B steers from its own camera (still the defaults): its newest request wins.
  navigate(b, gst_navigation_event_new_key_press("Right", GST_NAVIGATION_MODIFIER_NONE));  // 30 - 5
  fail_unless(server_azimuth_becomes(server, 25.0));

  // B leaves; A goes on steering alone.
  close_pipeline(b);
  drag(a, 20);  // 10 - 10 = 0
  fail_unless(server_azimuth_becomes(server, 0.0));
  // B comes back (a new session: new client id, sequence from 1): accepted, not a replay.
  b = launch(client_desc(false, req, v2));
  const auto b1 = settled(b);
  const guint64 accepted = stat(server.src, "request-stats", "accepted");
  navigate(b, gst_navigation_event_new_key_press("Left", GST_NAVIGATION_MODIFIER_NONE));  // 30 + 5
  fail_unless(server_azimuth_becomes(server, 35.0));
  fail_unless(frame_changes(b, b1));
  fail_unless(stat(server.src, "request-stats", "accepted") > accepted);
  fail_unless_equals_uint64(stat(server.src, "request-stats", "replayed"), 0);
  close_pipeline(a);
  close_pipeline(b);
  close_pipeline(server);
}
GST_END_TEST;

// The back channel alone, with the frames' meta intact (no codec in between):
// the latency of each request is measured and posted on the bus.
GST_START_TEST(test_latency_measured) {
  const guint req = free_port(G_SOCKET_TYPE_DATAGRAM);
  Pipeline p = launch(
      "volraysrc name=src is-live=true dataset-size=16 frame-time=0 request-address=127.0.0.1 "
      "request-port=" +
      std::to_string(req) + " ! video/x-raw,format=RGBA,width=64,height=48,framerate=30/1 ! volraynav name=nav port=" +
      std::to_string(req) + " ! appsink name=sink sync=false max-buffers=2 drop=true");
  const auto before = settled(p);
  for (int i = 1; i <= 3; ++i) {
    drag(p, 10.0 * i);
    GstMessage *m = nullptr;
    for (int tries = 0; tries < 100 && !m; ++tries) {
      pull_pixels(p);  // keep the frames flowing
      m = gst_bus_pop_filtered(GST_ELEMENT_BUS(p.pipe), GST_MESSAGE_ELEMENT);
      if (m && !gst_message_has_name(m, "volraynav-latency")) {
        gst_message_unref(m);
        m = nullptr;
      }
    }
    fail_unless(m != nullptr, "no latency message for request %d", i);
    guint64 latency = 0;
    guint seq = 0;
    fail_unless(gst_structure_get_uint64(gst_message_get_structure(m), "latency", &latency));
    fail_unless(gst_structure_get_uint(gst_message_get_structure(m), "sequence", &seq));
    fail_unless_equals_int(seq, i);
    // Measured (64x48, dataset-size 16, llvmpipe) at load average 10-11, three
    // runs of three requests: 8.7 to 371 ms, means 17-147 ms.  Bound 2 s per
    // request (5x the worst), 1 s for the mean (below); the old 30 s accepted
    // a frame that answers nothing for half a minute.
    fail_unless(latency > 0 && latency < 2 * GST_SECOND, "latency %.1f ms", latency / 1e6);
    g_print("request %u: latency %.1f ms\n", seq, latency / 1e6);
    gst_message_unref(m);
  }
  fail_unless(frame_changes(p, before));
  fail_unless_equals_uint64(stat(p.nav, "stats", "answered"), 3);
  g_print("mean latency %.1f ms (64x48, dataset-size 16)\n", stat(p.nav, "stats", "latency-mean") / 1e6);
  fail_unless(stat(p.nav, "stats", "latency-mean") < GST_SECOND);
  close_pipeline(p);
}
GST_END_TEST;

// The latency loop closed end to end: volraynav's requests carry its measured
// latency of the last answered one, volraysrc hands it to balanceenc in the
// meta, and balanceenc holds back what the plan missed (frame_controller.h,
// the delivery margin).  A client that sleeps 30 ms per frame before volraynav
// (a slow decode the server cannot see) makes every frame 30 ms later than
// planned: after five reports the encoder's margin covers it; with
// latency-feedback=false it stays 0.
// NaN when no frame message came (a margin may be negative: frame_controller.h).
static double newest_margin(const Pipeline &server, double *miss) {
  double margin = NAN;
  while (GstMessage *m = gst_bus_pop_filtered(GST_ELEMENT_BUS(server.pipe), GST_MESSAGE_ELEMENT)) {
    const GstStructure *st = gst_message_get_structure(m);
    if (gst_structure_has_name(st, "balanceenc-frame")) {
      gst_structure_get_double(st, "delivery-margin", &margin);
      double x = NAN;
      if (gst_structure_get_double(st, "delivery-miss", &x) && std::isfinite(x)) *miss = x;
    }
    gst_message_unref(m);
  }
  return margin;
}

static void check_latency_reports(bool feedback) {
  const guint req = free_port(G_SOCKET_TYPE_DATAGRAM), video = free_port(G_SOCKET_TYPE_DATAGRAM);
  Pipeline client = launch("udpsrc port=" + std::to_string(video) + " caps=\"" + kRtpCaps +
                           "\" ! rtpgstdepay ! balancedec ! identity sleep-time=30000 ! volraynav name=nav "
                           "host=127.0.0.1 protocol=udp port=" +
                           std::to_string(req) + " ! appsink name=sink sync=false max-buffers=2 drop=true");
  std::string server_line = server_desc(false, req, {video});
  const std::string enc = "balanceenc key-int-max=1";
  server_line.replace(server_line.find(enc), enc.size(),
                      enc + " latency=400 latency-feedback=" + (feedback ? "true" : "false"));
  Pipeline server = launch(server_line);
  settled(client);
  double margin = NAN, miss = NAN;
  for (int i = 1; i <= 8; ++i) {
    const guint64 answered = stat(client.nav, "stats", "answered");
    drag(client, 7.0);
    for (int k = 0; k < 300 && stat(client.nav, "stats", "answered") <= answered; ++k) pull_pixels(client);
    fail_unless(stat(client.nav, "stats", "answered") > answered, "request %d not answered", i);
    const double m = newest_margin(server, &miss);
    if (std::isfinite(m)) margin = m;
  }
  // One more request carries the eighth report.
  drag(client, 7.0);
  for (int k = 0; k < 20; ++k) pull_pixels(client);
  const double m = newest_margin(server, &miss);
  if (std::isfinite(m)) margin = m;
  g_print("latency-feedback=%d: newest miss %.1f ms, margin %.1f ms\n", feedback, miss * 1e3, margin * 1e3);
  fail_unless(std::isfinite(miss), "no client report reached balanceenc");
  fail_unless(miss > 0.015 && miss < 0.4, "miss %.1f ms: the 30 ms the client adds are not in it", miss * 1e3);
  if (feedback)
    fail_unless(margin > 0.015 && margin <= 0.1 + 1e-9, "margin %.1f ms", margin * 1e3);
  else
    fail_unless(margin == 0.0, "margin %.1f ms with latency-feedback=false", margin * 1e3);
  close_pipeline(client);
  close_pipeline(server);
}

GST_START_TEST(test_latency_reports_set_the_margin) { check_latency_reports(true); }
GST_END_TEST;

GST_START_TEST(test_latency_feedback_off) { check_latency_reports(false); }
GST_END_TEST;

static Suite *remote_session_suite(void) {
  Suite *s = suite_create("remote_session");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 90);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_session_rtp_udp);
  tcase_add_test(tc, test_session_rtp_tcp);
  tcase_add_test(tc, test_two_clients_share_a_view);
  tcase_add_test(tc, test_latency_measured);
  tcase_add_test(tc, test_latency_reports_set_the_margin);
  tcase_add_test(tc, test_latency_feedback_off);
  return s;
}

GST_CHECK_MAIN(remote_session);
