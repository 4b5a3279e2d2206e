// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-volraysrc
 * @title: volraysrc
 *
 * Renders a scalar volume -- a file, a %d time series, or a built-in dataset --
 * progressively with GLSL raycasting in a headless EGL context.  Every frame
 * request (a property change, a navigation event, or a remote request arriving
 * on request-port) starts a frame that refines block by block: steered by a
 * downstream controller such as balanceenc (gst/steering.h) one buffer per
 * iteration, otherwise one finished frame within frame-time.  Each buffer
 * carries a GstVolrayMeta (gst/gstvolraymeta.h) with the level of every block.
 * A finished frame is shown again at the frame rate until something new is
 * asked for.  num-buffers counts frames (finished ones and their repeats), not
 * the refinement iterations of a steered frame.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 volraysrc is-live=true dataset=supernova ! video/x-raw,width=640,height=360,framerate=30/1 !
 * videoconvert ! autovideosink
 * ]| renders the built-in supernova dataset live; drag in the window to orbit it
 * around its focal point (`focal-point`), shift-drag or middle-drag to pan it,
 * scroll or +/- to zoom; arrow keys turn, shift+arrows pan, `r` resets the view.
 */
// The element: negotiation, events, start / stop and create().  The pieces it
// delegates to:
//   gst/volraysrc_settings.h      the settings and the property table
//   gst/volray_camera_props.h     the camera properties and navigation (volraynav's too)
//   gst/volraysrc_remote.h        remote frame requests
//   gst/volraysrc_stream.h        the streaming state and one iteration's work
//   gst/volray_frame_scheduler.h  steering handshake, repeat and clock waits, timestamps
#include "gst/gstvolraysrc.h"

#include <gst/video/video.h>

#include <memory>
#include <mutex>
#include <optional>

#include "gst/gstbalanceelements.h"
#include "gst/gstvolraymeta.h"
#include "gst/steering.h"
#include "gst/volray_camera_props.h"
#include "gst/volraysrc_remote.h"
#include "gst/volraysrc_settings.h"
#include "gst/volraysrc_stream.h"
#include "render/io/volume.h"
#include "render/volume_cache.h"

// Not static: the files above log in it too.
GST_DEBUG_CATEGORY(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

using namespace balance;

#define DEFAULT_WIDTH 640
#define DEFAULT_HEIGHT 360

struct VolraySrcPrivate {
  explicit VolraySrcPrivate(GstVolraySrc *self);

  std::mutex lock;  // guards settings, the request state, `stream` for other threads
  VolraySrcSettings settings;
  guint64 request_serial = 1;   // bumped by every change that needs a new frame
  guint64 request_time = 0;     // g_get_monotonic_time() in ns of the newest request
  CameraNavigation navigation;  // mouse and keyboard bindings of the camera (under lock)
  RemoteRequests requests;      // remote frame requests (started with the stream)

  // After `lock`: the scheduler in it shares the lock.  Only start() and stop()
  // set it, under the lock; they never run during create().
  std::unique_ptr<VolrayStream> stream;
};

struct _GstVolraySrc {
  GstPushSrc parent;
  VolraySrcPrivate *priv;
};

#define gst_volray_src_parent_class parent_class
G_DEFINE_TYPE(GstVolraySrc, gst_volray_src, GST_TYPE_PUSH_SRC);
GST_ELEMENT_REGISTER_DEFINE(volraysrc, "volraysrc", GST_RANK_NONE, GST_TYPE_VOLRAY_SRC);

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("video/x-raw, format = (string) RGBA, width = (int) [ 8, 16384 ], "
                                            "height = (int) [ 8, 16384 ], framerate = (fraction) [ 0/1, 1000/1 ]"));

static GParamSpec *request_id_pspec = nullptr;

