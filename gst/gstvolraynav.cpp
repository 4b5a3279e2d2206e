/**
 * SECTION:element-volraynav
 * @title: volraynav
 *
 * The client side of a remote session (docs/usage.md, "A remote session"): put
 * before the video sink, it turns the window's navigation events (drag, scroll,
 * arrow keys, +/-, r) and changes of its camera properties into frame requests
 * and sends them to volraysrc's `request-port` over UDP or TCP (the message:
 * docs/usage.md, "The frame request protocol").  It passes the buffers on
 * unchanged and measures the response latency from a request to the first frame
 * that answers it: "volraynav-latency" element messages and the `stats`
 * property.  It needs no GPU and no OpenGL.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -m udpsrc port=5000
 * caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,payload=96" ! rtpjitterbuffer latency=20
 * ! rtpbalancedepay ! balancedec ! volraynav host=127.0.0.1 port=5010 ! videoconvert ! autovideosink sync=false
 * ]| shows the server's stream; dragging in the window turns the server's camera.
 * The server, with volraysrc receiving the requests on port 5010:
 * |[
 * gst-launch-1.0 volraysrc is-live=true request-port=5010 ! video/x-raw,width=640,height=360,framerate=30/1 !
 * balanceenc key-int-max=30 ! rtpbalancepay pt=96 mtu=1400 ! udpsink host=127.0.0.1 port=5000
 * ]| pipelines/server-udp.sh and pipelines/client-udp.sh run the same over the
 * network, with RTCP feedback (TWCC, PLI, retransmission).
 * |[
 * gst-launch-1.0 rtspsrc location=rtsp://SERVER:8554/head user-id=alice user-pw=secret ! rtpbalancedepay ! balancedec !
 * volraynav protocol=rtsp ! videoconvert ! autovideosink sync=false
 * ]| a session of its own on tools/volray-server: protocol=rtsp sends each request
 * as an RTSP SET_PARAMETER through the pipeline's rtspsrc (host and port unused),
 * starting with the camera of the properties.
 */
// volraynav: the client side of a remote session.  A passthrough element placed
// before the video sink: it turns GstNavigation events from the window into
// absolute frame requests (control/frame_request.h) and sends them to the
// server's volraysrc (request-port) over UDP or TCP; and it measures the
// response latency, request send time to the first frame passing it that
// answers the request.
//
// Navigation is volraysrc's (gst/gstvolraysrc.cpp): drag with button 1 rotates
// (half a degree per pixel), scroll zooms (1.1 per step), Left/Right/Up/Down
// turn by 5 degrees, plus/minus zoom, r/Home resets; Page_Up/Page_Down step the
// time step.  The camera state is this element's own (properties with
// volraysrc's defaults): every request carries the whole camera, so a lost
// request is repaired by the next one.
//
// Which request a frame answers: the 32-bit echo (request_echo()) of the tag
// volraysrc put in GstVolrayMeta.client_request, read from a "GstVolrayEcho"
// custom meta (balancedec adds it from the stream) or, in a pipeline without a
// codec, from the GstVolrayMeta itself.  A frame answering request n also
// answers every older request of this client (the newest request wins).
//
// Sending happens in a thread of its own (newest state wins, never blocks the
// window's thread); TCP connects lazily and reconnects after an error.
#include "gst/gstvolraynav.h"

#include <gio/gio.h>
#include <gst/video/navigation.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "control/frame_request.h"
#include "gst/gstbalanceelements.h"
#include "gst/gstvolraymeta.h"
#include "render/camera_navigation.h"

GST_DEBUG_CATEGORY_STATIC(gst_volray_nav_debug);
#define GST_CAT_DEFAULT gst_volray_nav_debug

using namespace balance;

enum {
  PROP_0,
  PROP_HOST,
  PROP_PORT,
  PROP_PROTOCOL,
  PROP_CLIENT_ID,
  PROP_AZIMUTH,
  PROP_ELEVATION,
  PROP_DISTANCE,
  PROP_FOV,
  PROP_TRANSFER_FUNCTION,
  PROP_TIMESTEP,
  PROP_STATS,
};

enum { PROTOCOL_UDP, PROTOCOL_TCP, PROTOCOL_RTSP };

#define DEFAULT_HOST "127.0.0.1"
#define DEFAULT_PORT 0
#define DEFAULT_PROTOCOL PROTOCOL_UDP
#define DEFAULT_CLIENT_ID 0
#define DEFAULT_AZIMUTH 30.0
#define DEFAULT_ELEVATION 20.0
#define DEFAULT_DISTANCE 2.2
#define DEFAULT_FOV 35.0
#define DEFAULT_TRANSFER_FUNCTION ""
#define DEFAULT_TIMESTEP -1

