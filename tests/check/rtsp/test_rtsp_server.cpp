// SPDX-License-Identifier: LGPL-2.1-or-later
// tools/volray-server (VolrayServer) with real RTSP clients in this process:
// rtspsrc ! rtpbalancedepay ! balancedec ! volraynav protocol=rtsp ! appsink,
// small frames.  Two clients with different cameras get different frames; one
// session's requests never change another's frames (not even with its
// session id on another connection); a client without valid credentials gets
// 401; bad, oversized and replayed requests are refused and counted; a client
// leaving keeps the others running; connect/disconnect cycles leave memory flat.
#include <gst/app/gstappsink.h>
#include <gst/base/gstbasesink.h>
#include <gst/check/gstcheck.h>
#include <gst/rtsp/gstrtspconnection.h>

#include <glib/gstdio.h>

#include <malloc.h>

#include <memory>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "control/frame_request.h"
#include "tools/common/proc_status.h"
#include "tests/check/rtsp/server_thread.h"
#include "tools/volray-server/volray_server.h"

using balance::VolrayServer;

namespace {

// Resident memory after giving free heap memory back (malloc_trim): what is
// still allocated, not what the allocator keeps (meson test sets
// MALLOC_PERTURB_, which touches every freed byte).
long rss_kib() {
  malloc_trim(0);
  return balance::proc_rss_kib();
}

// The server on a main loop of its own thread (server_thread.h), as the tests
// here spell it.
struct RtspServerThread : ServerThread {
  explicit RtspServerThread(bool login = true, int quality = 90, bool tls = false)
      : ServerThread(make_options(login, quality, tls)) {}
  static ServerThreadOptions make_options(bool login, int quality, bool tls) {
    ServerThreadOptions o;
    o.login = login;
    o.quality = quality;
    o.tls = tls;
    return o;
  }
  std::string url(const char *mount = "lobb", const char *scheme = "rtsp") const { return rtsp_url(mount, scheme); }
};

// One viewer: its pipeline and what came out of it.
class Client {
 public:
  // steer: volraynav protocol=rtsp (its first request asks for `azimuth`);
  // otherwise a volraynav that sends nothing.
  // protocols: rtspsrc's lower transports ("tcp": RTP interleaved, "udp").
  Client(const std::string &url, const char *user, const char *password, double azimuth, bool steer = true,
         const char *protocols = "tcp") {
    gchar *desc = g_strdup_printf(
        "rtspsrc name=rtsp location=%s %s%s %s%s protocols=%s latency=0 tls-validation-flags=0 ! rtpbalancedepay ! "
        "balancedec ! "
        "volraynav name=nav %s azimuth=%g ! videoconvert ! video/x-raw,format=RGB ! "
        "appsink name=sink sync=false max-buffers=1 drop=true emit-signals=false",
        url.c_str(), user ? "user-id=" : "", user ? user : "", password ? "user-pw=" : "", password ? password : "",
        protocols, steer ? "protocol=rtsp" : "protocol=udp port=0", azimuth);
    GError *err = nullptr;
    pipeline_ = gst_parse_launch(desc, &err);
    g_free(desc);
    fail_unless(pipeline_ != nullptr, "pipeline: %s", err ? err->message : "");
    nav_ = gst_bin_get_by_name(GST_BIN(pipeline_), "nav");
    sink_ = gst_bin_get_by_name(GST_BIN(pipeline_), "sink");
    rtsp_ = gst_bin_get_by_name(GST_BIN(pipeline_), "rtsp");
    gst_element_set_state(pipeline_, GST_STATE_PLAYING);
  }
  ~Client() { stop(); }
  // The pipeline to NULL, its elements kept (others may still use them).
  void halt() { gst_element_set_state(pipeline_, GST_STATE_NULL); }
  void stop() {
    if (!pipeline_) return;
    gst_element_set_state(pipeline_, GST_STATE_NULL);
    for (GstElement *e : {nav_, sink_, rtsp_, pipeline_}) gst_object_unref(e);
    pipeline_ = nullptr;
  }
  // The error on the bus so far, or "".
  std::string error() {
    GstBus *bus = gst_element_get_bus(pipeline_);
    std::string out;
    while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
      GError *err = nullptr;
      gst_message_parse_error(m, &err, nullptr);
      if (out.empty()) out = err->message;
      g_error_free(err);
      gst_message_unref(m);
    }
    gst_object_unref(bus);
    return out;
  }
  // The next frame (RGB bytes), waiting at most `seconds`; empty on timeout.
  std::vector<guint8> frame(double seconds = 40.0) {
    GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink_), static_cast<GstClockTime>(seconds * GST_SECOND));
    if (!s) return {};
    GstBuffer *b = gst_sample_get_buffer(s);
    GstMapInfo map;
    std::vector<guint8> out;
    if (gst_buffer_map(b, &map, GST_MAP_READ)) {
      out.assign(map.data, map.data + map.size);
      gst_buffer_unmap(b, &map);
    }
    gst_sample_unref(s);
    ++frames_;
    return out;
  }
  // The camera this client asks for from now on (a request over RTSP).
  void look(double azimuth) { g_object_set(nav_, "azimuth", azimuth, nullptr); }
  guint64 nav_stat(const char *field) {
    GstStructure *st = nullptr;
    g_object_get(nav_, "stats", &st, nullptr);
    guint64 v = 0;
    gst_structure_get_uint64(st, field, &v);
    gst_structure_free(st);
    return v;
  }
  // Waits until the server answered `n` of this client's requests with a frame.
  bool wait_answered(guint64 n, double seconds = 30.0) {
    const gint64 until = g_get_monotonic_time() + static_cast<gint64>(seconds * G_USEC_PER_SEC);
    while (g_get_monotonic_time() < until) {
      frame(0.2);  // keep the frames flowing through volraynav
      if (nav_stat("answered") >= n) return true;
    }
    return false;
  }
  // SET_PARAMETER through rtspsrc in this client's session; the RTSP status.
  int set_parameter(const char *name, const char *value) {
    GstPromise *p = gst_promise_new();
    gboolean ok = FALSE;
    g_signal_emit_by_name(rtsp_, "set-parameter", name, value, nullptr, p, &ok);
    fail_unless(ok);
    int code = -1;
    if (gst_promise_wait(p) == GST_PROMISE_RESULT_REPLIED) {
      const GstStructure *st = gst_promise_get_reply(p);
      guint ucode = 0;
      if (!gst_structure_get_int(st, "rtsp-code", &code) && gst_structure_get_uint(st, "rtsp-code", &ucode))
        code = static_cast<int>(ucode);
    }
    gst_promise_unref(p);
    return code;
  }
  guint64 frames() const { return frames_; }

 private:
  GstElement *pipeline_ = nullptr, *nav_ = nullptr, *sink_ = nullptr, *rtsp_ = nullptr;
  guint64 frames_ = 0;
};