static void gst_volray_src_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_volray_src_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_volray_src_finalize(GObject *object);
static gboolean gst_volray_src_start(GstBaseSrc *bsrc);
static gboolean gst_volray_src_stop(GstBaseSrc *bsrc);
static gboolean gst_volray_src_set_caps(GstBaseSrc *bsrc, GstCaps *caps);
static GstCaps *gst_volray_src_fixate(GstBaseSrc *bsrc, GstCaps *caps);
static gboolean gst_volray_src_event(GstBaseSrc *bsrc, GstEvent *event);
static gboolean gst_volray_src_query(GstBaseSrc *bsrc, GstQuery *query);
static gboolean gst_volray_src_unlock(GstBaseSrc *bsrc);
static gboolean gst_volray_src_unlock_stop(GstBaseSrc *bsrc);
static gboolean gst_volray_src_is_seekable(GstBaseSrc *) { return FALSE; }
static GstFlowReturn gst_volray_src_create(GstPushSrc *psrc, GstBuffer **buf);
static gboolean gst_volray_src_submit_request(GstVolraySrc *self, GBytes *request, const gchar *peer);

static void gst_volray_src_class_init(GstVolraySrcClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSrcClass *basesrc_class = GST_BASE_SRC_CLASS(klass);
  GstPushSrcClass *pushsrc_class = GST_PUSH_SRC_CLASS(klass);

  gobject_class->set_property = gst_volray_src_set_property;
  gobject_class->get_property = gst_volray_src_get_property;
  gobject_class->finalize = gst_volray_src_finalize;

  prop_install(gobject_class, kVolraySrcRows, kVolraySrcRowCount);
  CameraProps::install(gobject_class, PROP_CAMERA);
  const auto read_only = static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  g_object_class_install_property(
      gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean(
          "is-live", "Is live", "Act as a live source", DEFAULT_IS_LIVE,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  request_id_pspec = g_param_spec_uint64("request-id", "Request id", "Serial of the newest frame request (read-only)",
                                         0, G_MAXUINT64, 1, read_only);
  g_object_class_install_property(gobject_class, PROP_REQUEST_ID, request_id_pspec);
  g_object_class_install_property(
      gobject_class, PROP_REQUEST_STATS,
      g_param_spec_boxed("request-stats", "Request statistics",
                         "Frame requests accepted and dropped (malformed, replayed, rejected), TCP connections, "
                         "the bound port and the newest applied request tag",
                         GST_TYPE_STRUCTURE, read_only));
  g_object_class_install_property(
      gobject_class, PROP_VOLUME_CACHE,
      g_param_spec_boxed(
          "volume-cache", "Volume cache",
          "The process-wide cache of loaded volumes all volraysrc share: volumes held now, their voxel bytes, "
          "loads since the start, requests answered from the cache",
          GST_TYPE_STRUCTURE, read_only));

  gst_element_class_set_static_metadata(element_class, "Progressive volume raycaster", "Source/Video",
                                        "Renders a volume progressively with GLSL raycasting (headless EGL)",
                                        "gst-balance developers");
  gst_element_class_add_static_pad_template(element_class, &src_template);

  basesrc_class->start = GST_DEBUG_FUNCPTR(gst_volray_src_start);
  basesrc_class->stop = GST_DEBUG_FUNCPTR(gst_volray_src_stop);
  basesrc_class->set_caps = GST_DEBUG_FUNCPTR(gst_volray_src_set_caps);
  basesrc_class->fixate = GST_DEBUG_FUNCPTR(gst_volray_src_fixate);
  basesrc_class->event = GST_DEBUG_FUNCPTR(gst_volray_src_event);
  basesrc_class->query = GST_DEBUG_FUNCPTR(gst_volray_src_query);
  basesrc_class->unlock = GST_DEBUG_FUNCPTR(gst_volray_src_unlock);
  basesrc_class->unlock_stop = GST_DEBUG_FUNCPTR(gst_volray_src_unlock_stop);
  basesrc_class->is_seekable = GST_DEBUG_FUNCPTR(gst_volray_src_is_seekable);
  pushsrc_class->create = GST_DEBUG_FUNCPTR(gst_volray_src_create);

  /**
   * GstVolraySrc::submit-request:
   * @src: the volraysrc
   * @request: one frame request message (control/frame_request.h, 120 bytes; 96 or 88 for versions 2 and 1)
   * @peer: who sent it, for log messages (may be NULL)
   *
   * A frame request from a back channel of the application's own (the RTSP
   * server's SET_PARAMETER, tools/volray-server), checked, replay-filtered and
   * counted in request-stats exactly like one arriving on request-port.  Only
   * while the element is started (READY to PAUSED and on).
   *
   * Returns: TRUE when the request was applied.
   */
  g_signal_new_class_handler("submit-request", G_TYPE_FROM_CLASS(klass),
                             static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
                             G_CALLBACK(gst_volray_src_submit_request), nullptr, nullptr, nullptr, G_TYPE_BOOLEAN, 2,
                             G_TYPE_BYTES, G_TYPE_STRING);

  GST_DEBUG_CATEGORY_INIT(gst_volray_src_debug, "volraysrc", 0, "volume raycasting source");
}

static void bump_request(VolraySrcPrivate *priv);

// A remote request changes the settings like a property does.
VolraySrcPrivate::VolraySrcPrivate(GstVolraySrc *self)
    : requests(GST_ELEMENT(self), {lock, settings, [this] { bump_request(this); },
                                   [self] { g_object_notify_by_pspec(G_OBJECT(self), request_id_pspec); }}) {}

static void gst_volray_src_init(GstVolraySrc *self) {
  self->priv = new VolraySrcPrivate(self);
  gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
  gst_base_src_set_live(GST_BASE_SRC(self), DEFAULT_IS_LIVE);
}

static void gst_volray_src_finalize(GObject *object) {
  GstVolraySrc *self = GST_VOLRAY_SRC(object);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS(parent_class)->finalize(object);
}

// A new frame request (priv->lock held): remember when it was made, and wake a
// live source waiting to repeat the previous frame so the request renders now.
static void bump_request(VolraySrcPrivate *priv) {
  priv->request_serial++;
  priv->request_time = static_cast<guint64>(g_get_monotonic_time()) * 1000;
  if (priv->stream) priv->stream->scheduler.wake_locked();
}

static void gst_volray_src_set_property(GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec) {
  GstVolraySrc *self = GST_VOLRAY_SRC(object);
  VolraySrcPrivate *priv = self->priv;
  if (prop_id == PROP_IS_LIVE) {
    gst_base_src_set_live(GST_BASE_SRC(self), g_value_get_boolean(value));
    return;
  }
  bool changed = false;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    if (CameraProps::set(PROP_CAMERA, prop_id, value, priv->settings.camera))
      changed = true;
    else if (const VolraySrcRow *row = prop_find(kVolraySrcRows, kVolraySrcRowCount, prop_id))
      changed = prop_set(*row, priv->settings, value) && row->new_frame;
    else
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    if (changed) bump_request(priv);
  }
  if (changed) g_object_notify_by_pspec(object, request_id_pspec);
}

static GstStructure *volume_cache_stats() {
  const VolumeCache::Stats st = VolumeCache::stats();
  return gst_structure_new("application/x-volray-volume-cache", "live", G_TYPE_UINT64, static_cast<guint64>(st.live),
                           "live-bytes", G_TYPE_UINT64, static_cast<guint64>(st.live_bytes), "loads", G_TYPE_UINT64,
                           static_cast<guint64>(st.loads), "hits", G_TYPE_UINT64, static_cast<guint64>(st.hits),
                           nullptr);
}

static void gst_volray_src_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  GstVolraySrc *self = GST_VOLRAY_SRC(object);
  VolraySrcPrivate *priv = self->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  const VolraySrcSettings &s = priv->settings;
  if (CameraProps::get(PROP_CAMERA, prop_id, value, s.camera)) return;
  if (const VolraySrcRow *row = prop_find(kVolraySrcRows, kVolraySrcRowCount, prop_id)) return prop_get(*row, s, value);
  switch (prop_id) {
    case PROP_IS_LIVE:
      g_value_set_boolean(value, gst_base_src_is_live(GST_BASE_SRC(self)));
      break;
    case PROP_REQUEST_ID:
      g_value_set_uint64(value, priv->request_serial);
      break;
    case PROP_REQUEST_STATS:
      g_value_take_boxed(value, priv->requests.stats_locked());
      break;
    case PROP_VOLUME_CACHE:
      g_value_take_boxed(value, volume_cache_stats());
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
}

static gboolean gst_volray_src_submit_request(GstVolraySrc *self, GBytes *request, const gchar *peer) {
  return self->priv->requests.submit(request, peer) ? TRUE : FALSE;
}

// ---- start / stop --------------------------------------------------------

// Takes the stream away from the other threads, then drops it (outside the
// lock: the GL objects go with their context current).
static void drop_stream(VolraySrcPrivate *priv) {
  std::unique_ptr<VolrayStream> stream;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    stream = std::move(priv->stream);
  }
  stream.reset();
}

