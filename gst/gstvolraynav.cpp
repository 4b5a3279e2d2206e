// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-volraynav
 * @title: volraynav
 *
 * The client side of a remote session (docs/user/remote-sessions.md, "A remote session"): put
 * before the video sink, it turns the window's navigation events (drag,
 * shift-drag or middle-button drag to pan, scroll, arrow keys, shift+arrows to
 * pan, +/-, r) and changes of its camera properties into frame requests
 * and sends them to volraysrc's `request-port` over UDP or TCP (the message:
 * docs/design/protocols.md).  It passes the buffers on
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
 * as an RTSP SET_PARAMETER through the RTSP source upstream (or the one set as
 * rtsp-source; host and port unused), starting with the camera of the properties.
 */
// volraynav: the client side of a remote session.  A passthrough element placed
// before the video sink: it turns GstNavigation events from the window into
// absolute frame requests (control/frame_request.h) for the server's volraysrc,
// and measures the response latency, request send time to the first frame
// passing it that answers the request (control/request_latency.h).  Its parts:
//   gst/volray_camera_props.h  the camera properties and navigation, volraysrc's
//   gst/volraynav_sender.h     the sender thread (and the RTSP state gates)
//   gst/volraynav_socket.h     UDP / TCP transport
//   gst/volraynav_rtsp.h       RTSP SET_PARAMETER transport
//
// The camera state is this element's own (volraysrc's properties and
// defaults): every request carries the whole camera, so a lost request is
// repaired by the next one.  Page_Up/Page_Down step the time step.
//
// Which request a frame answers: the 32-bit echo (request_echo()) of the tag
// volraysrc put in GstVolrayMeta.client_request, read from a "GstVolrayEcho"
// custom meta (balancedec adds it from the stream) or, in a pipeline without a
// codec, from the GstVolrayMeta itself.
#include "gst/gstvolraynav.h"

#include <algorithm>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "control/frame_request.h"
#include "control/request_latency.h"
#include "gst/gstbalanceelements.h"
#include "gst/gstvolraymeta.h"
#include "gst/volray_camera_props.h"
#include "gst/volray_property_table.h"
#include "gst/volraynav_sender.h"

// Not static: the sender and the transports log in it too.
GST_DEBUG_CATEGORY(gst_volray_nav_debug);
#define GST_CAT_DEFAULT gst_volray_nav_debug

using namespace balance;

enum {
  PROP_0,
  PROP_HOST,
  PROP_PORT,
  PROP_PROTOCOL,
  PROP_CLIENT_ID,
  PROP_TRANSFER_FUNCTION,
  PROP_TIMESTEP,
  PROP_STATS,
  PROP_RTSP_SOURCE,
  PROP_CAMERA,  // the first of CameraProps::kCount
};

#define DEFAULT_HOST "127.0.0.1"
#define DEFAULT_PORT 0
#define DEFAULT_PROTOCOL NavProtocol::Udp
#define DEFAULT_CLIENT_ID 0
#define DEFAULT_TRANSFER_FUNCTION ""
#define DEFAULT_TIMESTEP -1

