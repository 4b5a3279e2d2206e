// SPDX-License-Identifier: LGPL-2.1-or-later
// See fig1.h.
#include "tools/eval-bench/fig1.h"

#include <gst/gst.h>
#include <gst/video/video.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include "codec/encoder.h"
#include "control/block_deviation.h"
#include "gst/gstvolraymeta.h"

namespace balance::eval {
namespace {

struct Logged {
  std::string decision;
  double e_now = 0, e_next = 0, alpha = 0, alpha_next = 0;
};

struct Captured {
  std::vector<uint8_t> rgba;
  std::vector<uint8_t> levels;
};

struct Recorder {
  std::mutex lock;
  std::map<std::pair<guint64, guint>, Logged> log;       // (request, iteration)
  std::map<std::pair<guint64, guint>, Captured> images;  // (request, iteration)
  int w = 0, h = 0;
};

// balanceenc's per-decision message (post-iterations=true), recorded as it is posted.
GstBusSyncReply record_iteration(GstBus *, GstMessage *msg, gpointer data) {
  auto *r = static_cast<Recorder *>(data);
  if (GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT) return GST_BUS_PASS;
  const GstStructure *s = gst_message_get_structure(msg);
  guint64 req;
  guint it;
  Logged l;
  if (!s || !gst_structure_has_name(s, "balanceenc-iteration") || !gst_structure_get_uint64(s, "request-id", &req) ||
      !gst_structure_get_uint(s, "iteration", &it) || !gst_structure_get_double(s, "error-predicted", &l.e_now) ||
      !gst_structure_get_double(s, "error-next", &l.e_next) || !gst_structure_get_double(s, "alpha", &l.alpha) ||
      !gst_structure_get_double(s, "alpha-next", &l.alpha_next))
    return GST_BUS_PASS;
  const gchar *d = gst_structure_get_string(s, "decision");
  l.decision = d ? d : "";
  std::lock_guard<std::mutex> g(r->lock);
  r->log[{req, it}] = l;
  return GST_BUS_DROP;
}

GstPadProbeReturn enc_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *r = static_cast<Recorder *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstVolrayMeta *m = gst_buffer_get_volray_meta(buf);
  GstCaps *caps = gst_pad_get_current_caps(pad);
  GstVideoInfo vi;
  const bool ok = m && caps && gst_video_info_from_caps(&vi, caps);
  if (caps) gst_caps_unref(caps);
  if (!ok || GST_VIDEO_INFO_WIDTH(&vi) != r->w || GST_VIDEO_INFO_HEIGHT(&vi) != r->h) return GST_PAD_PROBE_OK;
  GstVideoFrame f;
  if (!gst_video_frame_map(&f, &vi, buf, GST_MAP_READ)) return GST_PAD_PROBE_OK;
  Captured c;
  c.rgba.resize(static_cast<size_t>(r->w) * r->h * 4);
  const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0);
  for (int y = 0; y < r->h; ++y)
    std::memcpy(&c.rgba[static_cast<size_t>(y) * r->w * 4],
                static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * stride, r->w * 4);
  gst_video_frame_unmap(&f);
  c.levels.assign(m->levels, m->levels + static_cast<size_t>(m->blocks_x) * m->blocks_y);
  std::lock_guard<std::mutex> g(r->lock);
  r->images[{m->request_id, m->iteration}] = std::move(c);
  return GST_PAD_PROBE_OK;
}

// The first balanceenc-frame message (not a repeat) of a request above `after`.
bool await_sent(GstBus *bus, guint64 after, double timeout_s, guint64 &request, guint &iterations, std::string &reason,
                std::string &error) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 50 * GST_MSECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_ELEMENT | GST_MESSAGE_ERROR));
    if (!m) continue;
    bool found = false;
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      error = e ? e->message : "pipeline error";
      if (e) g_error_free(e);
      gst_message_unref(m);
      return false;
    }
    const GstStructure *s = gst_message_get_structure(m);
    guint64 req = 0;
    gboolean repeat = FALSE;
    if (s && gst_structure_has_name(s, "balanceenc-frame") && gst_structure_get_uint64(s, "request-id", &req) &&
        req > after && !(gst_structure_get_boolean(s, "repeat", &repeat) && repeat)) {
      request = req;
      gst_structure_get_uint(s, "iterations", &iterations);
      const gchar *r = gst_structure_get_string(s, "stop-reason");
      reason = r ? r : "";
      found = true;
    }
    gst_message_unref(m);
    if (found) return true;
  }
  error = "no frame from balanceenc within " + std::to_string(timeout_s) + " s";
  return false;
}

