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
 * asked for.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 volraysrc is-live=true dataset=supernova ! video/x-raw,width=640,height=360,framerate=30/1 !
 * videoconvert ! autovideosink
 * ]| renders the built-in supernova dataset live; drag in the window to orbit it,
 * scroll to zoom.
 */
// The element: properties, negotiation, navigation, remote requests and the
// base-class methods.  The pieces it delegates to:
//   render/scene_cache.h          the volume and transfer function cache, the Scene
//   gst/volray_frame_scheduler.h  steering handshake, repeat and clock waits, timestamps
//   render/renderer.h             the progressive renderer itself
#include "gst/gstvolraysrc.h"

#include <gst/video/navigation.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "gst/gst_raii.h"
#include "gst/gstbalanceelements.h"
#include "gst/gstvolraymeta.h"
#include "gst/steering.h"
#include "gst/volray_frame_scheduler.h"
#include "gst/volray_request_receiver.h"
#include "render/camera_navigation.h"
#include "render/egl_context.h"
#include "render/io/camera_path.h"
#include "render/io/datasets.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "render/scene_cache.h"
#include "render/volume_cache.h"

// Not static: gst/volray_frame_scheduler.cpp logs in it too.
GST_DEBUG_CATEGORY(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

using namespace balance;

enum {
  PROP_0,
  PROP_LOCATION,
  PROP_DATASET,
  PROP_DATASET_SIZE,
  PROP_RAW_WIDTH,
  PROP_RAW_HEIGHT,
  PROP_RAW_DEPTH,
  PROP_RAW_TYPE,
  PROP_RAW_BIG_ENDIAN,
  PROP_RAW_SKIP,
  PROP_RAW_SPACING,
  PROP_TIMESTEP,
  PROP_WINDOW_MIN,
  PROP_WINDOW_MAX,
  PROP_TRANSFER_FUNCTION,
  PROP_SHADING,
  PROP_JITTER,
  PROP_CLIP_BOX,
  PROP_STEP,
  PROP_AZIMUTH,
  PROP_ELEVATION,
  PROP_DISTANCE,
  PROP_FOV,
  PROP_CAMERA_PATH,
  PROP_FRAME_TIME,
  PROP_PLAN_TIMEOUT,
  PROP_IS_LIVE,
  PROP_EGL_DEVICE,
  PROP_BACKGROUND,
  PROP_REQUEST_ID,
  // Remote frame requests (back channel, see "remote frame requests" below).
  PROP_REQUEST_PORT,
  PROP_REQUEST_ADDRESS,
  PROP_REQUEST_PROTOCOL,
  PROP_REQUEST_STATS,
  PROP_VOLUME_CACHE,
};

#define DEFAULT_LOCATION nullptr
#define DEFAULT_DATASET "marschner-lobb"
#define DEFAULT_DATASET_SIZE 64
#define DEFAULT_RAW_TYPE "u8"
#define DEFAULT_RAW_SPACING "1,1,1"
#define DEFAULT_TIMESTEP 0
#define DEFAULT_WINDOW 0.0
#define DEFAULT_TRANSFER_FUNCTION "auto"
#define DEFAULT_SHADING TRUE
#define DEFAULT_JITTER FALSE
#define DEFAULT_CLIP_BOX ""
#define DEFAULT_STEP 0.5
#define DEFAULT_AZIMUTH 30.0
#define DEFAULT_ELEVATION 20.0
#define DEFAULT_DISTANCE 2.2
#define DEFAULT_FOV 35.0
#define DEFAULT_FRAME_TIME 100
#define DEFAULT_PLAN_TIMEOUT 1000
#define DEFAULT_IS_LIVE FALSE
#define DEFAULT_EGL_DEVICE -1
#define DEFAULT_BACKGROUND 0x000000
#define DEFAULT_WIDTH 640
#define DEFAULT_HEIGHT 360
enum { GST_VOLRAY_REQUEST_UDP, GST_VOLRAY_REQUEST_TCP };  // request-protocol
#define DEFAULT_REQUEST_PORT 0
#define DEFAULT_REQUEST_ADDRESS "0.0.0.0"
#define DEFAULT_REQUEST_PROTOCOL GST_VOLRAY_REQUEST_UDP

namespace {

// Everything a user sets; copied once per frame under the object lock.  What
// describes the scene is SceneSettings' (render/scene_cache.h); the rest is the
// element's.
struct Settings : SceneSettings {
  std::string raw_spacing = DEFAULT_RAW_SPACING;
  std::string clip_box = DEFAULT_CLIP_BOX;
  std::string camera_path;
  guint frame_time_ms = DEFAULT_FRAME_TIME;
  guint plan_timeout_ms = DEFAULT_PLAN_TIMEOUT;
  int egl_device = DEFAULT_EGL_DEVICE;

  Settings() {
    dataset = DEFAULT_DATASET;
    dataset_size = DEFAULT_DATASET_SIZE;
    timestep = DEFAULT_TIMESTEP;
    window_min = window_max = DEFAULT_WINDOW;
    transfer_function = DEFAULT_TRANSFER_FUNCTION;
    features.shading = DEFAULT_SHADING;
    features.jitter = DEFAULT_JITTER;
    step = DEFAULT_STEP;
    camera.azimuth = DEFAULT_AZIMUTH;
    camera.elevation = DEFAULT_ELEVATION;
    camera.distance = DEFAULT_DISTANCE;
    camera.fov = DEFAULT_FOV;
    background = DEFAULT_BACKGROUND;
  }
};

bool parse_floats(const std::string &text, std::vector<float> &out, size_t count) {
  std::vector<float> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const float f = std::stof(item, &used);
      if (!std::isfinite(f)) return false;
      v.push_back(f);
    } catch (...) {
      return false;
    }
  }
  if (v.size() != count) return false;
  out = v;
  return true;
}

