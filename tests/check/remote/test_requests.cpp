// SPDX-License-Identifier: LGPL-2.1-or-later
// Frame requests at volraysrc (request-port) and volraynav's requests, over real
// loopback sockets: a request changes the camera and the frames; malformed,
// oversized, replayed and refused messages are dropped, counted and never stop
// the element.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/navigation.h>

#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "gst/gstvolraymeta.h"
#include "tests/check/remote/remote_util.h"

using namespace balance;

static const char *kCaps = "video/x-raw,format=RGBA,width=64,height=48,framerate=30/1";

static GstHarness *remote_src(const char *protocol, guint port) {
  GstElement *src = gst_element_factory_make("volraysrc", nullptr);
  fail_unless(src != nullptr);
  g_object_set(src, "dataset-size", 16, "frame-time", 0, "is-live", TRUE, "request-port", port, "request-address",
               "127.0.0.1", nullptr);
  gst_util_set_object_arg(G_OBJECT(src), "request-protocol", protocol);
  GstHarness *h = gst_harness_new_with_element(src, nullptr, "src");
  gst_object_unref(src);
  gst_harness_use_systemclock(h);
  gst_harness_set_sink_caps_str(h, kCaps);
  gst_harness_play(h);
  return h;
}

static std::vector<guint8> pixels(GstBuffer *buf) {
  GstMapInfo map;
  fail_unless(gst_buffer_map(buf, &map, GST_MAP_READ));
  std::vector<guint8> v(map.data, map.data + map.size);
  gst_buffer_unmap(buf, &map);
  return v;
}

// Pulls until a frame answering `tag` arrives (bounded).
static GstBuffer *pull_answer(GstHarness *h, guint64 tag) {
  for (int i = 0; i < 600; ++i) {
    GstBuffer *b = gst_harness_pull(h);
    fail_unless(b != nullptr);
    GstVolrayMeta *m = gst_buffer_get_volray_meta(b);
    if (m && m->client_request == tag) return b;
    gst_buffer_unref(b);
  }
  fail("no frame answered request %" G_GUINT64_FORMAT, tag);
  return nullptr;
}

// A GstVolrayVector property as text, "<x, y, z>".
static std::string vector_prop(GstElement *e, const char *name) {
  GValue v = G_VALUE_INIT;
  g_value_init(&v, G_PARAM_SPEC_VALUE_TYPE(g_object_class_find_property(G_OBJECT_GET_CLASS(e), name)));
  g_object_get_property(G_OBJECT(e), name, &v);
  gchar *text = gst_value_serialize(&v);
  std::string out = text ? text : "";
  g_free(text);
  g_value_unset(&v);
  return out;
}

static void check_request_changes_camera(const char *protocol) {
  const bool tcp = !strcmp(protocol, "tcp");
  const guint port = free_port(tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM);
  GstHarness *h = remote_src(protocol, port);
  GstBuffer *first = gst_harness_pull(h);
  GstVolrayMeta *m0 = gst_buffer_get_volray_meta(first);
  fail_unless(m0 && m0->client_request == 0);
  const auto before = pixels(first);
  gst_buffer_unref(first);

  FrameRequest r = camera_request(0xabcd, 1, 120.0);
  r.flags |= kRequestTransferFunction;
  r.transfer_function = "bone";
  r.focal = {0.25, -0.5, 0.0};
  const auto msg = encode_frame_request(r);
  GSocket *conn = nullptr;
  if (tcp) {
    conn = tcp_connect(port);
    tcp_send(conn, msg.data(), msg.size());
  } else {
    send_udp(port, msg.data(), msg.size());
  }
  GstBuffer *answer = pull_answer(h, request_tag(0xabcd, 1));
  fail_unless(pixels(answer) != before, "the requested camera did not change the frame");
  gst_buffer_unref(answer);
  gdouble az = 0, el = 0, dist = 0;
  gchar *tf = nullptr;
  g_object_get(h->element, "azimuth", &az, "elevation", &el, "distance", &dist, "transfer-function", &tf, nullptr);
  fail_unless_equals_float(az, 120.0);
  fail_unless_equals_float(el, -10.0);
  fail_unless_equals_float(dist, 2.5);
  fail_unless_equals_string(tf, "bone");
  g_free(tf);
  // The receiver counts a request after applying it: the answer may be out first.
  fail_unless_equals_uint64(wait_stat(h->element, "request-stats", "accepted", 1), 1);
  fail_unless_equals_string(vector_prop(h->element, "focal-point").c_str(), "<0.25, -0.5, 0>");
  fail_unless_equals_uint64(stat(h->element, "request-stats", "last-request"), request_tag(0xabcd, 1));
  fail_unless_equals_uint64(stat(h->element, "request-stats", "port"), port);
  // A version-2 client (96 bytes, no focal point) is still understood: its
  // camera orbits the box centre.
  const auto v3 = encode_frame_request(camera_request(0xabcd, 2, 60.0));
  std::vector<guint8> v2(v3.begin(), v3.begin() + kFrameRequestV2Size);
  v2[4] = 2;
  v2[6] = static_cast<guint8>(kFrameRequestV2Size);
  if (conn)
    tcp_send(conn, v2.data(), v2.size());
  else
    send_udp(port, v2.data(), v2.size());
  gst_buffer_unref(pull_answer(h, request_tag(0xabcd, 2)));
  g_object_get(h->element, "azimuth", &az, nullptr);
  fail_unless_equals_float(az, 60.0);
  fail_unless_equals_string(vector_prop(h->element, "focal-point").c_str(), "<0, 0, 0>");
  fail_unless_equals_uint64(wait_stat(h->element, "request-stats", "accepted", 2), 2);
  if (conn) tcp_close(conn);
  gst_harness_teardown(h);
}

