// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers for the element tests: RGBA test buffers, PSNR, pulling a harness dry.
#pragma once

#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>

#include <functional>
#include <vector>

#include "tests/unit/codec/test_images.h"

namespace balance::test {

// The element `name` of a pipeline (a reference the caller drops); fails the test if absent.
inline GstElement *by_name(GstElement *bin, const char *name) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(bin), name);
  fail_unless(e != nullptr, "no element %s", name);
  return e;
}

// A pad probe on the static pad `pad` of the element `element` of a pipeline.
inline void probe(GstElement *bin, const char *element, const char *pad, GstPadProbeType type, GstPadProbeCallback cb,
                  gpointer data) {
  GstElement *e = by_name(bin, element);
  GstPad *p = gst_element_get_static_pad(e, pad);
  gst_pad_add_probe(p, type, cb, data, nullptr);
  gst_object_unref(p);
  gst_object_unref(e);
}

// The port a udpsrc named `name` bound (port=0 picks a free one in PAUSED).
inline int bound_port(GstElement *bin, const char *name) {
  GstElement *e = by_name(bin, name);
  int port = 0;
  g_object_get(e, "port", &port, nullptr);
  gst_object_unref(e);
  fail_unless(port > 0);
  return port;
}

// Runs a sender and a receiver pipeline (both already PLAYING) until `done()`
// says the sender finished, at most 15 s (300 polls of 50 ms per bus): an error
// on either bus fails the test, and so does a sender that never finishes.
// The sender's pipeline need not post EOS (a live RTCP udpsrc keeps it
// running); `done` reads whatever marks its end.  Errors the receiver posts
// within 0.5 s after that fail the test too.
inline void run_sender_and_receiver(GstElement *sender, GstElement *receiver, const std::function<bool()> &done) {
  GstBus *sbus = gst_element_get_bus(sender), *rbus = gst_element_get_bus(receiver);
  bool finished = false;
  for (int i = 0; i < 300 && !finished; ++i) {
    for (GstBus *bus : {sbus, rbus}) {
      GstMessage *msg = gst_bus_timed_pop_filtered(bus, 50 * GST_MSECOND, GST_MESSAGE_ERROR);
      if (msg) {
        GError *e = nullptr;
        gst_message_parse_error(msg, &e, nullptr);
        fail("pipeline error: %s", e->message);
      }
    }
    finished = done();
  }
  fail_unless(finished, "sender did not finish");
  fail_if(gst_bus_timed_pop_filtered(rbus, 500 * GST_MSECOND, GST_MESSAGE_ERROR));  // drain
  gst_object_unref(sbus);
  gst_object_unref(rbus);
}

inline GstBuffer *rgba_buffer(const std::vector<uint8_t> &pixels, GstClockTime pts, GstClockTime duration) {
  GstBuffer *b = gst_buffer_new_memdup(pixels.data(), pixels.size());
  GST_BUFFER_PTS(b) = pts;
  GST_BUFFER_DURATION(b) = duration;
  return b;
}

inline std::vector<uint8_t> buffer_bytes(GstBuffer *b) {
  GstMapInfo m;
  std::vector<uint8_t> out;
  if (gst_buffer_map(b, &m, GST_MAP_READ)) {
    out.assign(m.data, m.data + m.size);
    gst_buffer_unmap(b, &m);
  }
  return out;
}

// The RGBA pixels of a raw buffer (tightly packed copy of a width x height frame).
inline std::vector<uint8_t> rgba_pixels(GstBuffer *b, int w, int h) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGBA, w, h);
  GstVideoFrame f;
  std::vector<uint8_t> out(static_cast<size_t>(w) * h * 4);
  if (gst_video_frame_map(&f, &info, b, GST_MAP_READ)) {
    for (int y = 0; y < h; ++y)
      memcpy(&out[static_cast<size_t>(y) * w * 4],
             static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0),
             static_cast<size_t>(w) * 4);
    gst_video_frame_unmap(&f);
  }
  return out;
}

}  // namespace balance::test