// The renderer as the scene cache's upload target (called with its context current).
class RendererTarget : public SceneTarget {
 public:
  explicit RendererTarget(ProgressiveRenderer &renderer) : renderer_(renderer) {}
  // One texture per volume for all sessions of the process (render/volume_texture_cache.h).
  void set_volume(const std::shared_ptr<const Volume> &volume) override { renderer_.set_volume(volume); }
  void set_transfer_function(const TransferFunction &tf) override { renderer_.set_transfer_function(tf); }

 private:
  ProgressiveRenderer &renderer_;
};

}  // namespace

// Everything that lives only while streaming: made by start(), dropped by stop().
// The streaming thread uses it freely; other threads reach it (info, the
// scheduler's *_locked methods) only under priv->lock.
struct VolrayStream {
  VolrayStream(GstVolraySrc *src, std::mutex &lock, std::vector<std::string> series)
      : owner(src), scenes(std::move(series)), scheduler(GST_BASE_SRC(src), lock) {
    gst_video_info_init(&info);
  }
  ~VolrayStream();
  VolrayStream(const VolrayStream &) = delete;
  VolrayStream &operator=(const VolrayStream &) = delete;

  GstVolraySrc *owner;  // for log messages
  std::unique_ptr<EglContext> egl;
  std::unique_ptr<ProgressiveRenderer> renderer;
  SceneCache scenes;
  FrameScheduler scheduler;
  std::optional<CameraPath> camera_path;
  GstVideoInfo info;  // the negotiated caps (written under priv->lock: query() reads it)
  bool resize_pending = true;
  OrbitCamera frame_camera;   // camera of the frame being refined or shown
  std::vector<guint8> image;  // the latest resolved image
  // Cost parts of the iteration being built (GstVolrayMeta, docs/iteration-cost.md).
  GstClockTime plan_wait = 0, resolve_time = 0;
  // Output buffers of the negotiated size, reused: a fresh 2.4 MB allocation per
  // iteration of a 1024x600 frame costs its page faults every time.
  GstBufferPool *pool = nullptr;
};

static GstClockTime since(gint64 start_us) {
  return static_cast<GstClockTime>(std::max<gint64>(0, g_get_monotonic_time() - start_us)) * GST_USECOND;
}

VolrayStream::~VolrayStream() {
  if (pool) {
    gst_buffer_pool_set_active(pool, FALSE);
    gst_object_unref(pool);
  }
  if (!egl || !renderer) return;
  try {
    EglContext::ScopedCurrent current(*egl);
    renderer.reset();  // GL objects go with their context current
  } catch (const std::exception &e) {
    GST_WARNING_OBJECT(owner, "releasing GL objects: %s", e.what());
  }
}

struct VolraySrcPrivate {
  std::mutex lock;  // guards settings, the request state, `stream` for other threads
  Settings settings;
  guint64 request_serial = 1;  // bumped by every change that needs a new frame
  guint64 request_time = 0;    // g_get_monotonic_time() in ns of the newest request

  CameraNavigator navigator;  // mouse and keyboard bindings of the camera

  // Remote frame requests: settings (under lock), the receiver (start/stop), the
  // tag of the newest applied request (under lock).
  guint request_port = DEFAULT_REQUEST_PORT;
  std::string request_address = DEFAULT_REQUEST_ADDRESS;
  gint request_protocol = DEFAULT_REQUEST_PROTOCOL;
  // Shared: submit-request uses it outside the lock while stop() lets go of it.
  std::shared_ptr<RequestReceiver> receiver;
  guint64 remote_tag = 0;
  // The newest latency report of a remote client (under lock): the tag of the
  // request it answers for, and the latency in ns (GstVolrayMeta).
  guint64 reported_tag = 0, reported_latency = 0;

  // After `lock`: the scheduler in it shares the lock.  Only start() and stop()
  // set it, under the lock; they never run during create().
  std::unique_ptr<VolrayStream> stream;
};

static GType gst_volray_request_protocol_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {{GST_VOLRAY_REQUEST_UDP, "One request per UDP datagram", "udp"},
                                      {GST_VOLRAY_REQUEST_TCP, "Requests back to back on TCP connections", "tcp"},
                                      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstVolrayRequestProtocol", values));
  return type;
}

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
static GstStructure *remote_stats(VolraySrcPrivate *priv);
static gboolean gst_volray_src_submit_request(GstVolraySrc *self, GBytes *request, const gchar *peer);