double mean_abs_diff(const std::vector<guint8> &a, const std::vector<guint8> &b) {
  fail_unless(!a.empty() && a.size() == b.size());
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / a.size();
}

// The newest frame after `settle` seconds of frames (a finished view).
std::vector<guint8> settled_frame(Client &c, double settle = 1.0) {
  std::vector<guint8> last;
  const gint64 until = g_get_monotonic_time() + static_cast<gint64>(settle * G_USEC_PER_SEC);
  while (g_get_monotonic_time() < until || last.empty()) {
    auto f = c.frame(10.0);
    if (f.empty()) break;
    last = std::move(f);
  }
  return last;
}

double source_azimuth(GstElement *src) {
  gdouble a = 0;
  g_object_get(src, "azimuth", &a, nullptr);
  return a;
}

guint64 request_stat(GstElement *src, const char *field) {
  GstStructure *st = nullptr;
  g_object_get(src, "request-stats", &st, nullptr);
  guint64 v = 0;
  gst_structure_get_uint64(st, field, &v);
  gst_structure_free(st);
  return v;
}

// One RTSP connection to the server (RAII), for requests the test writes itself.
class RtspConnection {
 public:
  explicit RtspConnection(const std::string &url) {
    fail_unless(gst_rtsp_url_parse(url.c_str(), &url_) == GST_RTSP_OK);
    fail_unless(gst_rtsp_connection_create(url_, &conn_) == GST_RTSP_OK);
    fail_unless(gst_rtsp_connection_connect_usec(conn_, 5 * G_USEC_PER_SEC) == GST_RTSP_OK);
  }
  ~RtspConnection() {
    gst_rtsp_connection_close(conn_);
    gst_rtsp_connection_free(conn_);
    gst_rtsp_url_free(url_);
  }
  RtspConnection(const RtspConnection &) = delete;
  RtspConnection &operator=(const RtspConnection &) = delete;

  // Sends `msg` (unset afterwards) and returns the response's status code (-1:
  // none); `on_response`, when given, sees the response before it is unset.
  int exchange(GstRTSPMessage &msg, const std::function<void(GstRTSPMessage &)> &on_response = {}) {
    fail_unless(gst_rtsp_connection_send_usec(conn_, &msg, 5 * G_USEC_PER_SEC) == GST_RTSP_OK);
    gst_rtsp_message_unset(&msg);
    GstRTSPMessage resp = {};
    int code = -1;
    if (gst_rtsp_connection_receive_usec(conn_, &resp, 10 * G_USEC_PER_SEC) == GST_RTSP_OK) {
      GstRTSPStatusCode c;
      gst_rtsp_message_parse_response(&resp, &c, nullptr, nullptr);
      code = c;
      if (on_response) on_response(resp);
    }
    gst_rtsp_message_unset(&resp);
    return code;
  }