// Requests older than this without an answer are forgotten (a shared view may
// never show them).
static constexpr gint64 kPendingMaxAgeUs = 10 * G_USEC_PER_SEC;
static constexpr size_t kPendingMax = 256;
// Over RTSP the first request waits this long after the first buffer: rtspsrc
// may still be finishing its PLAY exchange when data already flows.
static constexpr gint64 kRtspSettleUs = 300 * 1000;

namespace {

// volraysrc's camera and defaults (DEFAULT_* above are the same values).
using Camera = balance::OrbitCamera;

struct Pending {
  guint32 sequence;
  guint32 echo;
  gint64 sent_us;
  balance::OrbitCamera camera;  // what the request asked for
};

struct NavPrivate {
  std::mutex lock;  // guards everything below except the sender's sockets
  // Settings.
  std::string host = DEFAULT_HOST;
  guint port = DEFAULT_PORT;
  gint protocol = DEFAULT_PROTOCOL;
  guint client_id_setting = DEFAULT_CLIENT_ID;
  Camera camera;
  std::string transfer_function = DEFAULT_TRANSFER_FUNCTION;
  gint timestep = DEFAULT_TIMESTEP;
  // Navigation state.
  balance::CameraNavigator navigator;  // the same bindings as volraysrc's
  // Session.
  guint32 client_id = 0;
  guint32 sequence = 0;
  bool dirty = false;  // the state changed since the last request was sent
  bool running = false;
  std::atomic<bool> running_flag{false};  // `running` for waits outside the lock
  // A buffer has passed: over RTSP the session plays.  rtspsrc's command loop
  // can lose a PLAY when a SET_PARAMETER is queued during its PLAY exchange
  // (the stream then never starts and its NULL state change hangs), so no
  // request goes out before.
  std::atomic<bool> flowing{false};
  std::atomic<gint64> flowing_since{0};  // monotonic us of the first buffer
  // Over RTSP, requests go out only while PLAYING, and PLAYING -> PAUSED waits
  // for the one in flight: rtspsrc loses its CMD_WAIT when a SET_PARAMETER is
  // still queued as it leaves PLAYING (gst_rtspsrc_loop_send_cmd keeps the
  // pending parameter command, yet flushes the loop and waits on the stream
  // lock for a pause that never comes), so the pipeline's NULL hangs.  This
  // element leaves PLAYING before the rtspsrc upstream of it.
  bool playing = false;
  bool in_flight = false;  // a SET_PARAMETER sent and not yet answered (or timed out)
  std::condition_variable wake, idle;
  std::thread sender;
  std::deque<Pending> pending;
  // Stats.
  guint64 sent = 0, send_errors = 0, answered = 0, coalesced = 0, connects = 0;
  GstClockTime latency_last = GST_CLOCK_TIME_NONE, latency_min = GST_CLOCK_TIME_NONE, latency_max = 0;
  GstClockTime latency_sum = 0;
  guint32 last_echo = 0;
  // The newest answered request and its latency: every request carries it to
  // the server (frame_request.h, the latency report), which learns from it
  // what its plan of the frame's arrival missed.
  guint32 report_sequence = 0, report_latency_us = 0;
};

}  // namespace

struct _GstVolrayNav {
  GstBaseTransform parent;
  NavPrivate *priv;
};

#define gst_volray_nav_parent_class parent_class
G_DEFINE_TYPE(GstVolrayNav, gst_volray_nav, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE(volraynav, "volraynav", GST_RANK_NONE, GST_TYPE_VOLRAY_NAV);

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);

static GType volray_nav_protocol_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {{PROTOCOL_UDP, "One request per UDP datagram", "udp"},
                                      {PROTOCOL_TCP, "Requests on one TCP connection", "tcp"},
                                      {PROTOCOL_RTSP, "RTSP SET_PARAMETER through the pipeline's rtspsrc", "rtsp"},
                                      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstVolrayNavProtocol", values));
  return type;
}

// ---- sending ---------------------------------------------------------------

