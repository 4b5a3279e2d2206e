// SPDX-License-Identifier: LGPL-2.1-or-later
// What volraysrc holds only while streaming, and the per-iteration work on it:
// the EGL context and progressive renderer, the scene cache, the frame
// scheduler, the output buffers.  Made by start(), dropped by stop().  The
// streaming thread uses it freely; other threads reach it (info, the
// scheduler's *_locked methods) only under the element's lock.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "gst/steering.h"
#include "gst/volray_frame_scheduler.h"
#include "gst/volraysrc_settings.h"
#include "render/egl_context.h"
#include "render/io/camera_path.h"
#include "render/renderer.h"
#include "render/scene_cache.h"

namespace balance {

struct VolrayStream {
  VolrayStream(GstElement *src, std::mutex &lock, std::vector<std::string> series);
  ~VolrayStream();
  VolrayStream(const VolrayStream &) = delete;
  VolrayStream &operator=(const VolrayStream &) = delete;

  // The stream for settings `s`, or null after posting the error on `src`.
  static std::unique_ptr<VolrayStream> open(GstElement *src, std::mutex &lock, const VolraySrcSettings &s);

  // A camera path turns time into requests: when a new frame may start, the
  // camera takes the path's pose at the output time.  TRUE when that moved it
  // away from the frame's camera.
  bool follow_camera_path(VolraySrcSettings &s);
  // New caps take effect here, with the context current: a new size, a new frame.
  void apply_resize();
  // Starts a frame of the scene `s` asks for (context current); `request_time`
  // is when it was asked for, `serial` and `remote_tag` which request.
  void start_frame(const VolraySrcSettings &s, guint64 serial, guint64 request_time, guint64 remote_tag);
  // A request for the view the finished frame shows (gst/volraysrc_view.h):
  // the frame answers it too and refines on in its repeats, instead of
  // starting again.  False (nothing changed) for another view, or while no
  // finished frame is shown.
  bool answer_same_view(const VolraySrcSettings &s, guint64 serial, guint64 request_time, guint64 remote_tag);
  // One refinement iteration (as the controller's plan says, or on our own
  // within frame-time) and its output buffer.
  GstBuffer *render_iteration(const VolraySrcSettings &s, const std::optional<SteeringPlan> &plan);
  // The finished frame once more, under its last iteration's index.  A
  // steered frame its controller finished before level 7 refines on here, a
  // few ms of rays per repeat, to the level-7 image a still view converges to
  // (the encoder sends it losslessly once it is complete), whether it answers
  // a remote client's request or not.  `asked` (may be empty) says whether a
  // new request came: it ends the refinement early.
  GstBuffer *repeat_frame(const VolraySrcSettings &s, const std::function<bool()> &asked);

  GstElement *owner;  // for log messages
  std::unique_ptr<EglContext> egl;
  std::unique_ptr<ProgressiveRenderer> renderer;
  SceneCache scenes;
  FrameScheduler scheduler;
  std::optional<CameraPath> camera_path;
  GstVideoInfo info;  // the negotiated caps (written under the lock: query() reads it)
  bool resize_pending = true;
  OrbitCamera frame_camera;          // camera of the frame being refined or shown
  VolraySrcSettings frame_settings;  // and everything else it was asked with
  std::vector<guint8> image;         // the latest resolved image
  // Cost parts of the iteration being built (GstVolrayMeta, docs/results/iteration-cost.md).
  GstClockTime plan_wait = 0, resolve_time = 0;

 private:
  GstBuffer *output_buffer(const IterationStats &it, bool final);

  // Output buffers of the negotiated size, reused: a fresh 2.4 MB allocation per
  // iteration of a 1024x600 frame costs its page faults every time.
  GstBufferPool *pool_ = nullptr;
};

// Monotonic time since `start_us`, as a GstClockTime.
GstClockTime volray_since(gint64 start_us);

}  // namespace balance