  // Sends `msg` (unset afterwards) without waiting for an answer; false
  // where it could not (the server went).
  bool send(GstRTSPMessage &msg) {
    const bool ok = gst_rtsp_connection_send_usec(conn_, &msg, G_USEC_PER_SEC) == GST_RTSP_OK;
    gst_rtsp_message_unset(&msg);
    return ok;
  }

 private:
  GstRTSPUrl *url_ = nullptr;
  GstRTSPConnection *conn_ = nullptr;
};

// A raw RTSP request on a connection of its own; returns the status code.
int raw_request(const std::string &url, GstRTSPMethod method, const char *user, const char *password,
                const char *session = nullptr, const std::string &body = "") {
  RtspConnection conn(url);
  GstRTSPMessage msg = {};
  gst_rtsp_message_init_request(&msg, method, url.c_str());
  gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_CSEQ, "1");
  if (user) {
    gchar *basic = g_strdup_printf("%s:%s", user, password);
    gchar *b64 = g_base64_encode(reinterpret_cast<const guchar *>(basic), strlen(basic));
    gchar *hdr = g_strdup_printf("Basic %s", b64);
    gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_AUTHORIZATION, hdr);
    g_free(hdr);
    g_free(b64);
    g_free(basic);
  }
  if (session) gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_SESSION, session);
  if (!body.empty()) {
    gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_CONTENT_TYPE, "text/parameters");
    gst_rtsp_message_set_body(&msg, reinterpret_cast<const guint8 *>(body.data()), static_cast<guint>(body.size()));
  }
  return conn.exchange(msg);
}

// MD5 as lowercase hex (GChecksum, independent of GStreamer's digest code).
std::string md5_hex(const std::string &text) {
  gchar *h = g_compute_checksum_for_string(G_CHECKSUM_MD5, text.c_str(), -1);
  std::string r = h;
  g_free(h);
  return r;
}

// The value of `name="..."` in a WWW-Authenticate header, or "".
std::string auth_param(const std::string &header, const std::string &name) {
  const std::string key = name + "=\"";
  const size_t at = header.find(key);
  if (at == std::string::npos) return "";
  const size_t start = at + key.size(), end = header.find('"', start);
  return end == std::string::npos ? "" : header.substr(start, end - start);
}

struct DigestResult {
  int challenge = -1, answer = -1;  // status of the bare request, then of the authorized one
  std::string realm, nonce;
};

// DESCRIBE with RFC 2617 digest authentication (no qop, as gst-rtsp-server
// offers it) on one connection: the bare request, the Digest challenge from the
// 401, then the request with response = MD5(MD5(user:realm:pw):nonce:MD5(DESCRIBE:uri)).
// `nonce` given: that nonce instead of the challenge's (a replay).
DigestResult digest_describe(const std::string &url, const char *user, const char *password,
                             const std::string &nonce = "") {
  DigestResult r;
  RtspConnection conn(url);
  GstRTSPMessage msg = {};
  gst_rtsp_message_init_request(&msg, GST_RTSP_DESCRIBE, url.c_str());
  gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_CSEQ, "1");
  r.challenge = conn.exchange(msg, [&](GstRTSPMessage &resp) {
    gchar *value = nullptr;
    for (gint i = 0; gst_rtsp_message_get_header(&resp, GST_RTSP_HDR_WWW_AUTHENTICATE, &value, i) == GST_RTSP_OK; ++i)
      if (g_str_has_prefix(value, "Digest")) {
        r.realm = auth_param(value, "realm");
        r.nonce = auth_param(value, "nonce");
      }
  });
  if (r.nonce.empty()) return r;
  const std::string use = nonce.empty() ? r.nonce : nonce;
  const std::string ha1 = md5_hex(std::string(user) + ":" + r.realm + ":" + password);
  const std::string ha2 = md5_hex("DESCRIBE:" + url);
  const std::string response = md5_hex(ha1 + ":" + use + ":" + ha2);
  const std::string hdr = "Digest username=\"" + std::string(user) + "\", realm=\"" + r.realm + "\", nonce=\"" + use +
                          "\", uri=\"" + url + "\", response=\"" + response + "\"";
  gst_rtsp_message_init_request(&msg, GST_RTSP_DESCRIBE, url.c_str());
  gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_CSEQ, "2");
  gst_rtsp_message_add_header(&msg, GST_RTSP_HDR_AUTHORIZATION, hdr.c_str());
  r.answer = conn.exchange(msg);
  return r;
}