namespace {

// Everything a user sets (under the lock).
struct NavSettings {
  std::string host = DEFAULT_HOST;
  guint port = DEFAULT_PORT;
  int protocol = static_cast<int>(DEFAULT_PROTOCOL);
  guint client_id = DEFAULT_CLIENT_ID;
  std::string transfer_function = DEFAULT_TRANSFER_FUNCTION;
  int timestep = DEFAULT_TIMESTEP;
  OrbitCamera camera;
  // A view property was set: the server is asked for that view at start, over
  // every transport (without one, the server's own view stands until the
  // first navigation event).
  bool view_set = false;
  std::shared_ptr<GstElement> rtsp_source;
};

GType volray_nav_protocol_get_type() {
  static GType type = 0;
  static const GEnumValue values[] = {
      {static_cast<gint>(NavProtocol::Udp), "One request per UDP datagram", "udp"},
      {static_cast<gint>(NavProtocol::Tcp), "Requests on one TCP connection", "tcp"},
      {static_cast<gint>(NavProtocol::Rtsp), "RTSP SET_PARAMETER through the RTSP source upstream", "rtsp"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstVolrayNavProtocol", values));
  return type;
}

using Row = PropRow<NavSettings>;
#define FIELD(type, member) VOLRAY_PROP_FIELD(NavSettings, type, member)
constexpr bool kLive = true, kReady = false, kSend = true, kKeep = false;

const Row kRows[] = {
    Row{PROP_HOST, "host", "Host", "Server (volraysrc request-address) to send requests to", PropKind::String, kLive,
        kKeep}
        .string(DEFAULT_HOST)
        .at(FIELD(std::string, host)),
    Row{PROP_PORT, "port", "Port", "Server's request-port; 0: send nothing (unless protocol=rtsp)", PropKind::UInt,
        kLive, kKeep}
        .ints(0, 65535, DEFAULT_PORT)
        .at(FIELD(guint, port)),
    Row{PROP_PROTOCOL, "protocol", "Protocol",
        "Transport of the requests (the server's request-protocol; rtsp: SET_PARAMETER in the session of the "
        "RTSP source upstream or rtsp-source, tools/volray-server)",
        PropKind::Enum, kLive, kKeep}
        .enumerated(volray_nav_protocol_get_type, static_cast<int>(DEFAULT_PROTOCOL))
        .at(FIELD(int, protocol)),
    Row{PROP_CLIENT_ID, "client-id", "Client id",
        "Identifies this client's requests; 0: a random id per session (reads the id in use while running)",
        PropKind::UInt, kReady, kKeep}
        .ints(0, G_MAXUINT32, DEFAULT_CLIENT_ID)
        .at(FIELD(guint, client_id)),
    Row{PROP_TRANSFER_FUNCTION, "transfer-function", "Transfer function",
        "Preset name to request (see volraysrc); empty: leave the server's", PropKind::String, kLive, kSend}
        .string(DEFAULT_TRANSFER_FUNCTION)
        .at(FIELD(std::string, transfer_function)),
    Row{PROP_TIMESTEP, "timestep", "Time step", "Time step to request; -1: leave the server's", PropKind::Int, kLive,
        kSend}
        .ints(-1, kMaxTimestep, DEFAULT_TIMESTEP)
        .at(FIELD(int, timestep)),
};
#undef FIELD

}  // namespace

struct NavPrivate : RequestSource {
  explicit NavPrivate(GstElement *owner) : sender(owner, lock, *this) {}

  std::mutex lock;  // guards everything below
  NavSettings settings;
  CameraNavigation navigation;  // the same bindings as volraysrc's
  // Session.
  guint32 client_id = 0;
  guint32 sequence = 0;
  RequestLatency latency;
  // After the state it reads: stopped (joined) in finalize before they go.
  RequestSender sender;

  // RequestSource (the lock held).
  RequestRoute route() override {
    return RequestRoute{static_cast<NavProtocol>(settings.protocol), settings.host, settings.port,
                        settings.rtsp_source};
  }
  FrameRequest next_request() override;
  void sending(const FrameRequest &request, gint64 sent_us) override { latency.sent(request, sent_us); }
};

// The request for the current state (under the lock).
FrameRequest NavPrivate::next_request() {
  const NavSettings &s = settings;
  FrameRequest r;
  r.client_id = client_id;
  r.sequence = ++sequence;
  r.flags = kRequestCamera;
  r.azimuth = s.camera.azimuth;
  r.elevation = s.camera.elevation;
  r.distance = s.camera.distance;
  r.fov = s.camera.fov;
  r.focal = {s.camera.focal.x, s.camera.focal.y, s.camera.focal.z};
  if (!s.transfer_function.empty()) {
    r.flags |= kRequestTransferFunction;
    r.transfer_function = s.transfer_function;
  }
  if (s.timestep >= 0) {
    r.flags |= kRequestTimestep;
    r.timestep = std::min(s.timestep, kMaxTimestep);
  }
  guint32 seq = 0, latency_us = 0;
  if (latency.report(seq, latency_us) && seq < r.sequence) {
    r.flags |= kRequestLatencyReport;
    r.answered_sequence = seq;
    r.answered_latency_us = latency_us;
  }
  return r;
}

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

// ---- navigation ------------------------------------------------------------

// Applies one navigation event (under the lock); TRUE if it changed the state.
static bool apply_navigation(NavPrivate *p, GstEvent *event) {
  NavSettings &s = p->settings;
  std::string key;
  if (p->navigation.apply(event, s.camera, &key)) return true;
  if (key == "Page_Up")
    s.timestep = std::min(std::max(s.timestep, 0) + 1, kMaxTimestep);
  else if (key == "Page_Down")
    s.timestep = std::max(s.timestep - 1, 0);
  else
    return false;
  return true;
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
    if (changed) p->sender.request_locked();
  }
  if (changed) GST_DEBUG_OBJECT(self, "navigation: new camera request");
  // Consumed: the camera is the server's business, not the local upstream's.
  gst_event_unref(event);
  return TRUE;
}

// The view's height, the scale of a pan drag (the events' coordinates are the
// video's pixels).
static gboolean gst_volray_nav_set_caps(GstBaseTransform *trans, GstCaps *incaps, GstCaps *) {
  GstVolrayNav *self = GST_VOLRAY_NAV(trans);
  gint height = 0;
  const GstStructure *st = gst_caps_get_size(incaps) > 0 ? gst_caps_get_structure(incaps, 0) : nullptr;
  if (st && gst_structure_get_int(st, "height", &height)) {
    std::lock_guard<std::mutex> guard(self->priv->lock);
    self->priv->navigation.set_view_height(height);
  }
  return TRUE;
}

// ---- latency ---------------------------------------------------------------

// The request echo a buffer carries, 0 when none.
static guint32 buffer_echo(GstBuffer *buf) {
  if (gst_meta_get_info("GstVolrayEcho")) {  // registered by balancedec (a GstCustomMeta)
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
  p->sender.buffer_passed();
  const guint32 echo = buffer_echo(buf);
  if (echo == 0) return GST_FLOW_OK;
  std::optional<RequestLatency::Answer> a;
  {
    std::lock_guard<std::mutex> guard(p->lock);
    a = p->latency.frame(echo, g_get_monotonic_time());
  }
  if (!a) return GST_FLOW_OK;
  const FrameRequest &r = a->request;
  GstStructure *msg = gst_structure_new(
      "volraynav-latency", "sequence", G_TYPE_UINT, r.sequence, "latency", G_TYPE_UINT64,
      static_cast<guint64>(a->latency_us) * GST_USECOND, "coalesced", G_TYPE_UINT, a->coalesced, "pts", G_TYPE_UINT64,
      GST_BUFFER_PTS(buf), "azimuth", G_TYPE_DOUBLE, r.azimuth, "elevation", G_TYPE_DOUBLE, r.elevation, "distance",
      G_TYPE_DOUBLE, r.distance, "fov", G_TYPE_DOUBLE, r.fov, "focal-x", G_TYPE_DOUBLE, r.focal[0], "focal-y",
      G_TYPE_DOUBLE, r.focal[1], "focal-z", G_TYPE_DOUBLE, r.focal[2], nullptr);
  GST_DEBUG_OBJECT(self, "%" GST_PTR_FORMAT, msg);
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), msg));
  return GST_FLOW_OK;
}