GST_START_TEST(test_request_changes_camera_udp) { check_request_changes_camera("udp"); }
GST_END_TEST;

GST_START_TEST(test_request_changes_camera_tcp) { check_request_changes_camera("tcp"); }
GST_END_TEST;

GST_START_TEST(test_bad_udp_messages_dropped) {
  const guint port = free_port(G_SOCKET_TYPE_DATAGRAM);
  GstHarness *h = remote_src("udp", port);
  gst_buffer_unref(gst_harness_pull(h));

  const auto good = encode_frame_request(camera_request(7, 5, 77.0));
  send_udp(port, good.data(), 10);  // truncated
  std::vector<guint8> big(4000, 0);
  std::memcpy(big.data(), good.data(), good.size());
  send_udp(port, big.data(), big.size());  // oversized
  auto bad = good;
  bad[0] = 'X';  // magic
  send_udp(port, bad.data(), bad.size());
  bad = good;
  const double nan = std::nan("");
  std::memcpy(bad.data() + 16, &nan, 8);  // NaN azimuth (little-endian host)
  send_udp(port, bad.data(), bad.size());
  bad = good;
  bad[56] = 3;
  std::memcpy(bad.data() + 57, "../", 3);  // not a preset name
  send_udp(port, bad.data(), bad.size());
  FrameRequest unknown = camera_request(7, 4, 10.0);
  unknown.flags |= kRequestTransferFunction;
  unknown.transfer_function = "no-such-preset";  // well formed, refused
  const auto refused = encode_frame_request(unknown);
  send_udp(port, refused.data(), refused.size());
  send_udp(port, good.data(), good.size());  // accepted
  send_udp(port, good.data(), good.size());  // replay
  const auto older = encode_frame_request(camera_request(7, 3, 33.0));
  send_udp(port, older.data(), older.size());  // out of order

  // Loopback UDP keeps the order: the counters settle at the totals.
  GstElement *src = h->element;
  fail_unless_equals_uint64(wait_stat(src, "request-stats", "replayed", 2), 2);
  fail_unless_equals_uint64(stat(src, "request-stats", "malformed"), 5);
  fail_unless_equals_uint64(stat(src, "request-stats", "rejected"), 1);
  fail_unless_equals_uint64(stat(src, "request-stats", "accepted"), 1);
  gdouble az = 0;
  g_object_get(src, "azimuth", &az, nullptr);
  fail_unless_equals_float(az, 77.0);
  gchar *tf = nullptr;
  g_object_get(src, "transfer-function", &tf, nullptr);
  fail_unless_equals_string(tf, "auto");
  g_free(tf);
  // Still rendering, and the accepted request is answered.
  gst_buffer_unref(pull_answer(h, request_tag(7, 5)));
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_bad_tcp_streams_dropped) {
  const guint port = free_port(G_SOCKET_TYPE_STREAM);
  GstHarness *h = remote_src("tcp", port);
  GstElement *src = h->element;
  gst_buffer_unref(gst_harness_pull(h));

  // 1: a good message, split across two writes, then garbage: framing lost, closed.
  GSocket *a = tcp_connect(port);
  const auto m1 = encode_frame_request(camera_request(9, 1, 50.0));
  tcp_send(a, m1.data(), 20);
  g_usleep(20000);
  tcp_send(a, m1.data() + 20, m1.size() - 20);
  fail_unless_equals_uint64(wait_stat(src, "request-stats", "accepted", 1), 1);
  std::vector<guint8> junk(kFrameRequestSize, 'X');
  tcp_send(a, junk.data(), junk.size());
  fail_unless_equals_uint64(wait_stat(src, "request-stats", "malformed", 1), 1);
  // An oversized message (its size field says 4000) also loses the framing.
  GSocket *b = tcp_connect(port);
  auto big = m1;
  big[6] = 4000 & 0xff;
  big[7] = 4000 >> 8;
  tcp_send(b, big.data(), big.size());
  fail_unless_equals_uint64(wait_stat(src, "request-stats", "malformed", 2), 2);

  // 2: a new connection: a NaN message (framing intact, connection stays),
  // a good one, its replay.
  GSocket *c = tcp_connect(port);
  auto nan_msg = encode_frame_request(camera_request(9, 2, 60.0));
  const double inf = INFINITY;
  std::memcpy(nan_msg.data() + 32, &inf, 8);
  tcp_send(c, nan_msg.data(), nan_msg.size());
  const auto m2 = encode_frame_request(camera_request(9, 2, 60.0));
  tcp_send(c, m2.data(), m2.size());
  tcp_send(c, m2.data(), m2.size());
  fail_unless_equals_uint64(wait_stat(src, "request-stats", "replayed", 1), 1);
  fail_unless_equals_uint64(stat(src, "request-stats", "accepted"), 2);
  fail_unless_equals_uint64(stat(src, "request-stats", "malformed"), 3);
  fail_unless_equals_uint64(stat(src, "request-stats", "connections"), 3);
  gdouble az = 0;
  g_object_get(src, "azimuth", &az, nullptr);
  fail_unless_equals_float(az, 60.0);
  gst_buffer_unref(pull_answer(h, request_tag(9, 2)));
  tcp_close(a);
  tcp_close(b);
  tcp_close(c);
  // All closed by the server or by us: none left open.
  for (int i = 0; i < 2000 && stat(src, "request-stats", "connected") != 0; ++i) g_usleep(5000);
  fail_unless_equals_uint64(stat(src, "request-stats", "connected"), 0);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_port_in_use_is_an_error) {
  const guint port = free_port(G_SOCKET_TYPE_DATAGRAM);
  GSocket *holder = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, nullptr);
  GSocketAddress *sa = loopback(port);
  fail_unless(g_socket_bind(holder, sa, FALSE, nullptr));
  g_object_unref(sa);
  GstElement *pipe = gst_parse_launch(
      ("volraysrc dataset-size=8 request-address=127.0.0.1 request-port=" + std::to_string(port) + " ! fakesink")
          .c_str(),
      nullptr);
  fail_unless(pipe != nullptr);
  fail_unless_equals_int(gst_element_set_state(pipe, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  GstMessage *msg = gst_bus_timed_pop_filtered(GST_ELEMENT_BUS(pipe), 0, GST_MESSAGE_ERROR);
  fail_unless(msg != nullptr, "no error message");
  gst_message_unref(msg);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
  g_socket_close(holder, nullptr);
  g_object_unref(holder);
}
GST_END_TEST;

// Receives the next request on `s` (5 s bound).
static FrameRequest receive_request(GSocket *s) {
  guint8 buf[256];
  const gssize n = g_socket_receive(s, reinterpret_cast<gchar *>(buf), sizeof buf, nullptr, nullptr);
  fail_unless(n > 0, "no request arrived");
  return decode_frame_request(buf, static_cast<size_t>(n));
}

// A UDP socket bound to loopback `port`, reads time out after 5 s: the server
// side of volraynav's requests.
static GSocket *udp_listener(guint port) {
  GSocket *server = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, nullptr);
  GSocketAddress *sa = loopback(port);
  fail_unless(g_socket_bind(server, sa, FALSE, nullptr));
  g_object_unref(sa);
  g_socket_set_timeout(server, 5);
  return server;
}