static void gst_volray_src_class_init(GstVolraySrcClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSrcClass *basesrc_class = GST_BASE_SRC_CLASS(klass);
  GstPushSrcClass *pushsrc_class = GST_PUSH_SRC_CLASS(klass);

  gobject_class->set_property = gst_volray_src_set_property;
  gobject_class->get_property = gst_volray_src_get_property;
  gobject_class->finalize = gst_volray_src_finalize;

  const auto rw = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const auto live = static_cast<GParamFlags>(rw | GST_PARAM_MUTABLE_PLAYING);
  const auto ready = static_cast<GParamFlags>(rw | GST_PARAM_MUTABLE_READY);

  g_object_class_install_property(
      gobject_class, PROP_LOCATION,
      g_param_spec_string("location", "Location",
                          "Volume file (.nii, .nii.gz, .nrrd, .nhdr, .raw); a %d in the name loads a time "
                          "series. Unset: the built-in dataset",
                          DEFAULT_LOCATION, ready));
  g_object_class_install_property(
      gobject_class, PROP_DATASET,
      g_param_spec_string("dataset", "Dataset",
                          "Built-in procedural dataset used when location is unset (marschner-lobb, supernova, "
                          "rayleigh-taylor, sphere)",
                          DEFAULT_DATASET, ready));
  g_object_class_install_property(
      gobject_class, PROP_DATASET_SIZE,
      g_param_spec_int("dataset-size", "Dataset size", "Edge length in voxels of the built-in dataset", 4, 1024,
                       DEFAULT_DATASET_SIZE, ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_WIDTH,
      g_param_spec_int("raw-width", "Raw width", "X size of a headerless .raw volume", 0, 65535, 0, ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_HEIGHT,
      g_param_spec_int("raw-height", "Raw height", "Y size of a headerless .raw volume", 0, 65535, 0, ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_DEPTH,
      g_param_spec_int("raw-depth", "Raw depth", "Z size of a headerless .raw volume", 0, 65535, 0, ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_TYPE,
      g_param_spec_string("raw-type", "Raw type", "Sample type of a headerless .raw volume (u8, i16, u16, f32)",
                          DEFAULT_RAW_TYPE, ready));
  g_object_class_install_property(gobject_class, PROP_RAW_BIG_ENDIAN,
                                  g_param_spec_boolean("raw-big-endian", "Raw big endian",
                                                       "Samples of the .raw volume are big endian", FALSE, ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_SKIP,
      g_param_spec_uint64("raw-skip", "Raw header skip", "Bytes to skip before the .raw samples", 0, G_MAXUINT64, 0,
                          ready));
  g_object_class_install_property(
      gobject_class, PROP_RAW_SPACING,
      g_param_spec_string("raw-spacing", "Raw spacing", "Voxel spacing \"x,y,z\" of the .raw volume",
                          DEFAULT_RAW_SPACING, ready));
  g_object_class_install_property(
      gobject_class, PROP_TIMESTEP,
      g_param_spec_int("timestep", "Time step", "Time step of a series location (%d); clamped", 0, G_MAXINT,
                       DEFAULT_TIMESTEP, live));
  g_object_class_install_property(
      gobject_class, PROP_WINDOW_MIN,
      g_param_spec_double("window-min", "Window minimum",
                          "Value mapped to the start of the transfer function (window-min >= window-max: automatic)",
                          -G_MAXDOUBLE, G_MAXDOUBLE, DEFAULT_WINDOW, live));
  g_object_class_install_property(
      gobject_class, PROP_WINDOW_MAX,
      g_param_spec_double("window-max", "Window maximum",
                          "Value mapped to the end of the transfer function (window-min >= window-max: automatic)",
                          -G_MAXDOUBLE, G_MAXDOUBLE, DEFAULT_WINDOW, live));
  g_object_class_install_property(
      gobject_class, PROP_TRANSFER_FUNCTION,
      g_param_spec_string("transfer-function", "Transfer function",
                          "A preset name (grayscale, bone, fire, cool-warm, supernova, iso, interface, ct-soft), "
                          "a control point file, or auto (chosen by dataset)",
                          DEFAULT_TRANSFER_FUNCTION, live));
  g_object_class_install_property(
      gobject_class, PROP_SHADING,
      g_param_spec_boolean("shading", "Shading",
                           "Local lighting from on-the-fly gradients (off: no gradient is fetched)", DEFAULT_SHADING,
                           live));
  g_object_class_install_property(
      gobject_class, PROP_JITTER,
      g_param_spec_boolean("jitter", "Jitter", "Deterministic per-pixel ray start offset", DEFAULT_JITTER, live));
  g_object_class_install_property(
      gobject_class, PROP_CLIP_BOX,
      g_param_spec_string("clip-box", "Clip box",
                          "\"x0,y0,z0,x1,y1,z1\" in [0,1] of the volume box; empty: no clipping", DEFAULT_CLIP_BOX,
                          live));
  g_object_class_install_property(gobject_class, PROP_STEP,
                                  g_param_spec_double("step", "Step", "Reference (level 7) ray step in voxel lengths",
                                                      0.05, 8.0, DEFAULT_STEP, live));
  g_object_class_install_property(gobject_class, PROP_AZIMUTH,
                                  g_param_spec_double("azimuth", "Azimuth", "Orbit camera azimuth (degrees)",
                                                      -G_MAXDOUBLE, G_MAXDOUBLE, DEFAULT_AZIMUTH, live));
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
      gobject_class, PROP_CAMERA_PATH,
      g_param_spec_string("camera-path", "Camera path",
                          "Key frame file (t azimuth elevation distance [fov]) driving the camera", nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_FRAME_TIME,
      g_param_spec_uint("frame-time", "Frame time",
                        "Render budget (ms) per frame when refining on its own; 0: always refine to level 7", 0, 60000,
                        DEFAULT_FRAME_TIME, live));
  g_object_class_install_property(
      gobject_class, PROP_PLAN_TIMEOUT,
      g_param_spec_uint("plan-timeout", "Plan timeout",
                        "How long (ms) to wait for a steering plan before refining on its own", 1, 60000,
                        DEFAULT_PLAN_TIMEOUT, live));
  g_object_class_install_property(
      gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean("is-live", "Is live", "Act as a live source", DEFAULT_IS_LIVE, ready));
  g_object_class_install_property(
      gobject_class, PROP_EGL_DEVICE,
      g_param_spec_int("egl-device", "EGL device",
                       "Index of the EGL device to render on (-1: a GPU if present, else Mesa surfaceless)", -1, 64,
                       DEFAULT_EGL_DEVICE, ready));
  g_object_class_install_property(gobject_class, PROP_BACKGROUND,
                                  g_param_spec_uint("background", "Background", "Background colour 0xRRGGBB", 0,
                                                    0xffffff, DEFAULT_BACKGROUND, live));
  request_id_pspec =
      g_param_spec_uint64("request-id", "Request id", "Serial of the newest frame request (read-only)", 0, G_MAXUINT64,
                          1, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS));
  g_object_class_install_property(gobject_class, PROP_REQUEST_ID, request_id_pspec);
  g_object_class_install_property(
      gobject_class, PROP_REQUEST_PORT,
      g_param_spec_uint("request-port", "Request port",
                        "Port on which to receive frame requests from remote clients (volraynav); 0: off", 0, 65535,
                        DEFAULT_REQUEST_PORT, ready));
  g_object_class_install_property(
      gobject_class, PROP_REQUEST_ADDRESS,
      g_param_spec_string("request-address", "Request address", "Local address to receive frame requests on",
                          DEFAULT_REQUEST_ADDRESS, ready));
  g_object_class_install_property(
      gobject_class, PROP_REQUEST_PROTOCOL,
      g_param_spec_enum("request-protocol", "Request protocol", "Transport of the frame requests",
                        gst_volray_request_protocol_get_type(), DEFAULT_REQUEST_PROTOCOL, ready));
  g_object_class_install_property(
      gobject_class, PROP_REQUEST_STATS,
      g_param_spec_boxed("request-stats", "Request statistics",
                         "Frame requests accepted and dropped (malformed, replayed, rejected), TCP connections, "
                         "the bound port and the newest applied request tag",
                         GST_TYPE_STRUCTURE, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VOLUME_CACHE,
      g_param_spec_boxed(
          "volume-cache", "Volume cache",
          "The process-wide cache of loaded volumes all volraysrc share: volumes held now, their voxel bytes, "
          "loads since the start, requests answered from the cache",
          GST_TYPE_STRUCTURE, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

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
   * @request: one frame request message (control/frame_request.h, 96 bytes; 88 for version 1)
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

static void gst_volray_src_init(GstVolraySrc *self) {
  self->priv = new VolraySrcPrivate();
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
  bool changed = true;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    Settings &s = priv->settings;
    switch (prop_id) {
      case PROP_LOCATION: {
        const gchar *v = g_value_get_string(value);
        s.location = v ? v : "";
        break;
      }
      case PROP_DATASET: {
        const gchar *v = g_value_get_string(value);
        s.dataset = v ? v : DEFAULT_DATASET;
        break;
      }
      case PROP_DATASET_SIZE:
        s.dataset_size = g_value_get_int(value);
        break;
      case PROP_RAW_WIDTH:
        s.raw.nx = g_value_get_int(value);
        break;
      case PROP_RAW_HEIGHT:
        s.raw.ny = g_value_get_int(value);
        break;
      case PROP_RAW_DEPTH:
        s.raw.nz = g_value_get_int(value);
        break;
      case PROP_RAW_TYPE: {
        const gchar *v = g_value_get_string(value);
        try {
          s.raw.type = voxel_type_from_string(v ? v : DEFAULT_RAW_TYPE);
        } catch (const std::exception &e) {
          GST_WARNING_OBJECT(self, "raw-type: %s", e.what());
        }
        break;
      }
      case PROP_RAW_BIG_ENDIAN:
        s.raw.big_endian = g_value_get_boolean(value);
        break;
      case PROP_RAW_SKIP:
        s.raw.header_skip = g_value_get_uint64(value);
        break;
      case PROP_RAW_SPACING: {
        const gchar *v = g_value_get_string(value);
        std::vector<float> f;
        if (v && parse_floats(v, f, 3) && f[0] > 0 && f[1] > 0 && f[2] > 0) {
          s.raw_spacing = v;
          s.raw.spacing = glm::vec3(f[0], f[1], f[2]);
        } else {
          GST_WARNING_OBJECT(self, "raw-spacing must be three positive numbers \"x,y,z\"");
        }
        break;
      }
      case PROP_TIMESTEP:
        s.timestep = g_value_get_int(value);
        break;
      case PROP_WINDOW_MIN:
        s.window_min = g_value_get_double(value);
        break;
      case PROP_WINDOW_MAX:
        s.window_max = g_value_get_double(value);
        break;
      case PROP_TRANSFER_FUNCTION: {
        const gchar *v = g_value_get_string(value);
        s.transfer_function = v ? v : DEFAULT_TRANSFER_FUNCTION;
        break;
      }
      case PROP_SHADING:
        s.features.shading = g_value_get_boolean(value);
        break;
      case PROP_JITTER:
        s.features.jitter = g_value_get_boolean(value);
        break;
      case PROP_CLIP_BOX: {
        const gchar *v = g_value_get_string(value);
        std::vector<float> f;
        if (!v || !*v) {
          s.clip_box.clear();
          s.features.clip = false;
        } else if (parse_floats(v, f, 6) && f[0] < f[3] && f[1] < f[4] && f[2] < f[5]) {
          s.clip_box = v;
          s.clip_lo = glm::clamp(glm::vec3(f[0], f[1], f[2]), 0.0f, 1.0f);
          s.clip_hi = glm::clamp(glm::vec3(f[3], f[4], f[5]), 0.0f, 1.0f);
          s.features.clip = true;
        } else {
          GST_WARNING_OBJECT(self,
                             "clip-box must be \"x0,y0,z0,x1,y1,z1\" with x0<x1, y0<y1, "
                             "z0<z1; keeping the previous box");
          changed = false;
        }
        break;
      }
      case PROP_STEP:
        s.step = g_value_get_double(value);
        break;
      case PROP_AZIMUTH:
        s.camera.azimuth = g_value_get_double(value);
        break;
      case PROP_ELEVATION:
        s.camera.elevation = g_value_get_double(value);
        break;
      case PROP_DISTANCE:
        s.camera.distance = g_value_get_double(value);
        break;
      case PROP_FOV:
        s.camera.fov = g_value_get_double(value);
        break;
      case PROP_CAMERA_PATH: {
        const gchar *v = g_value_get_string(value);
        s.camera_path = v ? v : "";
        break;
      }
      case PROP_FRAME_TIME:
        s.frame_time_ms = g_value_get_uint(value);
        changed = false;
        break;
      case PROP_PLAN_TIMEOUT:
        s.plan_timeout_ms = g_value_get_uint(value);
        changed = false;
        break;
      case PROP_IS_LIVE:
        gst_base_src_set_live(GST_BASE_SRC(self), g_value_get_boolean(value));
        changed = false;
        break;
      case PROP_EGL_DEVICE:
        s.egl_device = g_value_get_int(value);
        break;
      case PROP_BACKGROUND:
        s.background = g_value_get_uint(value);
        break;
      case PROP_REQUEST_PORT:
        priv->request_port = g_value_get_uint(value);
        changed = false;
        break;
      case PROP_REQUEST_ADDRESS: {
        const gchar *v = g_value_get_string(value);
        priv->request_address = v ? v : DEFAULT_REQUEST_ADDRESS;
        changed = false;
        break;
      }
      case PROP_REQUEST_PROTOCOL:
        priv->request_protocol = g_value_get_enum(value);
        changed = false;
        break;
      default:
        changed = false;
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    if (changed) bump_request(priv);
  }
  if (changed) g_object_notify_by_pspec(object, request_id_pspec);
}

static void gst_volray_src_get_property(GObject *object, guint prop_id, GValue *value, GParamSpec *pspec) {
  GstVolraySrc *self = GST_VOLRAY_SRC(object);
  VolraySrcPrivate *priv = self->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  const Settings &s = priv->settings;
  switch (prop_id) {
    case PROP_LOCATION:
      g_value_set_string(value, s.location.empty() ? nullptr : s.location.c_str());
      break;
    case PROP_DATASET:
      g_value_set_string(value, s.dataset.c_str());
      break;
    case PROP_DATASET_SIZE:
      g_value_set_int(value, s.dataset_size);
      break;
    case PROP_RAW_WIDTH:
      g_value_set_int(value, s.raw.nx);
      break;
    case PROP_RAW_HEIGHT:
      g_value_set_int(value, s.raw.ny);
      break;
    case PROP_RAW_DEPTH:
      g_value_set_int(value, s.raw.nz);
      break;
    case PROP_RAW_TYPE:
      g_value_set_string(value, voxel_type_name(s.raw.type));
      break;
    case PROP_RAW_BIG_ENDIAN:
      g_value_set_boolean(value, s.raw.big_endian);
      break;
    case PROP_RAW_SKIP:
      g_value_set_uint64(value, s.raw.header_skip);
      break;
    case PROP_RAW_SPACING:
      g_value_set_string(value, s.raw_spacing.c_str());
      break;
    case PROP_TIMESTEP:
      g_value_set_int(value, s.timestep);
      break;
    case PROP_WINDOW_MIN:
      g_value_set_double(value, s.window_min);
      break;
    case PROP_WINDOW_MAX:
      g_value_set_double(value, s.window_max);
      break;
    case PROP_TRANSFER_FUNCTION:
      g_value_set_string(value, s.transfer_function.c_str());
      break;
    case PROP_SHADING:
      g_value_set_boolean(value, s.features.shading);
      break;
    case PROP_JITTER:
      g_value_set_boolean(value, s.features.jitter);
      break;
    case PROP_CLIP_BOX:
      g_value_set_string(value, s.clip_box.c_str());
      break;
    case PROP_STEP:
      g_value_set_double(value, s.step);
      break;
    case PROP_AZIMUTH:
      g_value_set_double(value, s.camera.azimuth);
      break;
    case PROP_ELEVATION:
      g_value_set_double(value, s.camera.elevation);
      break;
    case PROP_DISTANCE:
      g_value_set_double(value, s.camera.distance);
      break;
    case PROP_FOV:
      g_value_set_double(value, s.camera.fov);
      break;
    case PROP_CAMERA_PATH:
      g_value_set_string(value, s.camera_path.empty() ? nullptr : s.camera_path.c_str());
      break;
    case PROP_FRAME_TIME:
      g_value_set_uint(value, s.frame_time_ms);
      break;
    case PROP_PLAN_TIMEOUT:
      g_value_set_uint(value, s.plan_timeout_ms);
      break;
    case PROP_IS_LIVE:
      g_value_set_boolean(value, gst_base_src_is_live(GST_BASE_SRC(self)));
      break;
    case PROP_EGL_DEVICE:
      g_value_set_int(value, s.egl_device);
      break;
    case PROP_BACKGROUND:
      g_value_set_uint(value, s.background);
      break;
    case PROP_REQUEST_ID:
      g_value_set_uint64(value, priv->request_serial);
      break;
    case PROP_REQUEST_PORT:
      g_value_set_uint(value, priv->request_port);
      break;
    case PROP_REQUEST_ADDRESS:
      g_value_set_string(value, priv->request_address.c_str());
      break;
    case PROP_REQUEST_PROTOCOL:
      g_value_set_enum(value, priv->request_protocol);
      break;
    case PROP_REQUEST_STATS:
      g_value_take_boxed(value, remote_stats(priv));
      break;
    case PROP_VOLUME_CACHE: {
      const VolumeCache::Stats st = VolumeCache::stats();
      g_value_take_boxed(value, gst_structure_new("application/x-volray-volume-cache", "live", G_TYPE_UINT64,
                                                  static_cast<guint64>(st.live), "live-bytes", G_TYPE_UINT64,
                                                  static_cast<guint64>(st.live_bytes), "loads", G_TYPE_UINT64,
                                                  static_cast<guint64>(st.loads), "hits", G_TYPE_UINT64,
                                                  static_cast<guint64>(st.hits), nullptr));
      break;
    }
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
}

// ---- remote frame requests (back channel) --------------------------------
// A RequestReceiver (gst/volray_request_receiver.h) delivers validated requests
// from its own thread; each is applied like a property change: the newest wins.

// The stats structure of the request-stats property (called under priv->lock).
static GstStructure *remote_stats(VolraySrcPrivate *priv) {
  const RequestReceiverStats st = priv->receiver ? priv->receiver->stats() : RequestReceiverStats();
  return gst_structure_new(
      "application/x-volray-request-stats", "accepted", G_TYPE_UINT64, st.accepted, "malformed", G_TYPE_UINT64,
      st.malformed, "replayed", G_TYPE_UINT64, st.replayed, "rejected", G_TYPE_UINT64, st.rejected, "connections",
      G_TYPE_UINT64, st.connections, "connected", G_TYPE_UINT, st.connected, "port", G_TYPE_UINT,
      priv->receiver ? guint(priv->receiver->port()) : 0u, "last-request", G_TYPE_UINT64, priv->remote_tag, nullptr);
}

static bool apply_remote_request(GstVolraySrc *self, const FrameRequest &r) {
  VolraySrcPrivate *priv = self->priv;
  if (r.flags & kRequestTransferFunction) {
    // Only presets: a remote client must not make the server open files.
    const auto presets = tf_preset_names();
    if (r.transfer_function != "auto" &&
        std::find(presets.begin(), presets.end(), r.transfer_function) == presets.end()) {
      GST_WARNING_OBJECT(self, "dropping frame request %u: unknown transfer function preset \"%s\"", r.sequence,
                         r.transfer_function.c_str());
      return false;
    }
  }
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    Settings &s = priv->settings;
    if (r.flags & kRequestCamera) {
      s.camera.azimuth = r.azimuth;
      s.camera.elevation = r.elevation;
      s.camera.distance = r.distance;
      s.camera.fov = r.fov;
    }
    if (r.flags & kRequestTransferFunction) s.transfer_function = r.transfer_function;
    if (r.flags & kRequestTimestep) s.timestep = r.timestep;
    priv->remote_tag = request_tag(r.client_id, r.sequence);
    if (r.flags & kRequestLatencyReport) {
      priv->reported_tag = request_tag(r.client_id, r.answered_sequence);
      priv->reported_latency = static_cast<guint64>(r.answered_latency_us) * 1000;
    }
    bump_request(priv);
  }
  GST_LOG_OBJECT(self, "applied frame request %u of client %08x", r.sequence, r.client_id);
  g_object_notify_by_pspec(G_OBJECT(self), request_id_pspec);
  return true;
}

static bool remote_start(GstVolraySrc *self) {
  VolraySrcPrivate *priv = self->priv;
  guint port;
  std::string address;
  RequestProtocol protocol;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    port = priv->request_port;
    address = priv->request_address;
    protocol = priv->request_protocol == GST_VOLRAY_REQUEST_TCP ? RequestProtocol::Tcp : RequestProtocol::Udp;
    priv->remote_tag = 0;
    priv->reported_tag = priv->reported_latency = 0;
  }
  // Always a receiver: submit-request goes through it without a socket.
  auto receiver = std::make_shared<RequestReceiver>(
      G_OBJECT(self), [self](const FrameRequest &r) { return apply_remote_request(self, r); });
  try {
    if (port != 0) receiver->start(address, static_cast<guint16>(port), protocol);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("Could not receive frame requests."), ("%s", e.what()));
    return false;
  }
  std::lock_guard<std::mutex> guard(priv->lock);
  priv->receiver = std::move(receiver);
  return true;
}

static gboolean gst_volray_src_submit_request(GstVolraySrc *self, GBytes *request, const gchar *peer) {
  VolraySrcPrivate *priv = self->priv;
  std::shared_ptr<RequestReceiver> receiver;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    receiver = priv->receiver;
  }
  if (!receiver || !request) return FALSE;
  gsize size = 0;
  const auto *data = static_cast<const guint8 *>(g_bytes_get_data(request, &size));
  return receiver->submit(data, size, peer) ? TRUE : FALSE;  // the callback takes the lock
}

static void remote_stop(GstVolraySrc *self) {
  VolraySrcPrivate *priv = self->priv;
  std::shared_ptr<RequestReceiver> receiver;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    receiver = std::move(priv->receiver);
  }
  if (receiver) receiver->stop();  // outside the lock: the callback takes it
}

// ---- start / stop --------------------------------------------------------

// The stream for settings `s`, or null after posting the error.  Data first: a
// bad file is the likeliest user error, and needs no GL.
static std::unique_ptr<VolrayStream> open_stream(GstVolraySrc *self, const Settings &s) {
  std::unique_ptr<VolrayStream> stream;
  try {
    if (s.location.empty()) {
      const auto names = dataset_names();
      if (std::find(names.begin(), names.end(), s.dataset) == names.end()) {
        std::string list;
        for (const auto &n : names) list += (list.empty() ? "" : ", ") + n;
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Unknown dataset \"%s\".", s.dataset.c_str()),
                          ("Built-in datasets: %s", list.c_str()));
        return nullptr;
      }
    }
    stream = std::make_unique<VolrayStream>(self, self->priv->lock, SceneCache::series_of(s));
    int t = s.timestep;
    stream->scenes.volume(s, t);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("Could not load the volume."), ("%s", e.what()));
    return nullptr;
  }
  try {
    resolve_transfer_function(s);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("Bad transfer function \"%s\".", s.transfer_function.c_str()),
                      ("%s", e.what()));
    return nullptr;
  }
  if (!s.camera_path.empty()) {
    try {
      stream->camera_path = CameraPath::load(s.camera_path);
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("Could not load the camera path."), ("%s", e.what()));
      return nullptr;
    }
  }
  try {
    stream->egl = std::make_unique<EglContext>(s.egl_device);
    EglContext::ScopedCurrent current(*stream->egl);
    stream->renderer = std::make_unique<ProgressiveRenderer>();
  } catch (const std::exception &e) {
    stream->renderer.reset();
    stream->egl.reset();
    GST_ELEMENT_ERROR(self, LIBRARY, INIT, ("Could not create the OpenGL renderer."), ("%s", e.what()));
    return nullptr;
  }
  GST_INFO_OBJECT(self, "rendering with %s", stream->egl->description().c_str());
  return stream;
}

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
  Settings s;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    s = priv->settings;
    // Settings made before the stream are no request: the first frame's latency
    // budget starts when it is rendered (request_time 0 = unknown).
    priv->request_time = 0;
  }
  std::unique_ptr<VolrayStream> stream = open_stream(self, s);
  if (!stream) return FALSE;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    priv->stream = std::move(stream);
  }
  if (remote_start(self)) return TRUE;
  drop_stream(priv);  // GstBaseSrc calls no stop() after a failed start()
  return FALSE;
}

