// SPDX-License-Identifier: LGPL-2.1-or-later
// See frame_capture.h.
#include "tools/eval-bench/frame_capture.h"

#include <gst/video/video.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "gst/gstvolraymeta.h"

namespace balance::eval {

GstClockTime running_time(GstPad *pad, GstClockTime pts) {
  GstEvent *ev = gst_pad_get_sticky_event(pad, GST_EVENT_SEGMENT, 0);
  if (!ev) return pts;
  const GstSegment *seg;
  gst_event_parse_segment(ev, &seg);
  const GstClockTime rt = gst_segment_to_running_time(seg, GST_FORMAT_TIME, pts);
  gst_event_unref(ev);
  return GST_CLOCK_TIME_IS_VALID(rt) ? rt : pts;
}

GstPadProbeReturn src_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  GstVolrayMeta *m = gst_buffer_get_volray_meta(buf);
  if (!m) return GST_PAD_PROBE_OK;
  std::lock_guard<std::mutex> g(p->lock);
  // A finished frame shown again is not a new frame: it would only occupy the
  // link, and a client that takes frames as answers by their order (the
  // netns client's frame numbers) would take it for the next request's.  A
  // repeat keeps the index of its frame's last iteration; it may cast rays
  // (volraysrc refines a steered frame on in its repeats).
  if (m->request_id == p->last_request && m->iteration <= p->last_iteration) return GST_PAD_PROBE_DROP;
  p->last_request = m->request_id;
  p->last_iteration = m->iteration;
  p->src[running_time(GST_PAD_CAST(pad), GST_BUFFER_PTS(buf))] = {m->request_id, m->total_render_time / 1e9};
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn link_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstClockTime rt = running_time(pad, GST_BUFFER_PTS(buf));
  std::lock_guard<std::mutex> g(p->lock);
  if (GST_PAD_DIRECTION(pad) == GST_PAD_SINK) {
    p->link_in[rt] = now_s();
    p->link_bytes[rt] = gst_buffer_get_size(buf);
  } else {
    p->link_out[rt] = now_s();
  }
  return GST_PAD_PROBE_OK;
}

bool parse_enc_message(GstMessage *msg, guint64 &req, EncInfo &info) {
  if (GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT) return false;
  const GstStructure *s = gst_message_get_structure(msg);
  gboolean repeat = FALSE;
  if (!s || !gst_structure_has_name(s, "balanceenc-frame") || !gst_structure_get_uint64(s, "request-id", &req) ||
      !gst_structure_get_double(s, "quality", &info.quality))
    return false;
  if (gst_structure_get_boolean(s, "repeat", &repeat) && repeat) return false;
  guint it = 0;
  gst_structure_get_double(s, "alpha", &info.alpha);
  gst_structure_get_double(s, "budget-bytes", &info.budget);
  if (gst_structure_get_uint(s, "iterations", &it)) info.iterations = static_cast<int>(it);
  if (const char *r = gst_structure_get_string(s, "stop-reason")) info.reason = r;
  gst_structure_get_double(s, "bandwidth", &info.bandwidth);
  gst_structure_get_double(s, "delivery-margin", &info.delivery_margin);
  gst_structure_get_double(s, "released-margin", &info.released_margin);
  gst_structure_get_double(s, "delivery-miss", &info.delivery_miss);
  gst_structure_get_double(s, "elapsed", &info.elapsed);
  gst_structure_get_double(s, "frame-latency", &info.planned_latency);
  gst_structure_get_double(s, "latency-estimate", &info.latency_estimate);
  gst_structure_get_double(s, "error-predicted", &info.error_predicted);
  gst_structure_get_double(s, "error-quantization", &info.error_quantization);
  guint64 rays = 0;
  if (gst_structure_get_uint64(s, "rays", &rays)) info.rays = static_cast<double>(rays);
  if (const char *b = gst_structure_get_string(s, "bandwidth-source")) info.source = b;
  guint64 twcc = 0;
  if (gst_structure_get_uint64(s, "twcc-reports", &twcc)) info.twcc_reports = twcc;
  return true;
}

