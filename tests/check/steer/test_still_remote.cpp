// SPDX-License-Identifier: LGPL-2.1-or-later
// A remote still view over TCP becomes exact: the server (volraysrc with a
// request port ! balanceenc ! rtpbalancepay ! rtpstreampay ! tcpserversink,
// the project's TCP path) and a client pipeline (tcpclientsrc ! ... !
// balancedec ! volraynav) on loopback.  volraynav asks for the still view,
// and later for the same view again under new request ids; the decoded image
// ends equal to the direct level-7 render bit for bit and stays exact across
// the re-sent requests, each of which volraynav counts answered once, however
// many refinement frames carry its echo.  Waits are on frame counts and
// statistics, bounded.
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

#include <string>
#include <vector>

#include "tests/check/remote/remote_util.h"
#include "tests/check/steer/still_util.h"

using namespace still_test;

namespace {

const char *kStreamCaps =
    "application/x-rtp-stream,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,"
    "payload=(int)96";

GstElement *launch(const std::string &desc) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  fail_unless(gst_element_set_state(p, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  return p;
}

void fail_on_error(GstElement *pipe, const char *which) {
  GstBus *bus = gst_element_get_bus(pipe);
  if (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    fail("%s error: %s", which, e->message);
  }
  gst_object_unref(bus);
}

struct Session {
  GstElement *server = nullptr, *client = nullptr, *enc = nullptr, *ts = nullptr, *nav = nullptr;
  Capture coded, decoded;

  size_t decoded_count() {
    std::lock_guard<std::mutex> guard(decoded.lock);
    return decoded.frames.size();
  }
  // Waits (polling, at most `limit_s`) until `done()`.
  template <typename Done>
  bool wait(double limit_s, Done done) {
    const gint64 end = g_get_monotonic_time() + static_cast<gint64>(limit_s * 1e6);
    while (g_get_monotonic_time() < end) {
      fail_on_error(server, "server");
      fail_on_error(client, "client");
      if (done()) return true;
      g_usleep(20 * 1000);
    }
    return false;
  }
};

}  // namespace

GST_START_TEST(test_remote_still_view_exact_over_tcp) {
  const std::vector<uint8_t> ref = direct_render();  // azimuth 30, elevation 20
  const guint request_port = free_port(G_SOCKET_TYPE_DATAGRAM);
  Session s;
  // The server starts at another view: the still view is the client's request.
  s.server = launch(
      "volraysrc name=src is-live=true dataset-size=16 azimuth=100 elevation=0 request-address=127.0.0.1 "
      "request-port=" +
      std::to_string(request_port) + kCaps +
      " ! balanceenc name=enc latency=150 bandwidth=20000 ! rtpbalancepay pt=96 mtu=1400 ! rtpstreampay "
      "! tcpserversink name=ts host=127.0.0.1 port=0 sync=false async=false sync-method=next-keyframe");
  s.enc = gst_bin_get_by_name(GST_BIN(s.server), "enc");
  s.ts = gst_bin_get_by_name(GST_BIN(s.server), "ts");
  // The client joins at a key frame (sync-method=next-keyframe), which
  // balanceenc sends when the tcp-sink reports the client: no key-int-max,
  // whose key frames would restart the lossless frames.
  g_object_set(s.enc, "tcp-sink", s.ts, nullptr);
  add_probe(s.server, "enc", "src", grab_coded, &s.coded);
  int port = 0;
  for (int i = 0; i < 500 && port <= 0; ++i) {
    g_object_get(s.ts, "current-port", &port, nullptr);
    if (port <= 0) g_usleep(10000);
  }
  fail_unless(port > 0, "tcpserversink does not listen");
  s.client = launch("tcpclientsrc host=127.0.0.1 port=" + std::to_string(port) + " ! " + kStreamCaps +
                    " ! rtpstreamdepay ! rtpbalancedepay ! balancedec name=dec ! volraynav name=nav protocol=udp "
                    "host=127.0.0.1 port=" +
                    std::to_string(request_port) + " azimuth=30 elevation=20 ! fakesink sync=false async=false");
  s.nav = gst_bin_get_by_name(GST_BIN(s.client), "nav");
  add_probe(s.client, "dec", "src", grab_decoded, &s.decoded);

  // volraynav's first request (the view of its properties) turns the camera;
  // the still view then converges.
  // Frames without an echo (the client may join before its first request is
  // answered) show the server's own view.
  auto exact_answer = [&s] {
    std::lock_guard<std::mutex> guard(s.decoded.lock);
    for (size_t i = 0; i < s.decoded.exact.size(); ++i)
      if (s.decoded.exact[i] && s.decoded.echo[i] != 0) return true;
    return false;
  };
  fail_unless(s.wait(60, exact_answer), "never exact: %zu frames decoded, %u lossless of %u coded", s.decoded_count(),
              s.coded.lossless, s.coded.coded);

  // The same view asked for again, twice, under new request ids (volraynav
  // sends a request whenever its camera is set): each is answered, by a
  // frame that is still exact.
  for (int k = 0; k < 2; ++k) {
    const guint64 answered = stat(s.nav, "stats", "answered");
    g_object_set(s.nav, "azimuth", 30.0, nullptr);
    fail_unless(s.wait(30, [&] { return stat(s.nav, "stats", "answered") > answered; }), "re-sent view not answered");
    const size_t after = s.decoded_count();
    fail_unless(s.wait(30, [&] { return s.decoded_count() >= after + 3; }));
  }

  gst_element_set_state(s.client, GST_STATE_NULL);
  gst_element_set_state(s.server, GST_STATE_NULL);
  std::lock_guard<std::mutex> guard(s.decoded.lock);
  const size_t n = s.decoded.frames.size();
  size_t first_exact = n;
  guint echoes = 0;
  for (size_t i = 0; i < n; ++i) {
    if (s.decoded.echo[i] == 0) continue;  // the server's own view, before the first answer
    if (s.decoded.exact[i])
      fail_unless(s.decoded.frames[i] == ref, "frame %zu marked exact differs from the render", i);
    if (s.decoded.exact[i] && first_exact == n) first_exact = i;
    // Once exact, the re-sent requests keep it exact: they refine on, never start again.
    if (i > first_exact) fail_unless(s.decoded.exact[i], "frame %zu after the first exact one is not", i);
    echoes += s.decoded.echo[i] != (i > 0 ? s.decoded.echo[i - 1] : 0u);
  }
  fail_unless(s.decoded.frames.back() == ref);
  fail_unless(s.coded.lossless > 0);
  // Every frame carries the echo of the request it answers; volraynav counted
  // each request once (three: the first and the two re-sent), not every
  // refinement frame that carries its echo.
  const guint64 answered = stat(s.nav, "stats", "answered");
  fail_unless_equals_uint64(answered, 3);
  fail_unless_equals_int(echoes, 3);
  fail_unless(n > 3 * answered, "%zu frames", n);

  gst_object_unref(s.nav);
  gst_object_unref(s.ts);
  gst_object_unref(s.enc);
  gst_object_unref(s.client);
  gst_object_unref(s.server);
}
GST_END_TEST;

static Suite *still_remote_suite() {
  Suite *s = suite_create("still_remote");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 180);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_remote_still_view_exact_over_tcp);
  return s;
}

GST_CHECK_MAIN(still_remote);