static gboolean gst_volray_src_stop(GstBaseSrc *bsrc) {
  GstVolraySrc *self = GST_VOLRAY_SRC(bsrc);
  remote_stop(self);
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

static void apply_navigation(GstVolraySrc *self, GstEvent *event) {
  VolraySrcPrivate *priv = self->priv;
  bool changed = false;
  std::lock_guard<std::mutex> guard(priv->lock);
  OrbitCamera &cam = priv->settings.camera;
  gint button = 0;
  gdouble x = 0, y = 0, dx = 0, dy = 0;
  const gchar *key = nullptr;
  switch (gst_navigation_event_get_type(event)) {
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_PRESS:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) priv->navigator.press(button, x, y);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_RELEASE:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) priv->navigator.release(button);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_MOVE:
      changed = gst_navigation_event_parse_mouse_move_event(event, &x, &y) && priv->navigator.move(x, y, cam);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_SCROLL:
      changed =
          gst_navigation_event_parse_mouse_scroll_event(event, &x, &y, &dx, &dy) && CameraNavigator::scroll(dy, cam);
      break;
    case GST_NAVIGATION_EVENT_KEY_PRESS:
      changed = gst_navigation_event_parse_key_event(event, &key) && key && CameraNavigator::key(key, cam);
      break;
    default:
      break;
  }
  if (changed) bump_request(priv);
}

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
  if (GST_EVENT_TYPE(event) == GST_EVENT_NAVIGATION) {
    apply_navigation(self, event);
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
  Settings settings;
  guint64 serial = 0;
  guint64 remote_tag = 0;
  guint64 reported_tag = 0, reported_latency = 0;  // the newest latency report
};

}  // namespace