double rms_blocks(const Encoder &a, const Encoder &ref, double alpha, bool quantized) {
  double sum = 0;
  float fa[64], fr[64];
  for (size_t b = 0; b < a.block_count(); ++b) {
    a.weighted_frequencies(b, 0, fa);
    ref.weighted_frequencies(b, 0, fr);
    const double s = quantized ? quantized_block_deviation(fa, fr, alpha) : block_deviation(fa, fr);
    sum += s * s;
  }
  return a.block_count() ? std::sqrt(sum / a.block_count()) : NAN;
}

}  // namespace

Fig1Result record_fig1(const std::string &pipeline, double latency_s, double azimuth, const uint8_t *ref_rgba, int w,
                       int h) {
  Fig1Result res;
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(pipeline.c_str(), &e);
  if (!pipe) {
    res.error = std::string("pipeline: ") + (e ? e->message : "parse error");
    if (e) g_error_free(e);
    return res;
  }
  Recorder rec;
  rec.w = w, rec.h = h;
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *enc = gst_bin_get_by_name(GST_BIN(pipe), "enc");
  if (!src || !enc) {
    res.error = "pipeline needs elements named src and enc";
  } else {
    GstPad *pad = gst_element_get_static_pad(enc, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, enc_probe, &rec, nullptr);
    gst_object_unref(pad);
    // The controller's decisions: one balanceenc-iteration message each.
    g_object_set(enc, "post-iterations", TRUE, nullptr);
    GstBus *bus = gst_element_get_bus(pipe);
    gst_bus_set_sync_handler(bus, record_iteration, &rec, nullptr);
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    guint64 warm = 0;
    guint iterations = 0;
    std::string reason;
    if (await_sent(bus, 0, 20, warm, iterations, reason, res.error)) {
      std::this_thread::sleep_for(std::chrono::duration<double>(latency_s));
      g_object_set(src, "azimuth", azimuth, nullptr);
      guint64 req = 0;
      if (await_sent(bus, warm, 20, req, iterations, reason, res.error)) {
        res.request = req;
        res.stop_reason = reason;
        res.sent_iteration = static_cast<int>(iterations) - 1;
      }
    }
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
    gst_object_unref(bus);
  }
  if (src) gst_object_unref(src);
  if (enc) gst_object_unref(enc);
  gst_object_unref(pipe);
  if (res.request == 0) return res;

  Encoder ref(w, h);
  ref.analyze(ref_rgba, static_cast<size_t>(w) * 4, nullptr);
  std::lock_guard<std::mutex> g(rec.lock);
  for (const auto &[key, l] : rec.log) {
    if (key.first != res.request) continue;
    Fig1Iteration it;
    it.iteration = key.second, it.decision = l.decision;
    it.predicted_now = l.e_now, it.predicted_next = l.e_next, it.alpha = l.alpha, it.alpha_next = l.alpha_next;
    it.measured_now = it.measured_next = it.unquantized = NAN;
    auto img = rec.images.find(key);
    if (img != rec.images.end()) {
      Encoder a(w, h);
      a.analyze(img->second.rgba.data(), static_cast<size_t>(w) * 4, img->second.levels.data());
      it.measured_now = rms_blocks(a, ref, l.alpha, true);
      it.unquantized = rms_blocks(a, ref, 0, false);
    }
    auto next = rec.images.find({key.first, key.second + 1});
    if (next != rec.images.end()) {
      Encoder a(w, h);
      a.analyze(next->second.rgba.data(), static_cast<size_t>(w) * 4, next->second.levels.data());
      it.measured_next = rms_blocks(a, ref, l.alpha_next, true);
    }
    res.iterations.push_back(it);
  }
  if (res.iterations.empty()) res.error = "no balanceenc-iteration messages for request " + std::to_string(res.request);
  return res;
}

}  // namespace balance::eval