GST_START_TEST(test_volraynav_navigation_and_latency) {
  const guint port = free_port(G_SOCKET_TYPE_DATAGRAM);
  GSocket *server = udp_listener(port);

  GstElement *nav = gst_element_factory_make("volraynav", nullptr);
  fail_unless(nav != nullptr);
  g_object_set(nav, "port", port, "client-id", 0x1234, nullptr);
  GstHarness *h = gst_harness_new_with_element(nav, "sink", "src");
  gst_harness_set_src_caps_str(h, kCaps);
  gst_harness_play(h);

  // Drag 20 px right: azimuth 30 - 10 = 20 (half a degree per pixel).
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_button_press(1, 100, 50, GST_NAVIGATION_MODIFIER_NONE)));
  fail_unless(
      gst_harness_push_upstream_event(h, gst_navigation_event_new_mouse_move(120, 50, GST_NAVIGATION_MODIFIER_NONE)));
  FrameRequest r = receive_request(server);
  fail_unless_equals_int(r.client_id, 0x1234);
  fail_unless_equals_int(r.sequence, 1);
  fail_unless_equals_int(r.flags, kRequestCamera);
  fail_unless_equals_float(r.azimuth, 20.0);
  fail_unless_equals_float(r.elevation, 20.0);
  // Scroll (zoom in by 1.1) and a key (5 degrees left): the last request has both.
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_scroll(0, 0, 0, 1, GST_NAVIGATION_MODIFIER_NONE)));
  fail_unless(
      gst_harness_push_upstream_event(h, gst_navigation_event_new_key_press("Left", GST_NAVIGATION_MODIFIER_NONE)));
  do {
    r = receive_request(server);
  } while (r.azimuth != 25.0);
  fail_unless(std::fabs(r.distance - 2.2 / 1.1) < 1e-12);
  fail_unless(r.sequence >= 2);
  gdouble az = 0;
  g_object_get(nav, "azimuth", &az, nullptr);
  fail_unless_equals_float(az, 25.0);
  // Keys that mean nothing send nothing; a release ends the drag.
  fail_unless(
      gst_harness_push_upstream_event(h, gst_navigation_event_new_key_press("q", GST_NAVIGATION_MODIFIER_NONE)));
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_button_release(1, 120, 50, GST_NAVIGATION_MODIFIER_NONE)));
  fail_unless(
      gst_harness_push_upstream_event(h, gst_navigation_event_new_mouse_move(200, 50, GST_NAVIGATION_MODIFIER_NONE)));
  // A shift-drag pans: the focal point moves against the pointer in the view
  // plane (2 d tan(fov/2) / 48 world units per pixel of this 48-pixel video),
  // the azimuth stays.
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_button_press(1, 100, 20, GST_NAVIGATION_MODIFIER_SHIFT_MASK)));
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_move(100, 32, GST_NAVIGATION_MODIFIER_SHIFT_MASK)));
  do {
    r = receive_request(server);
  } while (r.focal[1] == 0.0);
  fail_unless_equals_float(r.azimuth, 25.0);
  const double per_pixel = 2 * (2.2 / 1.1) * std::tan(35.0 * G_PI / 360.0) / 48;
  fail_unless(std::fabs(r.focal[1] - 12 * per_pixel * std::cos(20.0 * G_PI / 180)) < 1e-6, "focal y %g", r.focal[1]);
  fail_unless(gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_button_release(1, 100, 32, GST_NAVIGATION_MODIFIER_SHIFT_MASK)));
  // A property change while playing is a request too.
  g_object_set(nav, "transfer-function", "fire", nullptr);
  FrameRequest t = receive_request(server);
  fail_unless_equals_int(t.sequence, r.sequence + 1);
  fail_unless_equals_float(t.azimuth, 25.0);
  fail_unless(t.focal == r.focal);
  fail_unless(t.flags & kRequestTransferFunction);
  fail_unless_equals_string(t.transfer_function.c_str(), "fire");

  // A frame of another client answers nothing; ours answers, once.
  GstBuffer *other = gst_buffer_new_allocate(nullptr, 64 * 48 * 4, nullptr);
  gst_buffer_add_volray_meta(other, 8, 6)->client_request = request_tag(0x9999, t.sequence);
  gst_buffer_unref(gst_harness_push_and_pull(h, other));
  fail_unless_equals_uint64(stat(nav, "stats", "answered"), 0);
  for (int i = 0; i < 2; ++i) {
    GstBuffer *ours = gst_buffer_new_allocate(nullptr, 64 * 48 * 4, nullptr);
    gst_buffer_add_volray_meta(ours, 8, 6)->client_request = request_tag(0x1234, t.sequence);
    gst_buffer_unref(gst_harness_push_and_pull(h, ours));
  }
  fail_unless_equals_uint64(stat(nav, "stats", "answered"), 1);
  fail_unless(stat(nav, "stats", "coalesced") >= 1);  // the older requests were answered with it
  const guint64 latency = stat(nav, "stats", "latency-last");
  fail_unless(latency > 0 && latency < 60 * GST_SECOND);
  // The sender thread counts a message after the server may already hold it.
  for (int i = 0; i < 1000 && stat(nav, "stats", "sent") < 3; ++i) g_usleep(2000);
  fail_unless(stat(nav, "stats", "sent") >= 3);
  fail_unless_equals_uint64(stat(nav, "stats", "send-errors"), 0);
  gst_harness_teardown(h);
  gst_object_unref(nav);
  g_socket_close(server, nullptr);
  g_object_unref(server);
}
GST_END_TEST;