static Request current_request(VolraySrcPrivate *priv) {
  std::lock_guard<std::mutex> guard(priv->lock);
  return Request{priv->settings, priv->request_serial, priv->remote_tag, priv->reported_tag, priv->reported_latency};
}

static guint plan_timeout_ms(VolraySrcPrivate *priv) {
  std::lock_guard<std::mutex> guard(priv->lock);
  return priv->settings.plan_timeout_ms;
}

// A camera path turns time into requests: when a new frame may start, the
// camera takes the path's pose at the output time.  TRUE when that moved it
// away from the frame's camera.
static bool follow_camera_path(VolrayStream &stream, Settings &s) {
  if (!stream.camera_path || !stream.scheduler.frame_done()) return false;
  const GstClockTime t = stream.scheduler.next_output_time();
  const CameraPose pose = stream.camera_path->at(GST_CLOCK_TIME_IS_VALID(t) ? t / double(GST_SECOND) : 0.0);
  s.camera.azimuth = pose.azimuth;
  s.camera.elevation = pose.elevation;
  s.camera.distance = pose.distance;
  s.camera.fov = pose.fov;
  return s.camera != stream.frame_camera;
}

// New caps take effect here, with the context current: a new size, a new frame.
static void apply_resize(VolrayStream &stream) {
  if (!stream.resize_pending) return;
  const int w = GST_VIDEO_INFO_WIDTH(&stream.info), h = GST_VIDEO_INFO_HEIGHT(&stream.info);
  stream.renderer->resize(w, h);
  stream.image.assign(static_cast<size_t>(w) * h * 4, 0);
  if (stream.pool) {
    gst_buffer_pool_set_active(stream.pool, FALSE);
    gst_object_unref(stream.pool);
  }
  stream.pool = gst_buffer_pool_new();
  GstStructure *config = gst_buffer_pool_get_config(stream.pool);
  GstCaps *caps = gst_video_info_to_caps(&stream.info);
  gst_buffer_pool_config_set_params(config, caps, static_cast<guint>(GST_VIDEO_INFO_SIZE(&stream.info)), 2, 0);
  gst_caps_unref(caps);
  if (!gst_buffer_pool_set_config(stream.pool, config) || !gst_buffer_pool_set_active(stream.pool, TRUE)) {
    gst_object_unref(stream.pool);
    stream.pool = nullptr;  // output_buffer() allocates each buffer then
  }
  stream.resize_pending = false;
  stream.scheduler.invalidate();
}