namespace {

// The sender's connection; only the sender thread touches it.
class Connection {
 public:
  ~Connection() { close(); }
  void close() {
    if (socket_) g_socket_close(socket_, nullptr);
    g_clear_object(&socket_);
    g_clear_object(&address_);
  }
  // Sends one message; FALSE (with `error`) on failure.  TCP (re)connects here.
  bool send(const std::string &host, guint port, bool tcp, const guint8 *data, gsize size, std::string &error,
            bool &connected_now) {
    connected_now = false;
    if (!socket_ || host != host_ || port != port_ || tcp != tcp_) {
      close();
      if (!open(host, port, tcp, error)) return false;
      connected_now = tcp;
    }
    GError *err = nullptr;
    gsize done = 0;
    while (done < size) {
      const gssize n =
          tcp ? g_socket_send(socket_, reinterpret_cast<const gchar *>(data + done), size - done, nullptr, &err)
              : g_socket_send_to(socket_, address_, reinterpret_cast<const gchar *>(data + done), size - done, nullptr,
                                 &err);
      if (n <= 0) {
        error = err ? err->message : "connection closed";
        g_clear_error(&err);
        close();
        return false;
      }
      done += static_cast<gsize>(n);
    }
    return true;
  }

 private:
  bool open(const std::string &host, guint port, bool tcp, std::string &error) {
    GError *err = nullptr;
    GResolver *resolver = g_resolver_get_default();
    GList *list = g_resolver_lookup_by_name(resolver, host.c_str(), nullptr, &err);
    g_object_unref(resolver);
    if (!list) {
      error = std::string("cannot resolve ") + host + ": " + (err ? err->message : "no address");
      g_clear_error(&err);
      return false;
    }
    GInetAddress *inet = G_INET_ADDRESS(list->data);
    address_ = g_inet_socket_address_new(inet, static_cast<guint16>(port));
    socket_ = g_socket_new(g_inet_address_get_family(inet), tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM,
                           tcp ? G_SOCKET_PROTOCOL_TCP : G_SOCKET_PROTOCOL_UDP, &err);
    g_resolver_free_addresses(list);
    if (socket_) {
      g_socket_set_timeout(socket_, 2);  // seconds: a dead server must not hang the sender
      if (tcp && !g_socket_connect(socket_, address_, nullptr, &err)) g_clear_object(&socket_);
    }
    if (!socket_) {
      error = std::string("cannot ") + (tcp ? "connect to " : "open a socket for ") + host + ":" +
              std::to_string(port) + ": " + (err ? err->message : "unknown error");
      g_clear_error(&err);
      g_clear_object(&address_);
      return false;
    }
    host_ = host;
    port_ = port;
    tcp_ = tcp;
    return true;
  }

  GSocket *socket_ = nullptr;
  GSocketAddress *address_ = nullptr;
  std::string host_;
  guint port_ = 0;
  bool tcp_ = false;
};

// The RTSP back channel: the request as an RTSP SET_PARAMETER
// ("volray-request: <base64>", text/parameters) in the session of the
// pipeline's rtspsrc, which sends it on its own connection with the session
// header (tools/volray-server binds it to that session).  One request in
// flight: the next is sent when the server answered or after kReplyTimeoutUs.
class RtspChannel {
 public:
  static constexpr gint64 kReplyTimeoutUs = 2 * G_USEC_PER_SEC;
  explicit RtspChannel(GstElement *self) : self_(self) {}
  ~RtspChannel() { g_clear_object(&rtspsrc_); }

  bool send(const guint8 *data, gsize size, std::string &error, const std::atomic<bool> &running) {
    if (!rtspsrc_ && !(rtspsrc_ = find_rtspsrc())) {
      error = "no rtspsrc in the pipeline";
      return false;
    }
    gchar *b64 = g_base64_encode(data, size);
    auto reply = std::make_shared<Reply>();
    GstPromise *promise = gst_promise_new_with_change_func(
        [](GstPromise *pr, gpointer user) {
          auto &r = *static_cast<std::shared_ptr<Reply> *>(user);
          std::lock_guard<std::mutex> guard(r->lock);
          r->done = true;
          if (gst_promise_wait(pr) == GST_PROMISE_RESULT_REPLIED) {
            if (const GstStructure *st = gst_promise_get_reply(pr)) {
              gint code = 0;
              guint ucode = 0;
              if (gst_structure_get_int(st, "rtsp-code", &code))
                r->code = code;
              else if (gst_structure_get_uint(st, "rtsp-code", &ucode))
                r->code = static_cast<int>(ucode);
              gint result = 0;
              if (gst_structure_get_int(st, "rtsp-result", &result)) r->result = result;
            }
          }
          r->cond.notify_all();
        },
        new std::shared_ptr<Reply>(reply), [](gpointer user) { delete static_cast<std::shared_ptr<Reply> *>(user); });
    gboolean queued = FALSE;
    GST_LOG_OBJECT(self_, "SET_PARAMETER volray-request (%" G_GSIZE_FORMAT " bytes)", size);
    g_signal_emit_by_name(rtspsrc_, "set-parameter", "volray-request", b64, nullptr, promise, &queued);
    g_free(b64);
    bool ok = false;
    if (!queued) {
      error = "rtspsrc refused the SET_PARAMETER (not connected yet?)";
    } else {
      std::unique_lock<std::mutex> guard(reply->lock);
      const gint64 until = g_get_monotonic_time() + kReplyTimeoutUs;
      while (!reply->done && running.load() && g_get_monotonic_time() < until)
        reply->cond.wait_for(guard, std::chrono::milliseconds(50));
      if (!reply->done)
        error = "no answer to the SET_PARAMETER";
      else if (reply->result != 0 || (reply->code != 0 && reply->code != 200))
        error =
            "the server answered " + std::to_string(reply->code) + " (result " + std::to_string(reply->result) + ")";
      else
        ok = true;
    }
    gst_promise_interrupt(promise);  // unanswered: never mind now
    gst_promise_unref(promise);
    return ok;
  }