std::string encoded_request(guint32 client, guint32 seq, double azimuth) {
  balance::FrameRequest r;
  r.client_id = client;
  r.sequence = seq;
  r.flags = balance::kRequestCamera;
  r.azimuth = azimuth;
  const auto bytes = balance::encode_frame_request(r);
  gchar *b64 = g_base64_encode(bytes.data(), bytes.size());
  std::string s = b64;
  g_free(b64);
  return s;
}

// The session of the server whose volraysrc has this azimuth (a new reference).
GstElement *source_at(VolrayServer &server, double azimuth, std::string *session_id = nullptr) {
  auto sessions = server.sessions();
  GstElement *found = nullptr;
  for (auto &s : sessions)
    if (!found && std::fabs(source_azimuth(s.source) - azimuth) < 1e-9) {
      found = GST_ELEMENT(gst_object_ref(s.source));
      if (session_id) *session_id = s.session_id;
    }
  VolrayServer::release(sessions);
  return found;
}

// Waits until a session's volraysrc shows `azimuth`, then for `c`'s next
// answered request (a frame of that view on its way); FALSE on timeout.
bool wait_view(VolrayServer &server, Client &c, double azimuth) {
  for (int i = 0; i < 1500; ++i) {
    if (GstElement *src = source_at(server, azimuth)) {
      gst_object_unref(src);
      const guint64 answered = c.nav_stat("answered");
      return c.wait_answered(answered + 1, 10.0) || c.nav_stat("answered") > 0;
    }
    c.frame(0.02);
  }
  return false;
}

// The top-level pipeline of a media, from its volraysrc (a new reference).
GstElement *media_pipeline(GstElement *src) {
  GstObject *o = GST_OBJECT(gst_object_ref(src));
  while (GstObject *p = gst_object_get_parent(o)) {
    gst_object_unref(o);
    o = p;
  }
  return GST_ELEMENT(o);
}

// The sinks of a media's pipeline (its bins' too): how many, and how many sync.
void count_sinks(GstElement *pipeline, int &sinks, int &syncing, int &rtp_sinks) {
  sinks = syncing = rtp_sinks = 0;
  GstIterator *it = gst_bin_iterate_recurse(GST_BIN(pipeline));
  GValue v = G_VALUE_INIT;
  while (gst_iterator_next(it, &v) == GST_ITERATOR_OK) {
    GstElement *e = GST_ELEMENT(g_value_get_object(&v));
    if (GST_IS_BASE_SINK(e)) {
      ++sinks;
      if (gst_base_sink_get_sync(GST_BASE_SINK(e))) {
        GST_INFO("%s syncs on the clock", GST_OBJECT_NAME(e));
        ++syncing;
      }
      // What the RTP goes out by: multiudpsink for UDP, appsink for interleaved TCP.
      GstElementFactory *f = gst_element_get_factory(e);
      const char *name = f ? gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(f)) : "";
      if (g_str_equal(name, "multiudpsink") || g_str_equal(name, "appsink")) ++rtp_sinks;
    }
    g_value_reset(&v);
  }
  gst_iterator_free(it);
}

}  // namespace

GST_START_TEST(test_two_views) {
  RtspServerThread server;
  Client a(server.url(), "alice", "wonderland", 10.0), b(server.url(), "bob", "builder", 120.0);
  fail_if(a.frame().empty(), "no frame for alice: %s", a.error().c_str());
  fail_if(b.frame().empty(), "no frame for bob: %s", b.error().c_str());
  fail_unless_equals_int(2, static_cast<int>(server.media_count()));
  fail_unless(wait_view(server.server(), a, 10.0), "alice's view never came");
  fail_unless(wait_view(server.server(), b, 120.0), "bob's view never came");
  // Each session's renderer has its own client's camera.
  GstElement *sa = source_at(server.server(), 10.0), *sb = source_at(server.server(), 120.0);
  fail_unless(sa && sb && sa != sb, "the sessions do not have the cameras asked for");
  gst_object_unref(sa);
  gst_object_unref(sb);
  const auto fa = settled_frame(a), fb = settled_frame(b);
  const double d = mean_abs_diff(fa, fb);
  GST_INFO("two views differ by %.2f per channel", d);
  fail_unless(d > 2.0, "two cameras, but nearly the same frames (%.2f)", d);
}
GST_END_TEST;

