// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers for the controller tests: pipelines run to EOS, the balanceenc-frame
// messages they post, test images, steered iterations through a harness.
#pragma once

#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace steer_test {

constexpr int kW = 64, kH = 48;
constexpr const char *kRawCaps = "video/x-raw,format=RGBA,width=64,height=48,framerate=10/1";
constexpr GstClockTime kDur = GST_SECOND / 10;

// One balanceenc-frame message, the fields the tests read.
struct FrameMsg {
  guint64 request = 0;
  gboolean steered = FALSE, repeat = FALSE;
  guint iterations = 0;
  std::string stop, source;
  double alpha = 0, error = 0, error_next = 0, qerror = 0, budget = 0, bandwidth = 0, transfer = 0, elapsed = 0,
         encode = 0, render = 0, latency = 0;
  guint64 bytes = 0, twcc = 0, rtcp = 0, tcp = 0;

  bool finite() const {
    for (double v : {alpha, error, error_next, qerror, budget, bandwidth, transfer, elapsed, encode, render, latency})
      if (!std::isfinite(v) || v < 0) return false;
    return alpha >= 0.02 - 1e-9 && alpha <= 10 + 1e-9 && bandwidth > 0;
  }
};

inline bool parse_frame_msg(GstMessage *m, FrameMsg *out) {
  if (GST_MESSAGE_TYPE(m) != GST_MESSAGE_ELEMENT) return false;
  const GstStructure *s = gst_message_get_structure(m);
  if (!s || !gst_structure_has_name(s, "balanceenc-frame")) return false;
  FrameMsg f;
  fail_unless(gst_structure_get_uint64(s, "request-id", &f.request));
  fail_unless(gst_structure_get_boolean(s, "steered", &f.steered));
  fail_unless(gst_structure_get_boolean(s, "repeat", &f.repeat));
  fail_unless(gst_structure_get_uint(s, "iterations", &f.iterations));
  f.stop = gst_structure_get_string(s, "stop-reason");
  f.source = gst_structure_get_string(s, "bandwidth-source");
  fail_unless(gst_structure_get_double(s, "alpha", &f.alpha));
  fail_unless(gst_structure_get_double(s, "error-predicted", &f.error));
  fail_unless(gst_structure_get_double(s, "error-next", &f.error_next));
  fail_unless(gst_structure_get_double(s, "error-quantization", &f.qerror));
  fail_unless(gst_structure_get_double(s, "budget-bytes", &f.budget));
  fail_unless(gst_structure_get_double(s, "bandwidth", &f.bandwidth));
  fail_unless(gst_structure_get_double(s, "transfer-time", &f.transfer));
  fail_unless(gst_structure_get_double(s, "elapsed", &f.elapsed));
  fail_unless(gst_structure_get_double(s, "encode-time", &f.encode));
  fail_unless(gst_structure_get_double(s, "render-time", &f.render));
  fail_unless(gst_structure_get_double(s, "latency-estimate", &f.latency));
  fail_unless(gst_structure_get_uint64(s, "bytes", &f.bytes));
  fail_unless(gst_structure_get_uint64(s, "twcc-reports", &f.twcc));
  fail_unless(gst_structure_get_uint64(s, "rtcp-reports", &f.rtcp));
  fail_unless(gst_structure_get_uint64(s, "tcp-reports", &f.tcp));
  *out = f;
  return true;
}

// All frame messages waiting on the bus.
inline std::vector<FrameMsg> drain(GstBus *bus) {
  std::vector<FrameMsg> v;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
    FrameMsg f;
    if (parse_frame_msg(m, &f)) v.push_back(f);
    gst_message_unref(m);
  }
  return v;
}

// Runs a pipeline to EOS (or error, or the timeout); returns the frame
// messages, and the error text in *error if there was one.  With stop_after > 0
// an EOS is sent once that many frame messages arrived (the source finishes
// the buffer in hand), so the count of frames does not depend on speed.
inline std::vector<FrameMsg> run_to_eos(GstElement *pipeline, double timeout_s, std::string *error = nullptr,
                                        size_t stop_after = 0) {
  GstBus *bus = gst_element_get_bus(pipeline);
  std::vector<FrameMsg> msgs;
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  const gint64 end = g_get_monotonic_time() + static_cast<gint64>(timeout_s * 1e6);
  bool done = false;
  while (!done && g_get_monotonic_time() < end) {
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, 100 * GST_MSECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    if (!m) continue;
    FrameMsg f;
    if (parse_frame_msg(m, &f)) {
      msgs.push_back(f);
      if (stop_after > 0 && msgs.size() == stop_after) gst_element_send_event(pipeline, gst_event_new_eos());
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS) {
      done = true;
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_error(m, &err, &dbg);
      if (error) *error = std::string(err->message) + " | " + (dbg ? dbg : "");
      g_clear_error(&err);
      g_free(dbg);
      done = true;
    }
    gst_message_unref(m);
  }
  fail_unless(done, "pipeline did not finish within %.0f s", timeout_s);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  return msgs;
}

// A textured RGBA test image: smooth shapes plus fine detail, changing with `seed`.
inline std::vector<uint8_t> textured(int seed) {
  std::vector<uint8_t> px(static_cast<size_t>(kW) * kH * 4);
  uint32_t r = 12345u + 977u * static_cast<uint32_t>(seed);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      r = r * 1664525u + 1013904223u;
      const double s = 0.5 + 0.5 * std::sin((x + seed) * 0.3) * std::cos(y * 0.25);
      uint8_t *p = &px[(static_cast<size_t>(y) * kW + x) * 4];
      p[0] = static_cast<uint8_t>(std::min(255.0, 200 * s + (r >> 27)));
      p[1] = static_cast<uint8_t>(std::min(255.0, 120 + 100 * s * ((x / 8 + y / 8) % 2) + ((r >> 20) & 31)));
      p[2] = static_cast<uint8_t>(std::min(255.0, 255 * (1 - s) + ((r >> 12) & 15)));
      p[3] = 255;
    }
  return px;
}

inline GstBuffer *buffer_of(const std::vector<uint8_t> &px, int index) {
  GstBuffer *b = gst_buffer_new_memdup(px.data(), px.size());
  GST_BUFFER_PTS(b) = index * kDur;
  GST_BUFFER_DURATION(b) = kDur;
  return b;
}

// A camera path file (an orbit) for volraysrc, so that every frame is a new request.
inline std::string camera_path_file() {
  gchar *path = g_build_filename(g_get_tmp_dir(), "steer-test-path-XXXXXX", nullptr);
  const int fd = g_mkstemp(path);
  fail_unless(fd >= 0);
  const char text[] = "0 0 20 2\n60 2160 20 2\n";
  fail_unless(write(fd, text, sizeof(text) - 1) == static_cast<ssize_t>(sizeof(text) - 1));
  close(fd);
  std::string p = path;
  g_free(path);
  return p;
}

}  // namespace steer_test