// ---- start / stop, properties -----------------------------------------------

static gboolean gst_volray_nav_start(GstBaseTransform *trans) {
  GstVolrayNav *self = GST_VOLRAY_NAV(trans);
  NavPrivate *p = self->priv;
  bool over_rtsp, send_view;
  {
    std::lock_guard<std::mutex> guard(p->lock);
    // A random id per session: a client that returns is a new client, so the
    // server's replay filter does not hold its restarted sequence against it.
    p->client_id = p->settings.client_id ? p->settings.client_id : (g_random_int() | 1u);
    p->sequence = 0;
    p->latency.reset();
    over_rtsp = p->settings.protocol == static_cast<int>(NavProtocol::Rtsp);
    send_view = over_rtsp || p->settings.view_set;
    GST_INFO_OBJECT(self, "client %08x sends requests to %s:%u", p->client_id, p->settings.host.c_str(),
                    p->settings.port);
  }
  // Over RTSP the session is this client's own: its first request asks for
  // the camera of the properties (sent once the session plays; retried).  Over
  // UDP and TCP the same when a view property was set (azimuth=120 at launch).
  p->sender.start(send_view);
  return TRUE;
}

static gboolean gst_volray_nav_stop(GstBaseTransform *trans) {
  GST_VOLRAY_NAV(trans)->priv->sender.stop();
  return TRUE;
}

// Requests over RTSP only while PLAYING; leaving PLAYING waits (at most
// RtspTransport::kReplyTimeoutUs) for the SET_PARAMETER in flight, so rtspsrc,
// which changes state after this element, has no parameter command queued.
static GstStateChangeReturn gst_volray_nav_change_state(GstElement *element, GstStateChange transition) {
  NavPrivate *p = GST_VOLRAY_NAV(element)->priv;
  if (transition == GST_STATE_CHANGE_PLAYING_TO_PAUSED) {
    std::unique_lock<std::mutex> guard(p->lock);
    p->sender.set_playing_locked(false, guard);
  }
  const GstStateChangeReturn ret = GST_ELEMENT_CLASS(parent_class)->change_state(element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_PLAYING && ret != GST_STATE_CHANGE_FAILURE) {
    std::unique_lock<std::mutex> guard(p->lock);
    p->sender.set_playing_locked(true, guard);
  }
  return ret;
}