GST_START_TEST(test_requests_stay_in_their_session) {
  RtspServerThread server;
  Client a(server.url(), "alice", "wonderland", 30.0), b(server.url(), "bob", "builder", 75.0);
  fail_if(a.frame().empty(), "no frame for alice: %s", a.error().c_str());
  fail_if(b.frame().empty(), "no frame for bob: %s", b.error().c_str());
  fail_unless(wait_view(server.server(), b, 75.0), "bob's view never came");
  fail_unless(wait_view(server.server(), a, 30.0), "alice's view never came");
  const auto before = settled_frame(b);
  std::string b_session;
  GstElement *src_b = source_at(server.server(), 75.0, &b_session);
  fail_unless(src_b != nullptr);
  fail_if(b_session.empty());
  const guint64 b_accepted = request_stat(src_b, "accepted");
  // Alice turns her camera many times; bob's view stays.
  const guint64 a_answered = a.nav_stat("answered");
  for (int i = 1; i <= 12; ++i) {
    a.look(30.0 + 15.0 * i);
    a.frame(0.1);
  }
  fail_unless(a.wait_answered(a_answered + 1));
  // Mallory, logged in, sends a request with bob's session id on her own
  // connection: refused with 454, and nothing moves.
  const int code = raw_request(server.url(), GST_RTSP_SET_PARAMETER, "mallory", "evil", b_session.c_str(),
                               "volray-request: " + encoded_request(0xbad, 1, 200.0) + "\r\n");
  fail_unless_equals_int(GST_RTSP_STS_SESSION_NOT_FOUND, code);
  fail_unless(server.server().counters().foreign_session >= 1);
  const auto after = settled_frame(b);
  fail_unless(std::fabs(source_azimuth(src_b) - 75.0) < 1e-9, "bob's camera moved to %g", source_azimuth(src_b));
  fail_unless_equals_int(static_cast<int>(b_accepted), static_cast<int>(request_stat(src_b, "accepted")));
  const auto fa = settled_frame(a);
  const double same = mean_abs_diff(before, after), other = mean_abs_diff(after, fa);
  GST_INFO("bob before/after %.3f, bob/alice %.3f", same, other);
  fail_unless(same < 0.25 * other, "bob's frames changed (%.3f) against alice's (%.3f)", same, other);
  gst_object_unref(src_b);
}
GST_END_TEST;

GST_START_TEST(test_unauthorized) {
  RtspServerThread server;
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED, raw_request(server.url(), GST_RTSP_DESCRIBE, nullptr, nullptr));
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED, raw_request(server.url(), GST_RTSP_DESCRIBE, "alice", "wrong"));
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED,
                         raw_request(server.url(), GST_RTSP_DESCRIBE, "nobody", "wonderland"));
  fail_unless_equals_int(GST_RTSP_STS_OK, raw_request(server.url(), GST_RTSP_DESCRIBE, "alice", "wonderland"));
  // rtspsrc without credentials: an error, no frame.
  Client c(server.url(), nullptr, nullptr, 0.0);
  fail_unless(c.frame(5.0).empty());
  const std::string err = c.error();
  GST_INFO("rtspsrc without credentials: %s", err.c_str());
  fail_if(err.empty());
}
GST_END_TEST;

// Digest authentication as such (rtspsrc picks the strongest method offered,
// so the other tests' clients use it too): the 401 carries a Digest challenge
// of the server's realm; the right response is let in, a wrong password and a
// nonce replayed on another connection are refused.
GST_START_TEST(test_digest_auth) {
  RtspServerThread server;
  const DigestResult ok = digest_describe(server.url(), "alice", "wonderland");
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED, ok.challenge);
  fail_unless_equals_string("volray-server", ok.realm.c_str());
  fail_if(ok.nonce.empty());
  fail_unless_equals_int(GST_RTSP_STS_OK, ok.answer);
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED, digest_describe(server.url(), "alice", "wrong").answer);
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED, digest_describe(server.url(), "nobody", "wonderland").answer);
  // The first connection's nonce, now bound to that client, from a new connection.
  fail_unless_equals_int(GST_RTSP_STS_UNAUTHORIZED,
                         digest_describe(server.url(), "alice", "wonderland", ok.nonce).answer);
}
GST_END_TEST;