// Starts the frame of `req`: the newest request wins, everything asked since
// the last frame is in it.  Uploads what changed, with the context current.
static void start_frame(VolraySrcPrivate *priv, VolrayStream &stream, const Request &req, bool path_moved) {
  RendererTarget target(*stream.renderer);
  const Scene scene = stream.scenes.prepare(req.settings, target);
  stream.renderer->begin_frame(scene);
  stream.frame_camera = scene.camera;
  guint64 request_time;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    // A moving camera path asks for its frame now; otherwise the newest request did.
    request_time = path_moved ? static_cast<guint64>(g_get_monotonic_time()) * 1000 : priv->request_time;
  }
  stream.scheduler.begin_frame(req.serial, request_time, req.remote_tag);
}

// The output buffer of the current iteration: the image and its GstVolrayMeta
// (which request and iteration, the block levels, what casting cost), stamped.
static GstBuffer *output_buffer(VolrayStream &stream, const IterationStats &it, bool final) {
  const gint64 start = g_get_monotonic_time();
  const GstVideoInfo &info = stream.info;
  const FrameScheduler &sched = stream.scheduler;
  GstBuffer *buf = nullptr;
  if (!stream.pool || gst_buffer_pool_acquire_buffer(stream.pool, &buf, nullptr) != GST_FLOW_OK || !buf)
    buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  {
    BufferMap map(buf, GST_MAP_WRITE);
    if (!map) {
      gst_buffer_unref(buf);
      throw std::runtime_error("cannot map an output buffer");
    }
    const int w = GST_VIDEO_INFO_WIDTH(&info), h = GST_VIDEO_INFO_HEIGHT(&info);
    const int stride = GST_VIDEO_INFO_PLANE_STRIDE(&info, 0);
    for (int y = 0; y < h; ++y)
      std::memcpy(map.data() + static_cast<size_t>(y) * stride, stream.image.data() + static_cast<size_t>(y) * w * 4,
                  static_cast<size_t>(w) * 4);
  }
  const BlockGrid &grid = stream.renderer->grid();
  GstVolrayMeta *meta = gst_buffer_add_volray_meta(buf, grid.blocks_x(), grid.blocks_y());
  meta->request_id = sched.frame_request();
  meta->iteration = sched.iteration();
  meta->final = final;
  meta->request_time = sched.request_time();
  meta->client_request = sched.remote_tag();  // the remote request this frame answers
  for (int b = 0; b < grid.block_count(); ++b) meta->levels[b] = static_cast<guint8>(std::max(0, grid.level(b)));
  meta->rays = it.rays;
  meta->samples = it.samples;
  meta->render_time = static_cast<GstClockTime>(it.seconds * GST_SECOND);
  const IterationStats &tot = stream.renderer->frame_totals();
  meta->total_rays = tot.rays;
  meta->total_samples = tot.samples;
  meta->total_render_time = static_cast<GstClockTime>(tot.seconds * GST_SECOND);
  stream.scheduler.stamp(buf, final, meta->render_time);
  meta->resolve_time = stream.resolve_time;
  meta->plan_wait_time = stream.plan_wait;
  meta->output_time = since(start);
  meta->pushed_at = static_cast<guint64>(g_get_monotonic_time()) * 1000;  // create() returns, the push follows
  stream.resolve_time = stream.plan_wait = 0;
  return buf;
}