 private:
  struct Reply {
    std::mutex lock;
    std::condition_variable cond;
    bool done = false;
    int code = 0, result = 0;
  };

  // The first rtspsrc in the top-level bin around self (a new reference).
  GstElement *find_rtspsrc() {
    GstObject *top = GST_OBJECT(gst_object_ref(self_));
    while (GstObject *parent = gst_object_get_parent(top)) {
      gst_object_unref(top);
      top = parent;
    }
    GstElement *found = nullptr;
    if (GST_IS_BIN(top)) {
      GstIterator *it = gst_bin_iterate_recurse(GST_BIN(top));
      GValue item = G_VALUE_INIT;
      bool done = false;
      while (!done) {
        switch (gst_iterator_next(it, &item)) {
          case GST_ITERATOR_OK: {
            auto *e = GST_ELEMENT(g_value_get_object(&item));
            GstElementFactory *f = gst_element_get_factory(e);
            if (f && g_strcmp0(GST_OBJECT_NAME(f), "rtspsrc") == 0) {
              found = GST_ELEMENT(gst_object_ref(e));
              done = true;
            }
            g_value_reset(&item);
            break;
          }
          case GST_ITERATOR_RESYNC:
            gst_iterator_resync(it);
            break;
          default:
            done = true;
            break;
        }
      }
      g_value_unset(&item);
      gst_iterator_free(it);
    }
    gst_object_unref(top);
    return found;
  }

  GstElement *self_;
  GstElement *rtspsrc_ = nullptr;
};

}  // namespace

// Builds the request for the current state (under the lock).
static FrameRequest current_request(NavPrivate *p) {
  FrameRequest r;
  r.client_id = p->client_id;
  r.sequence = ++p->sequence;
  r.flags = kRequestCamera;
  r.azimuth = p->camera.azimuth;
  r.elevation = p->camera.elevation;
  r.distance = p->camera.distance;
  r.fov = p->camera.fov;
  if (!p->transfer_function.empty()) {
    r.flags |= kRequestTransferFunction;
    r.transfer_function = p->transfer_function;
  }
  if (p->timestep >= 0) {
    r.flags |= kRequestTimestep;
    r.timestep = std::min(p->timestep, kMaxTimestep);
  }
  if (p->report_sequence != 0 && p->report_sequence < r.sequence) {
    r.flags |= kRequestLatencyReport;
    r.answered_sequence = p->report_sequence;
    r.answered_latency_us = p->report_latency_us;
  }
  return r;
}

