// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers of the still-view tests: the decoded frames with their exact marks
// (GstBalanceExact) and request echoes (GstVolrayEcho), the coded frames with
// their lossless flags, and the direct level-7 render they are compared with.
#pragma once

#include <gst/check/gstcheck.h>

#include <mutex>
#include <string>
#include <vector>

#include "codec/frame_header.h"
#include "tests/check/steer/steer_util.h"

namespace still_test {

// The still view of the tests and its caps (64x48: a few blocks, fast).
inline const char *const kView = "volraysrc name=src dataset-size=16 azimuth=30 elevation=20";
inline const char *const kCaps = " ! video/x-raw,width=64,height=48,framerate=30/1";

// What the probes saw; they run on streaming threads, the test reads under `lock`.
struct Capture {
  std::mutex lock;
  std::vector<std::vector<uint8_t>> frames;  // decoded, tight rows
  std::vector<bool> exact;
  std::vector<guint> echo;  // the request echo each decoded frame carries, 0: none
  guint lossless = 0, coded = 0;
};

inline GstPadProbeReturn grab_decoded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<Capture *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  GstMapInfo m;
  fail_unless(gst_buffer_map(b, &m, GST_MAP_READ));
  guint echo = 0;
  if (gst_meta_get_info("GstVolrayEcho"))
    if (GstCustomMeta *cm = gst_buffer_get_custom_meta(b, "GstVolrayEcho"))
      gst_structure_get_uint(gst_custom_meta_get_structure(cm), "echo", &echo);
  std::lock_guard<std::mutex> guard(c->lock);
  c->frames.emplace_back(m.data, m.data + m.size);
  gst_buffer_unmap(b, &m);
  c->exact.push_back(gst_buffer_get_custom_meta(b, "GstBalanceExact") != nullptr);
  c->echo.push_back(echo);
  return GST_PAD_PROBE_OK;
}

inline GstPadProbeReturn grab_coded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<Capture *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  guint8 flags = 0;
  std::lock_guard<std::mutex> guard(c->lock);
  if (gst_buffer_extract(b, 16, &flags, 1) == 1 && (flags & balance::kFlagLossless)) ++c->lossless;
  ++c->coded;
  return GST_PAD_PROBE_OK;
}

// A buffer probe on the pad `pad` of the element named `name` in `bin`.
inline void add_probe(GstElement *bin, const char *name, const char *pad, GstPadProbeCallback cb, gpointer data) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(bin), name);
  fail_unless(e != nullptr, "no element %s", name);
  GstPad *p = gst_element_get_static_pad(e, pad);
  gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, cb, data, nullptr);
  gst_object_unref(p);
  gst_object_unref(e);
}

// The image volraysrc frame-time=0 renders of `view` (level 7 everywhere).
inline std::vector<uint8_t> direct_render(const std::string &view = kView) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch((view + " frame-time=0 num-buffers=1" + kCaps + " ! fakesink").c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  Capture c;
  add_probe(p, "src", "src", grab_decoded, &c);
  std::string error;
  steer_test::run_to_eos(p, 60, &error);
  fail_unless(error.empty(), "%s", error.c_str());
  gst_object_unref(p);
  fail_unless_equals_int(c.frames.size(), 1);
  return c.frames[0];
}

}  // namespace still_test