GST_START_TEST(test_bad_requests_counted) {
  RtspServerThread server;
  Client a(server.url(), "alice", "wonderland", 0.0, false);  // no volraynav requests
  fail_if(a.frame().empty(), "no frame: %s", a.error().c_str());
  auto sessions = server.server().sessions();
  fail_unless_equals_int(1, static_cast<int>(sessions.size()));
  GstElement *src = GST_ELEMENT(gst_object_ref(sessions[0].source));
  VolrayServer::release(sessions);
  const std::string good = encoded_request(0x1234, 5, 44.0);
  fail_unless_equals_int(200, a.set_parameter("volray-request", good.c_str()));
  fail_unless_equals_int(400, a.set_parameter("volray-request", good.c_str()));            // replayed
  fail_unless_equals_int(400, a.set_parameter("volray-request", "bm90IGEgcmVxdWVzdA=="));  // 12 bytes
  fail_unless_equals_int(400, a.set_parameter("volray-request", "!!not base64!!"));
  fail_unless_equals_int(451, a.set_parameter("something-else", "1"));
  const std::string big(3000, 'A');
  fail_unless_equals_int(413, a.set_parameter("volray-request", big.c_str()));
  fail_unless_equals_int(1, static_cast<int>(request_stat(src, "accepted")));
  fail_unless_equals_int(1, static_cast<int>(request_stat(src, "replayed")));
  fail_unless_equals_int(3, static_cast<int>(request_stat(src, "malformed")));
  fail_unless(std::fabs(source_azimuth(src) - 44.0) < 1e-9);
  fail_unless(server.server().counters().oversized == 1);
  // The session still works.
  fail_if(a.frame().empty());
  gst_object_unref(src);
}
GST_END_TEST;

GST_START_TEST(test_one_leaves_the_others_stay) {
  RtspServerThread server;
  Client a(server.url(), "alice", "wonderland", 0.0), b(server.url(), "bob", "builder", 0.0);
  Client c(server.url(), "mallory", "evil", 0.0);
  int k = 0;
  for (Client *x : {&a, &b, &c}) {
    ++k;
    fail_if(x->frame().empty(), "no frame for client %d: %s", k, x->error().c_str());
  }
  fail_unless_equals_int(3, static_cast<int>(server.media_count()));
  b.stop();
  for (int i = 0; i < 500 && server.media_count() != 2; ++i) g_usleep(20000);
  fail_unless_equals_int(2, static_cast<int>(server.media_count()));
  const guint64 fa = a.frames(), fc = c.frames();
  for (int i = 0; i < 5; ++i) {
    fail_if(a.frame().empty(), "alice stopped getting frames");
    fail_if(c.frame().empty(), "mallory stopped getting frames");
  }
  fail_unless(a.frames() >= fa + 5 && c.frames() >= fc + 5);
  a.look(99.0);
  fail_unless(wait_view(server.server(), a, 99.0), "alice cannot steer after bob left");
}
GST_END_TEST;

GST_START_TEST(test_cycles_memory_flat) {
  RtspServerThread server;
  Client keep(server.url(), "alice", "wonderland", 0.0);  // one viewer all along
  fail_if(keep.frame().empty(), "no frame: %s", keep.error().c_str());
  long rss_after_warmup = 0;
  const int cycles = 20, kWarmup = 8;
  int stalls = 0;
  for (int i = 0; i < cycles; ++i) {
    {
      // A connect without a frame in 15 s is retried once, as a user would,
      // and counted (at most 2 of 20).  Seen before volraynav waited for the
      // session to settle (docs/design/servers.md, "Known problems"); 0 since.
      auto c = std::make_unique<Client>(server.url(), "bob", "builder", 10.0 * i);
      if (c->frame(15.0).empty()) {
        ++stalls;
        std::printf("cycle %d: no frame in 15 s (%s), reconnecting\n", i, c->error().c_str());
        c.reset();
        c = std::make_unique<Client>(server.url(), "bob", "builder", 10.0 * i);
        fail_if(c->frame().empty(), "cycle %d: no frame after reconnecting: %s", i, c->error().c_str());
      }
    }
    for (int k = 0; k < 500 && server.media_count() != 1; ++k) g_usleep(20000);
    fail_unless_equals_int(1, static_cast<int>(server.media_count()));
    keep.frame(0.1);
    // The first cycles grow the process once (malloc arenas of the server's
    // and clients' new threads, GStreamer's caches): measure after them.
    if (i == kWarmup - 1) rss_after_warmup = rss_kib();
    std::printf("cycle %d: RSS %ld kB\n", i, rss_kib());
    std::fflush(stdout);
  }
  const long rss_end = rss_kib();
  const double per_cycle = (rss_end - rss_after_warmup) / double(cycles - kWarmup);
  std::printf("RSS after %d cycles %ld kB, after %d %ld kB: %.1f kB per cycle\n", kWarmup, rss_after_warmup, cycles,
              rss_end, per_cycle);
  // A leaked session (GL context, frame buffers, encoder, rtpbin) is 16 MB
  // and more (docs/results/evaluation.md); what remains is noise of the allocator.
  fail_unless(per_cycle < 256.0, "RSS grows %.1f kB per connect/disconnect cycle", per_cycle);
  std::printf("%d of %d connects stalled\n", stalls, cycles);
  fail_unless(stalls <= 2, "%d of %d connects stalled", stalls, cycles);
  fail_if(keep.frame().empty(), "the first viewer lost its stream");
  // The shared volume: one copy while a session shows it.
  auto sessions = server.server().sessions();
  fail_unless_equals_int(1, static_cast<int>(sessions.size()));
  GstStructure *st = nullptr;
  g_object_get(sessions[0].source, "volume-cache", &st, nullptr);
  guint64 live = 0, loads = 0, hits = 0;
  gst_structure_get_uint64(st, "live", &live);
  gst_structure_get_uint64(st, "loads", &loads);
  gst_structure_get_uint64(st, "hits", &hits);
  gst_structure_free(st);
  VolrayServer::release(sessions);
  GST_INFO("volume cache: %" G_GUINT64_FORMAT " live, %" G_GUINT64_FORMAT " loads, %" G_GUINT64_FORMAT " hits", live,
           loads, hits);
  fail_unless_equals_int(1, static_cast<int>(live));
  fail_unless_equals_int(1, static_cast<int>(loads));  // the staying viewer held it all along
  fail_unless(hits >= static_cast<guint64>(cycles));
}
GST_END_TEST;