static void sender_loop(GstVolrayNav *self) {
  NavPrivate *p = self->priv;
  Connection conn;
  RtspChannel rtsp(GST_ELEMENT(self));
  gint64 retry_after = 0;
  std::unique_lock<std::mutex> guard(p->lock);
  while (p->running) {
    const gint64 now = g_get_monotonic_time();
    if (!p->dirty || now < retry_after) {
      if (p->dirty)
        p->wake.wait_for(guard, std::chrono::microseconds(retry_after - now));
      else
        p->wake.wait(guard);
      continue;
    }
    const bool over_rtsp = p->protocol == PROTOCOL_RTSP;
    if (over_rtsp && !p->playing) {
      p->wake.wait(guard);  // still dirty: sent once PLAYING again
      continue;
    }
    if (over_rtsp && (!p->flowing.load() || g_get_monotonic_time() - p->flowing_since.load() < kRtspSettleUs)) {
      p->wake.wait_for(guard, std::chrono::milliseconds(50));  // still dirty: sent once frames come
      continue;
    }
    p->dirty = false;
    if (p->port == 0 && !over_rtsp) continue;
    FrameRequest r;
    std::array<uint8_t, kFrameRequestSize> bytes;
    try {
      r = current_request(p);
      bytes = encode_frame_request(r);
    } catch (const RequestError &e) {
      // Only a bad transfer-function property can get here; tell and keep going.
      GST_WARNING_OBJECT(self, "not sending: %s", e.what());
      continue;
    }
    const std::string host = p->host;
    const guint port = p->port;
    const bool tcp = p->protocol == PROTOCOL_TCP;
    const gint64 sent_us = g_get_monotonic_time();
    p->pending.push_back(Pending{r.sequence, request_echo(request_tag(r.client_id, r.sequence)), sent_us, p->camera});
    while (p->pending.size() > kPendingMax) p->pending.pop_front();
    p->in_flight = over_rtsp;
    guard.unlock();
    std::string error;
    bool connected_now = false;
    const bool ok = over_rtsp ? rtsp.send(bytes.data(), bytes.size(), error, p->running_flag)
                              : conn.send(host, port, tcp, bytes.data(), bytes.size(), error, connected_now);
    guard.lock();
    p->in_flight = false;
    p->idle.notify_all();
    if (connected_now) p->connects++;
    if (ok) {
      p->sent++;
      GST_LOG_OBJECT(self, "sent request %u", r.sequence);
    } else {
      p->send_errors++;
      p->dirty = true;  // send the newest state again once the server is back
      retry_after = g_get_monotonic_time() + G_USEC_PER_SEC / 2;
      GST_WARNING_OBJECT(self, "sending frame request %u: %s", r.sequence, error.c_str());
    }
  }
}

// Marks the state changed and wakes the sender (under the lock).
static void request_send(NavPrivate *p) {
  p->dirty = true;
  p->wake.notify_all();
}

// ---- navigation ------------------------------------------------------------

// Applies one navigation event to the camera; TRUE if it changed the state.
static bool apply_navigation(NavPrivate *p, GstEvent *event) {
  Camera &cam = p->camera;
  gint button = 0;
  gdouble x = 0, y = 0, dx = 0, dy = 0;
  const gchar *key = nullptr;
  switch (gst_navigation_event_get_type(event)) {
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_PRESS:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) p->navigator.press(button, x, y);
      return false;
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_RELEASE:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) p->navigator.release(button);
      return false;
    case GST_NAVIGATION_EVENT_MOUSE_MOVE:
      if (!gst_navigation_event_parse_mouse_move_event(event, &x, &y) || !p->navigator.move(x, y, cam)) return false;
      cam.azimuth = std::fmod(cam.azimuth, 360.0);  // requests carry a bounded azimuth
      return true;
    case GST_NAVIGATION_EVENT_MOUSE_SCROLL:
      return gst_navigation_event_parse_mouse_scroll_event(event, &x, &y, &dx, &dy) &&
             balance::CameraNavigator::scroll(dy, cam);
    case GST_NAVIGATION_EVENT_KEY_PRESS: {
      if (!gst_navigation_event_parse_key_event(event, &key) || !key) return false;
      const std::string k = key;
      if (balance::CameraNavigator::key(k, cam)) {
        cam.azimuth = std::fmod(cam.azimuth, 360.0);
        return true;
      }
      if (k == "Page_Up")
        p->timestep = std::min(std::max(p->timestep, 0) + 1, kMaxTimestep);
      else if (k == "Page_Down")
        p->timestep = std::max(p->timestep - 1, 0);
      else
        return false;
      return true;
    }
    default:
      return false;
  }
}

static gboolean gst_volray_nav_src_event(GstBaseTransform *trans, GstEvent *event) {
  GstVolrayNav *self = GST_VOLRAY_NAV(trans);
  if (GST_EVENT_TYPE(event) != GST_EVENT_NAVIGATION)
    return GST_BASE_TRANSFORM_CLASS(parent_class)->src_event(trans, event);
  NavPrivate *p = self->priv;
  bool changed;
  {
    std::lock_guard<std::mutex> guard(p->lock);
    changed = apply_navigation(p, event);
    if (changed) request_send(p);
  }
  if (changed) GST_DEBUG_OBJECT(self, "navigation: new camera request");
  // Consumed: the camera is the server's business, not the local upstream's.
  gst_event_unref(event);
  return TRUE;
}

// ---- latency ---------------------------------------------------------------

static GstMetaInfo const *echo_meta_info() {
  return gst_meta_get_info("GstVolrayEcho");  // registered by balancedec (a GstCustomMeta)
}

// The request echo a buffer carries, 0 when none.
static guint32 buffer_echo(GstBuffer *buf) {
  if (echo_meta_info()) {
    GstCustomMeta *cm = gst_buffer_get_custom_meta(buf, "GstVolrayEcho");
    guint echo = 0;
    if (cm && gst_structure_get_uint(gst_custom_meta_get_structure(cm), "echo", &echo)) return echo;
  }
  if (GstVolrayMeta *m = gst_buffer_get_volray_meta(buf)) return request_echo(m->client_request);
  return 0;
}

