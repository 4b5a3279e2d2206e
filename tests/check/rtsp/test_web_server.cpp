// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's browser side (tools/volray-server/web_server.h) with libsoup
// clients in this process, small frames: 401 without or with wrong
// credentials (page and socket), 200 and the volume list with them, the page
// and its module served; a WebSocket session's binary messages decode with
// codec/'s Decoder, a frame request with a new azimuth changes the image and
// is echoed, two sessions get different views, a key-frame request brings a
// key frame, malformed messages are dropped and counted while the session
// goes on, and a closed socket ends its session (pipeline and registry entry
// gone); the same over https:// and wss:// with a self-signed certificate.
#include <gst/check/gstcheck.h>
#include <libsoup/soup.h>

#include <glib/gstdio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "codec/decoder.h"
#include "codec/frame_header.h"
#include "control/frame_request.h"
#include "tests/check/rtsp/server_thread.h"
#include "tools/volray-server/volray_server.h"

using balance::VolrayServer;

namespace {

const char *kUsers = "alice:wonderland\nbob:builder\n";
constexpr int kWidth = ServerThread::kWidth, kHeight = ServerThread::kHeight;

// The server with its web side on a main loop of its own thread
// (server_thread.h), users alice and bob only.
struct WebServerThread : ServerThread {
  explicit WebServerThread(bool tls = false) : ServerThread(make_options(tls)) {}
  static ServerThreadOptions make_options(bool tls) {
    ServerThreadOptions o;
    o.tls = tls;
    o.http = true;
    o.users = kUsers;
    return o;
  }
  std::string url(const std::string &path, const char *scheme = "http") const { return http_url(path, scheme); }
};

// Iterates this thread's default context until `done` or `seconds` pass.
bool iterate_until(const std::function<bool()> &done, double seconds) {
  const gint64 end = g_get_monotonic_time() + static_cast<gint64>(seconds * 1e6);
  while (!done()) {
    if (g_get_monotonic_time() > end) return false;
    g_main_context_iteration(nullptr, FALSE);
    g_usleep(1000);
  }
  return true;
}

std::string uri_with_login(const std::string &url, const char *user, const char *password) {
  if (!user) return url;
  const size_t at = url.find("://") + 3;
  return url.substr(0, at) + user + ":" + password + "@" + url.substr(at);
}

// The test's self-signed certificate.
void accept_any_certificate(SoupMessage *msg) {
  g_signal_connect(
      msg, "accept-certificate",
      G_CALLBACK(+[](SoupMessage *, GTlsCertificate *, GTlsCertificateFlags, gpointer) -> gboolean { return TRUE; }),
      nullptr);
}

// One GET; the status and the body.  With `basic`, the credentials go into
// an Authorization header at once (a wrong one gets no second try); otherwise
// into the URL, where libsoup answers the server's challenge (Digest first).
std::pair<guint, std::string> get(const std::string &url, const char *user = nullptr, const char *password = nullptr,
                                  bool basic = false) {
  SoupSession *session = soup_session_new();
  SoupMessage *msg = soup_message_new("GET", uri_with_login(url, basic ? nullptr : user, password).c_str());
  accept_any_certificate(msg);
  if (basic && user) {
    const std::string plain = std::string(user) + ":" + password;
    gchar *b64 = g_base64_encode(reinterpret_cast<const guchar *>(plain.data()), plain.size());
    soup_message_headers_replace(soup_message_get_request_headers(msg), "Authorization",
                                 (std::string("Basic ") + b64).c_str());
    g_free(b64);
  }
  GError *err = nullptr;
  GBytes *body = soup_session_send_and_read(session, msg, nullptr, &err);
  const guint status = soup_message_get_status(msg);
  if (err) {
    std::fprintf(stderr, "GET %s: %s\n", url.c_str(), err->message);
    g_error_free(err);
  }
  std::string text;
  if (body) {
    gsize n = 0;
    const auto *d = static_cast<const char *>(g_bytes_get_data(body, &n));
    text.assign(d ? d : "", n);
    g_bytes_unref(body);
  }
  g_object_unref(msg);
  g_object_unref(session);
  return {status, text};
}

// A page's socket: the frames it got, decoded.
class Viewer {
 public:
  Viewer(const std::string &url, const char *user, const char *password) {
    session_ = soup_session_new();
    SoupMessage *msg = soup_message_new("GET", uri_with_login(url, user, password).c_str());
    accept_any_certificate(msg);
    soup_session_websocket_connect_async(
        session_, msg, nullptr, nullptr, G_PRIORITY_DEFAULT, nullptr,
        [](GObject *source, GAsyncResult *res, gpointer d) {
          auto *self = static_cast<Viewer *>(d);
          GError *err = nullptr;
          self->ws_ = soup_session_websocket_connect_finish(SOUP_SESSION(source), res, &err);
          self->done_ = true;
          if (!self->ws_) {
            self->error_ = err ? err->message : "?";
            g_clear_error(&err);
            return;
          }
          g_signal_connect(self->ws_, "message", G_CALLBACK(on_message), self);
          g_signal_connect(self->ws_, "closed", G_CALLBACK(+[](SoupWebsocketConnection *, gpointer v) {
                             static_cast<Viewer *>(v)->closed_ = true;
                           }),
                           self);
        },
        this);
    g_object_unref(msg);
    iterate_until([this] { return done_; }, 10);
  }
  ~Viewer() {
    close();
    if (ws_) g_object_unref(ws_);
    g_object_unref(session_);
  }
  bool connected() const { return ws_ != nullptr; }
  const std::string &error() const { return error_; }
  void close() {
    if (ws_ && soup_websocket_connection_get_state(ws_) == SOUP_WEBSOCKET_STATE_OPEN) {
      soup_websocket_connection_close(ws_, SOUP_WEBSOCKET_CLOSE_NORMAL, nullptr);
      iterate_until([this] { return closed_; }, 5);
    }
  }
  void send_binary(const void *data, size_t size) { soup_websocket_connection_send_binary(ws_, data, size); }
  void send_text(const char *text) { soup_websocket_connection_send_text(ws_, text); }
  // A request for the whole camera at `azimuth`; returns its echo.
  uint32_t steer(double azimuth) {
    balance::FrameRequest r;
    r.client_id = client_;
    r.sequence = ++sequence_;
    r.flags = balance::kRequestCamera;
    r.azimuth = azimuth;
    const auto bytes = balance::encode_frame_request(r);
    send_binary(bytes.data(), bytes.size());
    return balance::request_echo(balance::request_tag(client_, sequence_));
  }
  // Waits for a decoded frame that `pred` accepts.
  bool wait_frame(const std::function<bool(const balance::FrameHeader &)> &pred, double seconds = 20) {
    const size_t from = headers_.size();
    return iterate_until(
        [&] {
          for (size_t i = from; i < headers_.size(); ++i)
            if (pred(headers_[i])) {
              matched_ = images_[i];
              return true;
            }
          return false;
        },
        seconds);
  }
  size_t frames() const { return headers_.size(); }
  size_t decode_errors() const { return errors_; }
  const std::vector<uint8_t> &matched() const { return matched_; }
  std::vector<uint8_t> last() const { return images_.empty() ? std::vector<uint8_t>() : images_.back(); }
  const std::vector<balance::FrameHeader> &headers() const { return headers_; }
  bool closed() const { return closed_; }
  uint32_t client_ = 0x5eed;