static GstStructure *nav_stats(NavPrivate *p) {
  const RequestLatency::Stats &l = p->latency.stats();
  const RequestSenderStats &s = p->sender.stats_locked();
  const auto ns = [&l](int64_t us) {
    return l.answered ? static_cast<guint64>(us) * GST_USECOND : GST_CLOCK_TIME_NONE;
  };
  const GstClockTime mean =
      l.answered ? static_cast<guint64>(l.sum_us) * GST_USECOND / l.answered : GST_CLOCK_TIME_NONE;
  return gst_structure_new("application/x-volraynav-stats", "client-id", G_TYPE_UINT, p->client_id, "sent",
                           G_TYPE_UINT64, s.sent, "send-errors", G_TYPE_UINT64, s.send_errors, "connects",
                           G_TYPE_UINT64, s.connects, "answered", G_TYPE_UINT64, l.answered, "coalesced", G_TYPE_UINT64,
                           l.coalesced, "latency-last", G_TYPE_UINT64, ns(l.last_us), "latency-min", G_TYPE_UINT64,
                           ns(l.min_us), "latency-max", G_TYPE_UINT64, ns(l.max_us), "latency-mean", G_TYPE_UINT64,
                           mean, nullptr);
}

static void gst_volray_nav_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec) {
  NavPrivate *p = GST_VOLRAY_NAV(object)->priv;
  std::lock_guard<std::mutex> guard(p->lock);
  NavSettings &s = p->settings;
  bool send = false;  // a view setting changed: tell the server (while running)
  if (CameraProps::set(PROP_CAMERA, prop_id, value, s.camera)) {
    send = s.view_set = true;
  } else if (prop_id == PROP_RTSP_SOURCE) {
    auto *e = static_cast<GstElement *>(g_value_dup_object(value));
    s.rtsp_source = e ? std::shared_ptr<GstElement>(e, [](GstElement *o) { gst_object_unref(o); }) : nullptr;
  } else if (const Row *row = prop_find(kRows, G_N_ELEMENTS(kRows), prop_id)) {
    send = prop_set(*row, s, value) && row->new_frame;
  } else {
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
  }
  if (send && p->sender.running_locked()) p->sender.request_locked();
}

static void gst_volray_nav_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  NavPrivate *p = GST_VOLRAY_NAV(object)->priv;
  std::lock_guard<std::mutex> guard(p->lock);
  const NavSettings &s = p->settings;
  if (CameraProps::get(PROP_CAMERA, prop_id, value, s.camera)) return;
  switch (prop_id) {
    case PROP_CLIENT_ID:
      g_value_set_uint(value, p->sender.running_locked() ? p->client_id : s.client_id);
      return;
    case PROP_STATS:
      g_value_take_boxed(value, nav_stats(p));
      return;
    case PROP_RTSP_SOURCE:
      g_value_set_object(value, s.rtsp_source.get());
      return;
    default:
      break;
  }
  if (const Row *row = prop_find(kRows, G_N_ELEMENTS(kRows), prop_id))
    prop_get(*row, s, value);
  else
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
}

static void gst_volray_nav_finalize(GObject *object) {
  GstVolrayNav *self = GST_VOLRAY_NAV(object);
  gst_volray_nav_stop(GST_BASE_TRANSFORM(self));
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS(parent_class)->finalize(object);
}

static void gst_volray_nav_init(GstVolrayNav *self) {
  self->priv = new NavPrivate(GST_ELEMENT(self));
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

  prop_install(gobject_class, kRows, G_N_ELEMENTS(kRows));
  CameraProps::install(gobject_class, PROP_CAMERA);
  g_object_class_install_property(
      gobject_class, PROP_STATS,
      g_param_spec_boxed(
          "stats", "Statistics",
          "Requests sent, send errors, TCP connects, requests answered by a frame, coalesced requests, and "
          "the response latency (ns: last, min, max, mean; request sent to answering frame here)",
          GST_TYPE_STRUCTURE, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  // The application wires the RTSP source; unset, volraynav looks upstream
  // for an element with rtspsrc's set-parameter action signal.
  g_object_class_install_property(
      gobject_class, PROP_RTSP_SOURCE,
      g_param_spec_object(
          "rtsp-source", "RTSP source",
          "protocol=rtsp: the element whose set-parameter action signal sends the requests "
          "(an rtspsrc); unset: the first such element upstream",
          GST_TYPE_ELEMENT,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));

  gst_element_class_set_static_metadata(
      element_class, "Remote volume navigation", "Filter/Video",
      "Turns navigation events into frame requests for a remote volraysrc and measures the response latency",
      "gst-balance developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR(gst_volray_nav_start);
  trans_class->stop = GST_DEBUG_FUNCPTR(gst_volray_nav_stop);
  trans_class->src_event = GST_DEBUG_FUNCPTR(gst_volray_nav_src_event);
  trans_class->set_caps = GST_DEBUG_FUNCPTR(gst_volray_nav_set_caps);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR(gst_volray_nav_transform_ip);
  trans_class->passthrough_on_same_caps = TRUE;

  GST_DEBUG_CATEGORY_INIT(gst_volray_nav_debug, "volraynav", 0, "remote volume navigation");
}