static GstFlowReturn gst_volray_nav_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstVolrayNav *self = GST_VOLRAY_NAV(trans);
  NavPrivate *p = self->priv;
  if (!p->flowing.load()) {
    p->flowing_since = g_get_monotonic_time();
    p->flowing = true;
  }
  const guint32 echo = buffer_echo(buf);
  if (echo == 0) return GST_FLOW_OK;
  const gint64 now = g_get_monotonic_time();
  GstStructure *msg = nullptr;
  {
    std::lock_guard<std::mutex> guard(p->lock);
    while (!p->pending.empty() && now - p->pending.front().sent_us > kPendingMaxAgeUs) p->pending.pop_front();
    if (echo == p->last_echo) return GST_FLOW_OK;  // a repeat of an answered frame
    auto it = std::find_if(p->pending.begin(), p->pending.end(), [echo](const Pending &q) { return q.echo == echo; });
    if (it == p->pending.end()) return GST_FLOW_OK;  // another client's request, or an old one
    const GstClockTime latency = static_cast<GstClockTime>(now - it->sent_us) * GST_USECOND;
    const guint32 seq = it->sequence;
    const Camera cam = it->camera;
    const auto coalesced = static_cast<guint>(it - p->pending.begin());
    p->coalesced += coalesced;
    p->pending.erase(p->pending.begin(), it + 1);
    p->last_echo = echo;
    p->answered++;
    p->latency_last = latency;
    p->latency_sum += latency;
    p->latency_min = GST_CLOCK_TIME_IS_VALID(p->latency_min) ? std::min(p->latency_min, latency) : latency;
    p->latency_max = std::max(p->latency_max, latency);
    p->report_sequence = seq;
    p->report_latency_us = static_cast<guint32>(std::min<GstClockTime>(latency / GST_USECOND, kMaxReportedLatencyUs));
    msg = gst_structure_new("volraynav-latency", "sequence", G_TYPE_UINT, seq, "latency", G_TYPE_UINT64, latency,
                            "coalesced", G_TYPE_UINT, coalesced, "pts", G_TYPE_UINT64, GST_BUFFER_PTS(buf), "azimuth",
                            G_TYPE_DOUBLE, cam.azimuth, "elevation", G_TYPE_DOUBLE, cam.elevation, "distance",
                            G_TYPE_DOUBLE, cam.distance, "fov", G_TYPE_DOUBLE, cam.fov, nullptr);
  }
  GST_DEBUG_OBJECT(self, "%" GST_PTR_FORMAT, msg);
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), msg));
  return GST_FLOW_OK;
}

// ---- start / stop, properties -----------------------------------------------

static gboolean gst_volray_nav_start(GstBaseTransform *trans) {
  GstVolrayNav *self = GST_VOLRAY_NAV(trans);
  NavPrivate *p = self->priv;
  std::lock_guard<std::mutex> guard(p->lock);
  // A random id per session: a client that returns is a new client, so the
  // server's replay filter does not hold its restarted sequence against it.
  p->client_id = p->client_id_setting ? p->client_id_setting : (g_random_int() | 1u);
  p->sequence = 0;
  // Over RTSP the session is this client's own: its first request asks for
  // the camera of the properties (sent once the session plays; retried).
  p->dirty = p->protocol == PROTOCOL_RTSP;
  p->pending.clear();
  p->last_echo = 0;
  p->report_sequence = p->report_latency_us = 0;
  p->sent = p->send_errors = p->answered = p->coalesced = p->connects = 0;
  p->latency_last = p->latency_min = GST_CLOCK_TIME_NONE;
  p->latency_max = p->latency_sum = 0;
  p->running = true;
  p->running_flag = true;
  p->playing = p->in_flight = false;
  p->flowing = false;
  p->sender = std::thread(sender_loop, self);
  GST_INFO_OBJECT(self, "client %08x sends requests to %s:%u", p->client_id, p->host.c_str(), p->port);
  return TRUE;
}

static gboolean gst_volray_nav_stop(GstBaseTransform *trans) {
  NavPrivate *p = GST_VOLRAY_NAV(trans)->priv;
  {
    std::lock_guard<std::mutex> guard(p->lock);
    p->running = false;
    p->running_flag = false;
    p->wake.notify_all();
  }
  if (p->sender.joinable()) p->sender.join();
  return TRUE;
}