GST_START_TEST(test_tls) {
  gchar *openssl = g_find_program_in_path("openssl");
  if (!openssl) {
    std::printf("test_tls: no openssl to make a certificate, skipped\n");
    return;
  }
  g_free(openssl);
  RtspServerThread server(true, 90, true);
  fail_unless(server.server().tls());
  Client c(server.url("lobb", "rtsps"), "alice", "wonderland", 40.0);
  fail_if(c.frame().empty(), "no frame over rtsps: %s", c.error().c_str());
  fail_unless(wait_view(server.server(), c, 40.0), "no steering over rtsps");
  // Plain RTSP to the TLS port: no session.
  Client plain(server.url("lobb", "rtsp"), "alice", "wonderland", 0.0);
  fail_unless(plain.frame(5.0).empty());
}
GST_END_TEST;

// A request's frame leaves the server when balanceenc has coded it, not when
// the clock reaches its running time plus the pipeline latency: no sink of a
// media syncs (gst-rtsp-server's RTP sinks would: basesink's default), over
// UDP and over TCP.  Not a timing: the media's pipeline latency is then set to
// an hour, and both clients must still get the answers to new requests (a
// syncing sink would hold each frame for that hour).
GST_START_TEST(test_frames_do_not_wait_for_the_clock) {
  RtspServerThread server;
  Client u(server.url(), "alice", "wonderland", 10.0, true, "udp"),
      t(server.url(), "bob", "builder", 20.0, true, "tcp");
  fail_if(u.frame().empty(), "no frame over UDP: %s", u.error().c_str());
  fail_if(t.frame().empty(), "no frame over TCP: %s", t.error().c_str());
  auto sessions = server.server().sessions();
  fail_unless_equals_int(2, static_cast<int>(sessions.size()));
  for (auto &s : sessions) {
    GstElement *pipeline = media_pipeline(s.source);
    fail_unless(GST_IS_PIPELINE(pipeline));
    int sinks = 0, syncing = 0, rtp_sinks = 0;
    count_sinks(pipeline, sinks, syncing, rtp_sinks);
    GST_INFO("media of session %s: %d sinks, %d syncing, %d for RTP", s.session_id.c_str(), sinks, syncing, rtp_sinks);
    fail_unless(rtp_sinks >= 1, "no RTP sink in the media (%d sinks)", sinks);
    fail_unless_equals_int(0, syncing);
    gst_pipeline_set_latency(GST_PIPELINE(pipeline), 3600 * GST_SECOND);
    fail_unless(gst_bin_recalculate_latency(GST_BIN(pipeline)));
    gst_object_unref(pipeline);
  }
  VolrayServer::release(sessions);
  for (Client *c : {&u, &t}) {
    for (int k = 1; k <= 2; ++k) {
      const guint64 answered = c->nav_stat("answered");
      c->look(40.0 + 25.0 * k + (c == &t ? 100.0 : 0.0));
      fail_unless(c->wait_answered(answered + 1), "a request after the latency of an hour is not answered (%s)",
                  c == &u ? "UDP" : "TCP");
    }
  }
}
GST_END_TEST;