 private:
  static void on_message(SoupWebsocketConnection *, gint type, GBytes *message, gpointer d) {
    auto *self = static_cast<Viewer *>(d);
    if (type != SOUP_WEBSOCKET_DATA_BINARY) {
      self->texts_++;
      return;
    }
    gsize n = 0;
    const auto *data = static_cast<const uint8_t *>(g_bytes_get_data(message, &n));
    try {
      const balance::FrameHeader h = balance::parse_header(data, n);
      std::vector<uint8_t> rgba(static_cast<size_t>(h.width) * h.height * 4);
      self->decoder_.decode(data, n, rgba.data(), static_cast<size_t>(h.width) * 4);
      self->headers_.push_back(h);
      self->images_.push_back(std::move(rgba));
      if (self->images_.size() > 64) self->images_.erase(self->images_.begin());  // memory, not the count
    } catch (const std::exception &) {
      self->errors_++;
    }
  }

  SoupSession *session_ = nullptr;
  SoupWebsocketConnection *ws_ = nullptr;
  bool done_ = false, closed_ = false;
  std::string error_;
  balance::Decoder decoder_;
  std::vector<balance::FrameHeader> headers_;
  std::vector<std::vector<uint8_t>> images_;
  std::vector<uint8_t> matched_;
  size_t errors_ = 0, texts_ = 0;
  uint32_t sequence_ = 0;
};

double mean_abs_diff(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  if (a.size() != b.size() || a.empty()) return -1;
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return sum / a.size();
}

bool not_blank(const std::vector<uint8_t> &rgba) {
  for (size_t i = 0; i < rgba.size(); i += 4)
    if (rgba[i] > 8 || rgba[i + 1] > 8 || rgba[i + 2] > 8) return true;
  return false;
}

}  // namespace