// Requests over RTSP only while PLAYING; leaving PLAYING waits (at most
// RtspChannel::kReplyTimeoutUs) for the SET_PARAMETER in flight, so rtspsrc,
// which changes state after this element, has no parameter command queued.
static GstStateChangeReturn gst_volray_nav_change_state(GstElement *element, GstStateChange transition) {
  NavPrivate *p = GST_VOLRAY_NAV(element)->priv;
  if (transition == GST_STATE_CHANGE_PLAYING_TO_PAUSED) {
    std::unique_lock<std::mutex> guard(p->lock);
    p->playing = false;
    p->idle.wait(guard, [p] { return !p->in_flight; });
  }
  const GstStateChangeReturn ret = GST_ELEMENT_CLASS(parent_class)->change_state(element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_PLAYING && ret != GST_STATE_CHANGE_FAILURE) {
    std::lock_guard<std::mutex> guard(p->lock);
    p->playing = true;
    p->wake.notify_all();
  }
  return ret;
}

static GstStructure *nav_stats(NavPrivate *p) {
  const GstClockTime mean = p->answered ? p->latency_sum / p->answered : GST_CLOCK_TIME_NONE;
  return gst_structure_new(
      "application/x-volraynav-stats", "client-id", G_TYPE_UINT, p->client_id, "sent", G_TYPE_UINT64, p->sent,
      "send-errors", G_TYPE_UINT64, p->send_errors, "connects", G_TYPE_UINT64, p->connects, "answered", G_TYPE_UINT64,
      p->answered, "coalesced", G_TYPE_UINT64, p->coalesced, "latency-last", G_TYPE_UINT64, p->latency_last,
      "latency-min", G_TYPE_UINT64, p->latency_min, "latency-max", G_TYPE_UINT64,
      p->answered ? p->latency_max : GST_CLOCK_TIME_NONE, "latency-mean", G_TYPE_UINT64, mean, nullptr);
}

static void gst_volray_nav_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec) {
  NavPrivate *p = GST_VOLRAY_NAV(object)->priv;
  std::lock_guard<std::mutex> guard(p->lock);
  bool send = true;  // a view setting changed: tell the server (while running)
  switch (prop_id) {
    case PROP_HOST: {
      const gchar *v = g_value_get_string(value);
      p->host = v ? v : DEFAULT_HOST;
      send = false;
      break;
    }
    case PROP_PORT:
      p->port = g_value_get_uint(value);
      send = false;
      break;
    case PROP_PROTOCOL:
      p->protocol = g_value_get_enum(value);
      send = false;
      break;
    case PROP_CLIENT_ID:
      p->client_id_setting = g_value_get_uint(value);
      send = false;
      break;
    case PROP_AZIMUTH:
      p->camera.azimuth = g_value_get_double(value);
      break;
    case PROP_ELEVATION:
      p->camera.elevation = g_value_get_double(value);
      break;
    case PROP_DISTANCE:
      p->camera.distance = g_value_get_double(value);
      break;
    case PROP_FOV:
      p->camera.fov = g_value_get_double(value);
      break;
    case PROP_TRANSFER_FUNCTION: {
      const gchar *v = g_value_get_string(value);
      p->transfer_function = v ? v : "";
      break;
    }
    case PROP_TIMESTEP:
      p->timestep = g_value_get_int(value);
      break;
    default:
      send = false;
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  if (send && p->running) request_send(p);
}

static void gst_volray_nav_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  NavPrivate *p = GST_VOLRAY_NAV(object)->priv;
  std::lock_guard<std::mutex> guard(p->lock);
  switch (prop_id) {
    case PROP_HOST:
      g_value_set_string(value, p->host.c_str());
      break;
    case PROP_PORT:
      g_value_set_uint(value, p->port);
      break;
    case PROP_PROTOCOL:
      g_value_set_enum(value, p->protocol);
      break;
    case PROP_CLIENT_ID:
      g_value_set_uint(value, p->running ? p->client_id : p->client_id_setting);
      break;
    case PROP_AZIMUTH:
      g_value_set_double(value, p->camera.azimuth);
      break;
    case PROP_ELEVATION:
      g_value_set_double(value, p->camera.elevation);
      break;
    case PROP_DISTANCE:
      g_value_set_double(value, p->camera.distance);
      break;
    case PROP_FOV:
      g_value_set_double(value, p->camera.fov);
      break;
    case PROP_TRANSFER_FUNCTION:
      g_value_set_string(value, p->transfer_function.c_str());
      break;
    case PROP_TIMESTEP:
      g_value_set_int(value, p->timestep);
      break;
    case PROP_STATS:
      g_value_take_boxed(value, nav_stats(p));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
}

static void gst_volray_nav_finalize(GObject *object) {
  GstVolrayNav *self = GST_VOLRAY_NAV(object);
  gst_volray_nav_stop(GST_BASE_TRANSFORM(self));
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS(parent_class)->finalize(object);
}

static void gst_volray_nav_init(GstVolrayNav *self) {
  self->priv = new NavPrivate();
  gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), TRUE);
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}