// One refinement iteration of the frame, the per-iteration path: cast (as the
// controller's plan says, or on our own within frame-time), resolve the image,
// and its output buffer.
static GstBuffer *render_iteration(VolrayStream &stream, const Settings &s, const std::optional<SteeringPlan> &plan) {
  ProgressiveRenderer &renderer = *stream.renderer;
  IterationStats it;
  bool final;
  if (stream.scheduler.steered() && (plan || stream.scheduler.iteration() == 0)) {
    it = plan ? renderer.advance(plan->blocks, plan->ray_budget) : renderer.advance({}, 0);
    final = renderer.frame_complete();
  } else {
    // Nobody steers (or the plan did not come): finish the frame in our budget.
    it = renderer.refine_within(s.frame_time_ms / 1000.0);
    final = true;
  }
  const gint64 resolve_start = g_get_monotonic_time();
  renderer.resolve_changed(stream.image.data());  // stream.image holds the previous iteration
  stream.resolve_time = since(resolve_start);
  GstBuffer *buf = output_buffer(stream, it, final);
  stream.scheduler.iteration_done(final);
  return buf;
}

// The finished frame once more: the same image under its last iteration's index.
static GstBuffer *repeat_frame(VolrayStream &stream) {
  stream.scheduler.repeat();
  return output_buffer(stream, IterationStats(), true);
}

// The client's newest latency report (as of `req`) on the buffer's meta.
static void stamp_report(const Request &req, GstBuffer *buf) {
  GstVolrayMeta *meta = buf ? gst_buffer_get_volray_meta(buf) : nullptr;
  if (!meta) return;
  meta->reported_request = req.reported_tag;
  meta->reported_latency = req.reported_latency;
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
  stream->plan_wait = since(wait_start);

  Request req = current_request(priv);
  const bool path_moved = follow_camera_path(*stream, req.settings);
  try {
    EglContext::ScopedCurrent current(*stream->egl);
    apply_resize(*stream);
    if (sched.frame_done()) {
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
        if (sched.shows(req.serial)) {
          *outbuf = repeat_frame(*stream);
          stamp_report(req, *outbuf);
          return GST_FLOW_OK;
        }
      }
      start_frame(priv, *stream, req, path_moved);
    }
    *outbuf = render_iteration(*stream, req.settings, plan);
    stamp_report(req, *outbuf);
  } catch (const VolumeError &e) {
    GST_ELEMENT_ERROR(self, RESOURCE, READ, ("Could not load time step %d.", req.settings.timestep), ("%s", e.what()));
    return GST_FLOW_ERROR;
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Rendering failed."), ("%s", e.what()));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}