GST_START_TEST(test_http_login_and_listing) {
  WebServerThread s;
  fail_unless(s.server().http_port() > 0);
  fail_unless_equals_int(get(s.url("/")).first, 401);
  fail_unless_equals_int(get(s.url("/view/lobb")).first, 401);
  fail_unless_equals_int(get(s.url("/view/lobb"), "alice", "wrong", true).first, 401);
  fail_unless_equals_int(get(s.url("/web/viewer.js"), "mallory", "evil", true).first, 401);
  fail_unless_equals_int(get(s.url("/web/viewer.js"), "alice", "wonderland", true).first, 200);  // Basic
  auto list = get(s.url("/"), "alice", "wonderland");
  fail_unless_equals_int(list.first, 200);
  fail_unless(list.second.find("href=\"/view/lobb\"") != std::string::npos, "listing: %s", list.second.c_str());
  auto page = get(s.url("/view/lobb"), "bob", "builder");  // Digest
  fail_unless_equals_int(page.first, 200);
  fail_unless(page.second.find("/web/viewer.js") != std::string::npos);
  fail_unless_equals_int(get(s.url("/view/nothing"), "bob", "builder").first, 404);
  fail_unless_equals_int(get(s.url("/web/viewer.js"), "bob", "builder").first, 200);
  fail_unless_equals_int(get(s.url("/web/.hidden"), "bob", "builder").first, 404);
  fail_unless(s.server().counters().web_refused >= 2);
}
GST_END_TEST;

GST_START_TEST(test_socket_needs_login) {
  WebServerThread s;
  {
    Viewer none(s.url("/ws/lobb", "ws"), nullptr, nullptr);
    fail_if(none.connected(), "a socket without credentials");
    Viewer wrong(s.url("/ws/lobb", "ws"), "alice", "nope");
    fail_if(wrong.connected(), "a socket with a wrong password");
  }
  fail_unless_equals_int(s.media_count(), 0);
  fail_unless_equals_int(s.server().counters().web_sessions, 0);
}
GST_END_TEST;

GST_START_TEST(test_session_frames_steering_and_end) {
  WebServerThread s;
  auto v = std::make_unique<Viewer>(s.url("/ws/lobb", "ws"), "alice", "wonderland");
  fail_unless(v->connected(), "socket: %s", v->error().c_str());
  // The first frame is a key frame of the configured size.
  fail_unless(v->wait_frame([](const balance::FrameHeader &h) { return h.key; }), "no key frame");
  fail_unless_equals_int(v->headers().front().width, kWidth);
  fail_unless_equals_int(v->headers().front().height, kHeight);
  fail_unless(v->headers().front().key);
  const uint32_t e0 = v->steer(0.0);
  fail_unless(v->wait_frame([e0](const balance::FrameHeader &h) { return h.request_echo == e0; }), "no echo");
  const std::vector<uint8_t> at0 = v->matched();
  fail_unless(not_blank(at0));
  const uint32_t e1 = v->steer(75.0);
  fail_unless(v->wait_frame([e1](const balance::FrameHeader &h) { return h.request_echo == e1; }), "no echo");
  // Let it refine, then compare with the first view.
  const size_t n = v->frames();
  fail_unless(v->wait_frame([](const balance::FrameHeader &) { return true; }));
  iterate_until([&] { return v->frames() > n + 3; }, 5);
  const double diff = mean_abs_diff(at0, v->last());
  fail_unless(diff > 2.0, "azimuth 75 looks like azimuth 0 (mean difference %g)", diff);
  fail_unless_equals_int(v->decode_errors(), 0);

  // Malformed messages: dropped and counted, and the session goes on.
  const auto before = s.server().counters();
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  v->send_binary(junk, sizeof junk);
  v->send_text("not json");
  v->send_text("{\"type\":\"dance\"}");
  fail_unless(iterate_until([&] { return s.server().counters().web_dropped >= before.web_dropped + 3; }, 5),
              "dropped %llu", static_cast<unsigned long long>(s.server().counters().web_dropped));
  fail_unless(s.server().counters().requests_refused >= before.requests_refused + 1);
  const uint32_t e2 = v->steer(150.0);
  fail_unless(v->wait_frame([e2](const balance::FrameHeader &h) { return h.request_echo == e2; }),
              "no frame after the malformed messages");

  // A key-frame request brings a key frame.
  const size_t from = v->frames();
  v->send_text("{\"type\":\"key-frame\"}");
  fail_unless(v->wait_frame([](const balance::FrameHeader &h) { return h.key; }), "no key frame on request");
  fail_unless(v->frames() > from);
  fail_unless_equals_int(v->decode_errors(), 0);

  // The socket closes: the session and its pipeline go.
  fail_unless_equals_int(s.media_count(), 1);
  v.reset();
  fail_unless(iterate_until([&] { return s.media_count() == 0; }, 10), "the session outlived its socket");
}
GST_END_TEST;