namespace {

// Diagnostics (docs/results/evaluation.md, "Commands"): with EVAL_BENCH_ITERATION_LOG=FILE
// every balanceenc message (per iteration with post-iterations, per frame) is
// appended to FILE as "<monotonic s> <structure>", server side for netns.
// Opened once and line-buffered: the bus sync handler runs in balanceenc's
// streaming thread, which must not open and close a file per message.
FILE *iteration_log() {
  static FILE *const f = [] {
    const char *path = g_getenv("EVAL_BENCH_ITERATION_LOG");
    FILE *file = path ? std::fopen(path, "a") : nullptr;
    if (file) std::setvbuf(file, nullptr, _IOLBF, 0);
    return file;
  }();
  return f;
}

void log_message(GstMessage *msg) {
  FILE *f = iteration_log();
  if (!f || GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT) return;
  const GstStructure *st = gst_message_get_structure(msg);
  if (!st || !g_str_has_prefix(gst_structure_get_name(st), "balanceenc-")) return;
  gchar *str = gst_structure_to_string(st);
  std::fprintf(f, "%.6f %s\n", now_s(), str);
  g_free(str);
}

}  // namespace

GstBusSyncReply bus_sync(GstBus *, GstMessage *msg, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  log_message(msg);
  guint64 req;
  EncInfo info;
  if (parse_enc_message(msg, req, info)) {
    std::lock_guard<std::mutex> g(p->lock);
    p->quality[req] = info;
  } else {
    record_answer(msg, p->answers);
  }
  return GST_BUS_PASS;
}

bool record_answer(GstMessage *msg, Answers &a) {
  if (GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT) return false;
  const GstStructure *s = gst_message_get_structure(msg);
  guint64 pts;
  double azimuth;
  if (!s || !gst_structure_has_name(s, "volraynav-latency") || !gst_structure_get_uint64(s, "pts", &pts) ||
      !gst_structure_get_double(s, "azimuth", &azimuth))
    return false;
  std::lock_guard<std::mutex> g(a.lock);
  a.azimuth[pts] = azimuth;
  return true;
}

bool answers_request(Answers &a, GstClockTime pts, double azimuth) {
  std::lock_guard<std::mutex> g(a.lock);
  auto it = a.azimuth.find(pts);
  if (it == a.azimuth.end()) return false;
  const double d = std::remainder(it->second - azimuth, 360.0);
  return std::fabs(d) < 1e-3;  // the request carries the azimuth as sent (float at worst)
}

std::string bus_error(GstElement *pipe) {
  GstBus *bus = gst_element_get_bus(pipe);
  std::string err;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *e = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &e, &dbg);
    err += std::string(e->message) + " (" + (dbg ? dbg : "") + ") ";
    g_error_free(e);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  return err;
}

bool sample_to_image(GstSample *s, Image &img, GstClockTime *pts, GstClockTime *buffer_pts) {
  GstBuffer *buf = gst_sample_get_buffer(s);
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, gst_sample_get_caps(s))) return false;
  GstVideoFrame f;
  if (!gst_video_frame_map(&f, &info, buf, GST_MAP_READ)) return false;
  img.w = GST_VIDEO_INFO_WIDTH(&info), img.h = GST_VIDEO_INFO_HEIGHT(&info);
  img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
  const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0);
  for (int y = 0; y < img.h; ++y)
    std::memcpy(&img.rgba[static_cast<size_t>(y) * img.w * 4],
                static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * stride, img.w * 4);
  gst_video_frame_unmap(&f);
  if (buffer_pts) *buffer_pts = GST_BUFFER_PTS(buf);
  if (pts) {
    *pts = GST_BUFFER_PTS(buf);
    if (const GstSegment *seg = gst_sample_get_segment(s)) {
      const GstClockTime rt = gst_segment_to_running_time(seg, GST_FORMAT_TIME, *pts);
      if (GST_CLOCK_TIME_IS_VALID(rt)) *pts = rt;
    }
  }
  return true;
}

bool pull_image(GstAppSink *app, double deadline, Image &img, GstClockTime &pts, GstClockTime &buffer_pts,
                double &pulled_at) {
  while (now_s() < deadline) {
    GstSample *s = gst_app_sink_try_pull_sample(app, 20 * GST_MSECOND);
    if (!s) continue;
    pulled_at = now_s();
    const bool ok = sample_to_image(s, img, &pts, &buffer_pts);
    gst_sample_unref(s);
    if (ok) return true;
  }
  return false;
}

}  // namespace balance::eval