static void gst_volray_nav_class_init(GstVolrayNavClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);

  element_class->change_state = gst_volray_nav_change_state;
  gobject_class->set_property = gst_volray_nav_set_property;
  gobject_class->get_property = gst_volray_nav_get_property;
  gobject_class->finalize = gst_volray_nav_finalize;

  const auto rw = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const auto live = static_cast<GParamFlags>(rw | GST_PARAM_MUTABLE_PLAYING);
  const auto ready = static_cast<GParamFlags>(rw | GST_PARAM_MUTABLE_READY);
  g_object_class_install_property(
      gobject_class, PROP_HOST,
      g_param_spec_string("host", "Host", "Server (volraysrc request-address) to send requests to", DEFAULT_HOST,
                          live));
  g_object_class_install_property(
      gobject_class, PROP_PORT,
      g_param_spec_uint("port", "Port", "Server's request-port; 0: send nothing (unless protocol=rtsp)", 0, 65535,
                        DEFAULT_PORT, live));
  g_object_class_install_property(
      gobject_class, PROP_PROTOCOL,
      g_param_spec_enum(
          "protocol", "Protocol",
          "Transport of the requests (the server's request-protocol; rtsp: SET_PARAMETER in the session of the "
          "pipeline's rtspsrc, tools/volray-server)",
          volray_nav_protocol_get_type(), DEFAULT_PROTOCOL, live));
  g_object_class_install_property(
      gobject_class, PROP_CLIENT_ID,
      g_param_spec_uint(
          "client-id", "Client id",
          "Identifies this client's requests; 0: a random id per session (reads the id in use while running)", 0,
          G_MAXUINT32, DEFAULT_CLIENT_ID, ready));
  g_object_class_install_property(gobject_class, PROP_AZIMUTH,
                                  g_param_spec_double("azimuth", "Azimuth", "Orbit camera azimuth (degrees)",
                                                      -kMaxAzimuth, kMaxAzimuth, DEFAULT_AZIMUTH, live));
  g_object_class_install_property(gobject_class, PROP_ELEVATION,
                                  g_param_spec_double("elevation", "Elevation", "Orbit camera elevation (degrees)",
                                                      -90.0, 90.0, DEFAULT_ELEVATION, live));
  g_object_class_install_property(
      gobject_class, PROP_DISTANCE,
      g_param_spec_double("distance", "Distance", "Eye to volume centre, in units of the volume's largest side", 0.01,
                          100.0, DEFAULT_DISTANCE, live));
  g_object_class_install_property(
      gobject_class, PROP_FOV,
      g_param_spec_double("fov", "Field of view", "Vertical field of view (degrees)", 1.0, 170.0, DEFAULT_FOV, live));
  g_object_class_install_property(
      gobject_class, PROP_TRANSFER_FUNCTION,
      g_param_spec_string("transfer-function", "Transfer function",
                          "Preset name to request (see volraysrc); empty: leave the server's",
                          DEFAULT_TRANSFER_FUNCTION, live));
  g_object_class_install_property(
      gobject_class, PROP_TIMESTEP,
      g_param_spec_int("timestep", "Time step", "Time step to request; -1: leave the server's", -1, kMaxTimestep,
                       DEFAULT_TIMESTEP, live));
  g_object_class_install_property(
      gobject_class, PROP_STATS,
      g_param_spec_boxed(
          "stats", "Statistics",
          "Requests sent, send errors, TCP connects, requests answered by a frame, coalesced requests, and "
          "the response latency (ns: last, min, max, mean; request sent to answering frame here)",
          GST_TYPE_STRUCTURE, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

  gst_element_class_set_static_metadata(
      element_class, "Remote volume navigation", "Filter/Video",
      "Turns navigation events into frame requests for a remote volraysrc and measures the response latency",
      "gst-balance developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR(gst_volray_nav_start);
  trans_class->stop = GST_DEBUG_FUNCPTR(gst_volray_nav_stop);
  trans_class->src_event = GST_DEBUG_FUNCPTR(gst_volray_nav_src_event);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR(gst_volray_nav_transform_ip);
  trans_class->passthrough_on_same_caps = TRUE;

  GST_DEBUG_CATEGORY_INIT(gst_volray_nav_debug, "volraynav", 0, "remote volume navigation");
}