GST_START_TEST(test_two_sessions_two_views) {
  WebServerThread s;
  Viewer a(s.url("/ws/lobb", "ws"), "alice", "wonderland");
  Viewer b(s.url("/ws/lobb", "ws"), "bob", "builder");
  fail_unless(a.connected() && b.connected());
  a.client_ = 1;
  b.client_ = 2;
  const uint32_t ea = a.steer(0.0), eb = b.steer(90.0);
  fail_unless(a.wait_frame([ea](const balance::FrameHeader &h) { return h.request_echo == ea; }));
  fail_unless(b.wait_frame([eb](const balance::FrameHeader &h) { return h.request_echo == eb; }));
  // A few more frames each to refine.
  const size_t na = a.frames(), nb = b.frames();
  iterate_until([&] { return a.frames() > na + 3 && b.frames() > nb + 3; }, 10);
  const double diff = mean_abs_diff(a.last(), b.last());
  fail_unless(diff > 2.0, "two sessions, one view (mean difference %g)", diff);
  // Only a's requests moved a: its frames echo its own requests only.
  for (const auto &h : a.headers()) fail_if(h.request_echo == eb);
  for (const auto &h : b.headers()) fail_if(h.request_echo == ea);
  fail_unless_equals_int(s.media_count(), 2);
  a.close();
  fail_unless(iterate_until([&] { return s.media_count() == 1; }, 10));
  const size_t nb2 = b.frames();
  fail_unless(iterate_until([&] { return b.frames() > nb2; }, 10), "b stopped with a");
}
GST_END_TEST;

GST_START_TEST(test_connect_cycles) {
  // Sessions that open and close at once end cleanly: nothing hangs, nothing stays.
  WebServerThread s;
  for (int i = 0; i < 6; ++i) {
    Viewer v(s.url("/ws/lobb", "ws"), "alice", "wonderland");
    fail_unless(v.connected());
    if (i % 2) v.wait_frame([](const balance::FrameHeader &) { return true; });
  }
  fail_unless(iterate_until([&] { return s.media_count() == 0; }, 10));
  fail_unless_equals_int(s.server().counters().web_sessions, 6);
}
GST_END_TEST;

GST_START_TEST(test_tls) {
  if (std::system("command -v openssl >/dev/null 2>&1") != 0) {
    GST_INFO("no openssl: skipped");
    return;
  }
  WebServerThread s(true);
  fail_unless(s.server().tls());
  fail_unless_equals_int(get(s.url("/", "https")).first, 401);
  fail_unless_equals_int(get(s.url("/", "https"), "alice", "wonderland", true).first, 200);
  fail_unless_equals_int(get(s.url("/")).first, 0);  // plain HTTP to the TLS port: no answer
  Viewer v(s.url("/ws/lobb", "wss"), "alice", "wonderland");
  fail_unless(v.connected(), "wss: %s", v.error().c_str());
  const uint32_t e = v.steer(40.0);
  fail_unless(v.wait_frame([e](const balance::FrameHeader &h) { return h.request_echo == e; }), "no frame over wss");
}
GST_END_TEST;

static Suite *web_server_suite() {
  Suite *s = suite_create("web_server");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_http_login_and_listing);
  tcase_add_test(tc, test_socket_needs_login);
  tcase_add_test(tc, test_session_frames_steering_and_end);
  tcase_add_test(tc, test_two_sessions_two_views);
  tcase_add_test(tc, test_connect_cycles);
  tcase_add_test(tc, test_tls);
  return s;
}

GST_CHECK_MAIN(web_server);