// A view set at launch (volraynav azimuth=120 ...) is asked for at start over
// UDP as over RTSP, before any navigation; without one nothing is sent.
GST_START_TEST(test_volraynav_launch_view_is_requested_udp) {
  const guint port = free_port(G_SOCKET_TYPE_DATAGRAM);
  GSocket *server = udp_listener(port);

  GstElement *nav = gst_element_factory_make("volraynav", nullptr);
  fail_unless(nav != nullptr);
  g_object_set(nav, "port", port, "client-id", 0x4321, nullptr);
  gst_util_set_object_arg(G_OBJECT(nav), "azimuth", "120");
  gst_util_set_object_arg(G_OBJECT(nav), "elevation", "-15");
  gst_util_set_object_arg(G_OBJECT(nav), "focal-point", "<0.5, 0, -0.25>");
  GstHarness *h = gst_harness_new_with_element(nav, "sink", "src");
  gst_harness_set_src_caps_str(h, kCaps);
  gst_harness_play(h);
  FrameRequest r = receive_request(server);
  fail_unless_equals_int(r.client_id, 0x4321);
  fail_unless_equals_int(r.sequence, 1);
  fail_unless(r.flags & kRequestCamera);
  fail_unless_equals_float(r.azimuth, 120.0);
  fail_unless_equals_float(r.elevation, -15.0);
  fail_unless(r.focal == (std::array<double, 3>{0.5, 0.0, -0.25}));
  gst_harness_teardown(h);
  gst_object_unref(nav);

  // No view property: the server's view stands, nothing is sent at start.
  GstElement *quiet = gst_element_factory_make("volraynav", nullptr);
  g_object_set(quiet, "port", port, nullptr);
  GstHarness *hq = gst_harness_new_with_element(quiet, "sink", "src");
  gst_harness_set_src_caps_str(hq, kCaps);
  gst_harness_play(hq);
  g_socket_set_timeout(server, 1);
  guint8 buf[256];
  GError *err = nullptr;
  fail_unless(g_socket_receive(server, reinterpret_cast<gchar *>(buf), sizeof buf, nullptr, &err) < 0,
              "a volraynav without a view property sent a request at start");
  g_clear_error(&err);
  gst_harness_teardown(hq);
  gst_object_unref(quiet);
  g_socket_close(server, nullptr);
  g_object_unref(server);
}
GST_END_TEST;

static Suite *remote_requests_suite(void) {
  Suite *s = suite_create("remote_requests");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_request_changes_camera_udp);
  tcase_add_test(tc, test_request_changes_camera_tcp);
  tcase_add_test(tc, test_bad_udp_messages_dropped);
  tcase_add_test(tc, test_bad_tcp_streams_dropped);
  tcase_add_test(tc, test_port_in_use_is_an_error);
  tcase_add_test(tc, test_volraynav_navigation_and_latency);
  tcase_add_test(tc, test_volraynav_launch_view_is_requested_udp);
  return s;
}

GST_CHECK_MAIN(remote_requests);