static gboolean gst_volray_src_start(GstBaseSrc *bsrc) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  VolraySrcPrivate *priv = self->priv;
  VolraySrcSettings s;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    s = priv->settings;
    // Settings made before the stream are no request: the first frame's latency
    // budget starts when it is rendered (request_time 0 = unknown).
    priv->request_time = 0;
  }
  std::unique_ptr<VolrayStream> stream = VolrayStream::open(GST_ELEMENT(self), priv->lock, s);
  if (!stream) return FALSE;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    priv->stream = std::move(stream);
  }
  if (priv->requests.start()) return TRUE;
  drop_stream(priv);  // GstBaseSrc calls no stop() after a failed start()
  return FALSE;
}

static gboolean gst_volray_src_stop(GstBaseSrc *bsrc) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  self->priv->requests.stop();  // outside the lock: the callback takes it
  drop_stream(self->priv);
  return TRUE;
}

// ---- caps ------------------------------------------------------------------

static GstCaps *gst_volray_src_fixate(GstBaseSrc *bsrc, GstCaps *caps) {
  caps = gst_caps_make_writable(caps);
  GstStructure *st = gst_caps_get_structure(caps, 0);
  gst_structure_fixate_field_nearest_int(st, "width", DEFAULT_WIDTH);
  gst_structure_fixate_field_nearest_int(st, "height", DEFAULT_HEIGHT);
  gst_structure_fixate_field_nearest_fraction(st, "framerate", 30, 1);
  return GST_BASE_SRC_CLASS(parent_class)->fixate(bsrc, caps);
}

