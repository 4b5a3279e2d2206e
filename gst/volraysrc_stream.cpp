// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraysrc_stream.h"

#include <algorithm>
#include <cstring>

#include "gst/gst_raii.h"
#include "gst/gstvolraymeta.h"
#include "gst/volraysrc_view.h"
#include "render/io/datasets.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"

GST_DEBUG_CATEGORY_EXTERN(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

namespace balance {

namespace {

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

GstClockTime volray_since(gint64 start_us) {
  return static_cast<GstClockTime>(std::max<gint64>(0, g_get_monotonic_time() - start_us)) * GST_USECOND;
}

VolrayStream::VolrayStream(GstElement *src, std::mutex &lock, std::vector<std::string> series)
    : owner(src), scenes(std::move(series)), scheduler(GST_BASE_SRC(src), lock) {
  gst_video_info_init(&info);
}

VolrayStream::~VolrayStream() {
  if (pool_) {
    gst_buffer_pool_set_active(pool_, FALSE);
    gst_object_unref(pool_);
  }
  if (!egl || !renderer) return;
  try {
    EglContext::ScopedCurrent current(*egl);
    renderer.reset();  // GL objects go with their context current
  } catch (const std::exception &e) {
    GST_WARNING_OBJECT(owner, "releasing GL objects: %s", e.what());
  }
}

// Data first: a bad file is the likeliest user error, and needs no GL.
std::unique_ptr<VolrayStream> VolrayStream::open(GstElement *self, std::mutex &lock, const VolraySrcSettings &s) {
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
    stream = std::make_unique<VolrayStream>(self, lock, SceneCache::series_of(s));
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

bool VolrayStream::follow_camera_path(VolraySrcSettings &s) {
  if (!camera_path || !scheduler.frame_done()) return false;
  const GstClockTime t = scheduler.next_output_time();
  const CameraPose pose = camera_path->at(GST_CLOCK_TIME_IS_VALID(t) ? t / double(GST_SECOND) : 0.0);
  s.camera.azimuth = pose.azimuth;
  s.camera.elevation = pose.elevation;
  s.camera.distance = pose.distance;
  s.camera.fov = pose.fov;
  s.camera.focal = glm::dvec3(pose.focal[0], pose.focal[1], pose.focal[2]);
  return s.camera != frame_camera;
}

void VolrayStream::apply_resize() {
  if (!resize_pending) return;
  const int w = GST_VIDEO_INFO_WIDTH(&info), h = GST_VIDEO_INFO_HEIGHT(&info);
  renderer->resize(w, h);
  image.assign(static_cast<size_t>(w) * h * 4, 0);
  if (pool_) {
    gst_buffer_pool_set_active(pool_, FALSE);
    gst_object_unref(pool_);
  }
  pool_ = gst_buffer_pool_new();
  GstStructure *config = gst_buffer_pool_get_config(pool_);
  GstCaps *caps = gst_video_info_to_caps(&info);
  gst_buffer_pool_config_set_params(config, caps, static_cast<guint>(GST_VIDEO_INFO_SIZE(&info)), 2, 0);
  gst_caps_unref(caps);
  if (!gst_buffer_pool_set_config(pool_, config) || !gst_buffer_pool_set_active(pool_, TRUE)) {
    gst_object_unref(pool_);
    pool_ = nullptr;  // output_buffer() allocates each buffer then
  }
  resize_pending = false;
  scheduler.invalidate();
}

// The newest request wins: everything asked since the last frame is in it.
// Uploads what changed, with the context current.
void VolrayStream::start_frame(const VolraySrcSettings &s, guint64 serial, guint64 request_time, guint64 remote_tag) {
  RendererTarget target(*renderer);
  const Scene scene = scenes.prepare(s, target);
  renderer->begin_frame(scene);
  frame_camera = scene.camera;
  frame_settings = s;
  scheduler.begin_frame(serial, request_time, remote_tag);
}

bool VolrayStream::answer_same_view(const VolraySrcSettings &s, guint64 serial, guint64 request_time,
                                    guint64 remote_tag) {
  if (!scheduler.frame_done() || !scheduler.valid() || !same_view(s, frame_settings)) return false;
  scheduler.answer_again(serial, request_time, remote_tag);
  GST_LOG_OBJECT(owner, "request %" G_GUINT64_FORMAT " asks for the view shown: frame %" G_GUINT64_FORMAT " answers it",
                 serial, scheduler.frame_request());
  return true;
}

// The output buffer of the current iteration: the image and its GstVolrayMeta
// (which request and iteration, the block levels, what casting cost), stamped.
GstBuffer *VolrayStream::output_buffer(const IterationStats &it, bool final) {
  const gint64 start = g_get_monotonic_time();
  GstBuffer *buf = nullptr;
  if (!pool_ || gst_buffer_pool_acquire_buffer(pool_, &buf, nullptr) != GST_FLOW_OK || !buf)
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
      std::memcpy(map.data() + static_cast<size_t>(y) * stride, image.data() + static_cast<size_t>(y) * w * 4,
                  static_cast<size_t>(w) * 4);
  }
  const BlockGrid &grid = renderer->grid();
  GstVolrayMeta *meta = gst_buffer_add_volray_meta(buf, grid.blocks_x(), grid.blocks_y());
  meta->request_id = scheduler.frame_request();
  meta->iteration = scheduler.iteration();
  meta->final = final;
  meta->request_time = scheduler.request_time();
  meta->client_request = scheduler.remote_tag();  // the remote request this frame answers
  for (int b = 0; b < grid.block_count(); ++b) meta->levels[b] = static_cast<guint8>(std::max(0, grid.level(b)));
  meta->rays = it.rays;
  meta->samples = it.samples;
  meta->render_time = static_cast<GstClockTime>(it.seconds * GST_SECOND);
  const IterationStats &tot = renderer->frame_totals();
  meta->total_rays = tot.rays;
  meta->total_samples = tot.samples;
  meta->total_render_time = static_cast<GstClockTime>(tot.seconds * GST_SECOND);
  scheduler.stamp(buf, final, meta->render_time);
  meta->resolve_time = resolve_time;
  meta->plan_wait_time = plan_wait;
  meta->output_time = volray_since(start);
  meta->pushed_at = static_cast<guint64>(g_get_monotonic_time()) * 1000;  // create() returns, the push follows
  resolve_time = plan_wait = 0;
  return buf;
}

GstBuffer *VolrayStream::render_iteration(const VolraySrcSettings &s, const std::optional<SteeringPlan> &plan) {
  IterationStats it;
  bool final;
  if (scheduler.steered() && (plan || scheduler.iteration() == 0)) {
    it = plan ? renderer->advance(plan->blocks, plan->ray_budget) : renderer->advance({}, 0);
    final = renderer->frame_complete();
  } else {
    // Nobody steers (or the plan did not come): finish the frame in our budget.
    it = renderer->refine_within(s.frame_time_ms / 1000.0);
    final = true;
  }
  const gint64 resolve_start = g_get_monotonic_time();
  renderer->resolve_changed(image.data());  // image holds the previous iteration
  resolve_time = volray_since(resolve_start);
  GstBuffer *buf = output_buffer(it, final);
  scheduler.iteration_done(final);
  return buf;
}

GstBuffer *VolrayStream::repeat_frame(const VolraySrcSettings &s, const std::function<bool()> &asked) {
  scheduler.repeat();
  IterationStats sum;
  // Steered only (an unsteered frame ends at frame-time by design).  A remote
  // client's request is refined too: its client takes the first frame that
  // carries the request's echo as the answer and the later ones as its
  // refinements (control/request_latency.h; the web page's request loop
  // alike), and the encoder codes them as repeats, outside the latency loop.
  if (scheduler.steered() && renderer->frame_started() && !renderer->frame_complete()) {
    // The lowest blocks first, a short slice of render time per repeat (at
    // most kRepeatRefineS, or frame-time if shorter), cast in steps of
    // kRepeatStepS: a request that arrives meanwhile ends the refinement at
    // the next step, so it waits at most one step for the renderer.  The
    // encoder sees the new levels in the meta.
    constexpr double kRepeatRefineS = 0.01, kRepeatStepS = 0.002;
    const double budget_s = s.frame_time_ms > 0 ? std::min(kRepeatRefineS, s.frame_time_ms / 1000.0) : kRepeatRefineS;
    while (!renderer->frame_complete() && sum.seconds < budget_s && !(asked && asked())) {
      const double rps = renderer->rays_per_second();
      const double step_s = std::min(kRepeatStepS, budget_s - sum.seconds);
      const uint64_t rays = rps > 0.0 ? std::max<uint64_t>(1, static_cast<uint64_t>(step_s * rps)) : 0;
      const IterationStats st = renderer->advance_uniform(rays);
      sum.rays += st.rays;
      sum.samples += st.samples;
      sum.seconds += st.seconds;
      sum.blocks_advanced += st.blocks_advanced;
      if (st.blocks_advanced == 0) break;
    }
    const gint64 resolve_start = g_get_monotonic_time();
    renderer->resolve_changed(image.data());
    resolve_time = volray_since(resolve_start);
  }
  return output_buffer(sum, true);
}

}  // namespace balance