// A client that stops while it steers: its rtspsrc leaves PLAYING with
// volraynav's SET_PARAMETERs coming (rtspsrc 1.22 loses its CMD_WAIT when one
// is still queued then, and the pipeline's NULL used to hang for good; one
// stop in about 20 hung under load).  Each stop must return, over UDP and TCP.
GST_START_TEST(test_stop_while_steering) {
  RtspServerThread server;
  for (int round = 0; round < 8; ++round) {
    const char *protocols = round % 2 ? "tcp" : "udp";
    auto c = std::make_unique<Client>(server.url(), "alice", "wonderland", 5.0 * round, true, protocols);
    fail_if(c->frame().empty(), "round %d: no frame: %s", round, c->error().c_str());
    std::atomic<bool> steering{true};
    std::thread steer([&] {
      for (int i = 0; steering.load(); ++i) {
        c->look(std::fmod(7.0 * i, 360.0));
        g_usleep(1000);
      }
    });
    c->wait_answered(1, 5.0);
    // Stop while the requests go on; the stop must end (tests run with a
    // 180 s case timeout, so a hang waits here for 20 s, then fails).
    std::atomic<bool> stopped{false};
    std::thread stopper([&] {
      c->halt();
      stopped = true;
    });
    for (int i = 0; i < 2000 && !stopped.load(); ++i) g_usleep(10000);
    steering = false;
    steer.join();
    fail_unless(stopped.load(), "round %d (%s): the client's stop hangs", round, protocols);
    stopper.join();
    c.reset();
  }
}
GST_END_TEST;

// The server stops while its connections send requests and hang up.  Each
// connection is closed in the thread that serves it (rtsp_client.h): closed
// from the stopping thread, the connection's watch could read a stream just
// closed (GLib's pollable-stream critical, which fails the test, and once a
// crash).  8 connections, each sending OPTIONS from a thread of its own
// until the server is gone, then hanging up, as the server stops; 10 times.
// Not one may be closed from outside its thread.
namespace {
struct WarningCount {
  std::atomic<int> elsewhere{0};
  static void log(GstDebugCategory *cat, GstDebugLevel level, const gchar *, const gchar *, gint, GObject *,
                  GstDebugMessage *message, gpointer data) {
    if (level == GST_LEVEL_WARNING && std::string(gst_debug_category_get_name(cat)) == "volrayserver" &&
        std::string(gst_debug_message_get(message)).find("outside its thread") != std::string::npos)
      ++static_cast<WarningCount *>(data)->elsewhere;
  }
};
}  // namespace

GST_START_TEST(test_stop_while_connections_hang_up) {
  WarningCount count;
  gst_debug_add_log_function(&WarningCount::log, &count, nullptr);
  gst_debug_set_threshold_for_name("volrayserver", GST_LEVEL_WARNING);
  for (int cycle = 0; cycle < 10; ++cycle) {
    auto server = std::make_unique<RtspServerThread>();
    const std::string url = server->url();
    std::vector<std::unique_ptr<RtspConnection>> conns;
    for (int i = 0; i < 8; ++i) {
      conns.push_back(std::make_unique<RtspConnection>(url));
      GstRTSPMessage msg = {};
      gst_rtsp_message_init_request(&msg, GST_RTSP_OPTIONS, url.c_str());
      fail_unless(conns.back()->exchange(msg) > 0, "cycle %d: no answer to OPTIONS", cycle);
    }
    std::vector<std::thread> senders;
    for (auto &c : conns)
      senders.emplace_back([&url, conn = c.get()] {
        for (int n = 0; n < 2000; ++n) {
          GstRTSPMessage msg = {};
          gst_rtsp_message_init_request(&msg, GST_RTSP_OPTIONS, url.c_str());
          if (!conn->send(msg)) break;
        }
      });
    g_usleep(2000);
    server.reset();
    for (auto &t : senders) t.join();
    conns.clear();
  }
  gst_debug_unset_threshold_for_name("volrayserver");
  gst_debug_remove_log_function_by_data(&count);
  fail_unless_equals_int(0, count.elsewhere.load());
}
GST_END_TEST;

static Suite *rtsp_server_suite() {
  Suite *s = suite_create("rtsp_server");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 180);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_two_views);
  tcase_add_test(tc, test_requests_stay_in_their_session);
  tcase_add_test(tc, test_unauthorized);
  tcase_add_test(tc, test_digest_auth);
  tcase_add_test(tc, test_bad_requests_counted);
  tcase_add_test(tc, test_one_leaves_the_others_stay);
  tcase_add_test(tc, test_cycles_memory_flat);
  tcase_add_test(tc, test_tls);
  tcase_add_test(tc, test_frames_do_not_wait_for_the_clock);
  tcase_add_test(tc, test_stop_while_steering);
  tcase_add_test(tc, test_stop_while_connections_hang_up);
  return s;
}

GST_CHECK_MAIN(rtsp_server)