// Streaming thread (GstBaseSrc negotiates under the pad's stream lock).
static gboolean gst_volray_src_set_caps(GstBaseSrc *bsrc, GstCaps *caps) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  VolraySrcPrivate *priv = self->priv;
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, caps)) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Invalid caps."), ("%" GST_PTR_FORMAT, caps));
    return FALSE;
  }
  VolrayStream *stream = priv->stream.get();
  if (!stream) {
    GST_DEBUG_OBJECT(self, "caps without a stream (not started)");
    return FALSE;
  }
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    stream->info = info;
  }
  stream->resize_pending = true;
  stream->scheduler.caps_changed(info);
  return TRUE;
}

// ---- events: navigation and steering plans ------------------------------

// A plan from the controller (upstream thread): kept when it answers the
// iteration the streaming thread awaits (volray_frame_scheduler.h).
static void store_plan(GstVolraySrc *self, GstEvent *event) {
  VolraySrcPrivate *priv = self->priv;
  SteeringPlan plan;
  if (!parse_plan_event(event, plan)) {
    GST_WARNING_OBJECT(self, "ignoring malformed plan %" GST_PTR_FORMAT, gst_event_get_structure(event));
    return;
  }
  std::lock_guard<std::mutex> guard(priv->lock);
  if (priv->stream) priv->stream->scheduler.store_plan_locked(std::move(plan));
}

static gboolean gst_volray_src_event(GstBaseSrc *bsrc, GstEvent *event) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  VolraySrcPrivate *priv = self->priv;
  if (GST_EVENT_TYPE(event) == GST_EVENT_NAVIGATION) {
    {
      std::lock_guard<std::mutex> guard(priv->lock);
      if (priv->stream) priv->navigation.set_view_height(GST_VIDEO_INFO_HEIGHT(&priv->stream->info));
      if (priv->navigation.apply(event, priv->settings.camera)) bump_request(priv);
    }
    g_object_notify_by_pspec(G_OBJECT(self), request_id_pspec);
    return TRUE;
  }
  if (volray_plan_event_is(event)) {
    store_plan(self, event);
    return TRUE;
  }
  return GST_BASE_SRC_CLASS(parent_class)->event(bsrc, event);
}

static gboolean gst_volray_src_query(GstBaseSrc *bsrc, GstQuery *query) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  VolraySrcPrivate *priv = self->priv;
  if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY && gst_base_src_is_live(bsrc)) {
    guint ms;
    GstClockTime frame = 0;  // before caps: unknown
    {
      std::lock_guard<std::mutex> guard(priv->lock);
      ms = priv->settings.frame_time_ms;
      if (priv->stream) {
        const GstClockTime d = frame_duration(priv->stream->info);
        if (GST_CLOCK_TIME_IS_VALID(d)) frame = d;
      }
    }
    // A frame is rendered within frame-time of its request (one frame when unbounded).
    const GstClockTime min = ms > 0 ? ms * GST_MSECOND : frame;
    gst_query_set_latency(query, TRUE, min, GST_CLOCK_TIME_NONE);
    return TRUE;
  }
  return GST_BASE_SRC_CLASS(parent_class)->query(bsrc, query);
}

// unlock / unlock_stop: end and allow again the waits of create() (a plan, the
// clock before a repeat).
static gboolean gst_volray_src_unlock(GstBaseSrc *bsrc) {
  VolraySrcPrivate *priv = GST_VOLRAY_SRC(bsrc)->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  if (priv->stream) priv->stream->scheduler.set_flushing_locked(true);
  return TRUE;
}

static gboolean gst_volray_src_unlock_stop(GstBaseSrc *bsrc) {
  VolraySrcPrivate *priv = GST_VOLRAY_SRC(bsrc)->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  if (priv->stream) priv->stream->scheduler.set_flushing_locked(false);
  return TRUE;
}

// ---- streaming -------------------------------------------------------------

namespace {

// What a frame is asked with: the settings and the newest request, copied
// under the lock.
struct Request {
  VolraySrcSettings settings;
  guint64 serial = 0;
  RemoteTags remote;
};

}  // namespace

static Request current_request(VolraySrcPrivate *priv) {
  std::lock_guard<std::mutex> guard(priv->lock);
  return Request{priv->settings, priv->request_serial, priv->requests.tags_locked()};
}

static guint plan_timeout_ms(VolraySrcPrivate *priv) {
  std::lock_guard<std::mutex> guard(priv->lock);
  return priv->settings.plan_timeout_ms;
}

// Starts the frame of `req`.  A moving camera path asks for its frame now;
// otherwise the newest request did.
static void start_frame(VolraySrcPrivate *priv, VolrayStream &stream, const Request &req, bool path_moved) {
  guint64 request_time;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    request_time = path_moved ? static_cast<guint64>(g_get_monotonic_time()) * 1000 : priv->request_time;
  }
  stream.start_frame(req.settings, req.serial, request_time, req.remote.request);
}

// A request for the view the finished frame shows (the same camera and
// scene under a new request id: volraynav asking again, a web page): the
// frame answers it as it stands and refines on (gst/volraysrc_view.h).
static bool answer_same_view(VolraySrcPrivate *priv, VolrayStream &stream, const Request &req) {
  guint64 request_time;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    request_time = priv->request_time;
  }
  return stream.answer_same_view(req.settings, req.serial, request_time, req.remote.request);
}

// Whether a request came after the one of serial `seen` (takes the lock).
static std::function<bool()> asked_since(VolraySrcPrivate *priv, guint64 seen) {
  return [priv, seen] {
    std::lock_guard<std::mutex> guard(priv->lock);
    return priv->request_serial != seen;
  };
}

// The client's newest latency report (as of `req`) on the buffer's meta.
static void stamp_report(const Request &req, GstBuffer *buf) {
  GstVolrayMeta *meta = buf ? gst_buffer_get_volray_meta(buf) : nullptr;
  if (!meta) return;
  meta->reported_request = req.remote.reported;
  meta->reported_latency = req.remote.reported_latency;
}

// num-buffers counts the frames a user sees (finished frames and their
// repeats), not refinement iterations: GstBaseSrc took one from
// num_buffers_left before create(), an iteration that leaves its frame
// unfinished gives it back.  Same thread as GstBaseSrc's count.
static void count_frames_not_iterations(GstBaseSrc *src, GstBuffer *buf) {
  const GstVolrayMeta *meta = gst_buffer_get_volray_meta(buf);
  if (meta && !meta->final && src->num_buffers_left >= 0) src->num_buffers_left++;
}

static GstFlowReturn gst_volray_src_create(GstPushSrc *psrc, GstBuffer **outbuf) {
  GstVolraySrc *self = GST_VOLRAY_SRC(psrc);
  VolraySrcPrivate *priv = self->priv;
  VolrayStream *stream = priv->stream.get();  // start() and stop() never run meanwhile
  if (!stream) return GST_FLOW_FLUSHING;
  FrameScheduler &sched = stream->scheduler;
  sched.query_steering();
  stream->renderer->set_samples_only(sched.samples_only());

  // A steered frame in progress: the controller's plan for its next iteration.
  std::optional<SteeringPlan> plan;
  const gint64 wait_start = g_get_monotonic_time();
  if (!sched.wait_for_plan(plan_timeout_ms(priv), plan)) return GST_FLOW_FLUSHING;
  stream->plan_wait = volray_since(wait_start);

  Request req = current_request(priv);
  const bool path_moved = stream->follow_camera_path(req.settings);
  try {
    EglContext::ScopedCurrent current(*stream->egl);
    stream->apply_resize();
    if (sched.frame_done()) {
      if (!path_moved && !sched.shows(req.serial) && answer_same_view(priv, *stream, req)) {
        // Asked again for the view shown: answered now, by its next repeat.
        *outbuf = stream->repeat_frame(req.settings, asked_since(priv, req.serial));
        stamp_report(req, *outbuf);
        return GST_FLOW_OK;
      }
      if (sched.shows(req.serial) && !path_moved) {
        // Nothing new was asked for: show the finished frame again, at the frame
        // rate -- unless a request arrives meanwhile, which renders at once.
        // One made since `req` was read counts too (the wait does not begin).
        const guint64 seen = req.serial;
        const WaitResult w = sched.wait_for_repeat([priv, seen] { return priv->request_serial != seen; });
        if (w == WaitResult::kFlushing) return GST_FLOW_FLUSHING;
        // Read again after any wait: a request may also have come just after
        // the frame period ended, and then renders now instead of after a repeat.
        const OrbitCamera path_camera = req.settings.camera;
        req = current_request(priv);
        if (stream->camera_path) req.settings.camera = path_camera;  // the path's pose stays in charge
        if (sched.shows(req.serial) || answer_same_view(priv, *stream, req)) {
          *outbuf = stream->repeat_frame(req.settings, asked_since(priv, req.serial));
          stamp_report(req, *outbuf);
          return GST_FLOW_OK;
        }
      }
      start_frame(priv, *stream, req, path_moved);
    }
    *outbuf = stream->render_iteration(req.settings, plan);
    stamp_report(req, *outbuf);
    count_frames_not_iterations(GST_BASE_SRC(self), *outbuf);
  } catch (const VolumeError &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, READ, ("Could not load time step %d.", req.settings.timestep), ("%s", e.what()));
    return GST_FLOW_ERROR;
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Rendering failed."), ("%s", e.what()));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}
