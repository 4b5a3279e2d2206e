// SPDX-License-Identifier: LGPL-2.1-or-later
// A still view converges to the direct level-7 render byte for byte (lossless
// frames after the lossy ones, codec/encoder.h emit_lossless); the decoder marks
// exactly those frames with GstBalanceExact; a moving camera never sends a
// lossless frame.
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

#include <cstring>
#include <string>
#include <vector>

#include "codec/frame_header.h"
#include "steer_util.h"

using namespace steer_test;

namespace {

struct Capture {
  std::vector<std::vector<uint8_t>> frames;  // decoded, tight rows
  std::vector<bool> exact;
  guint lossless = 0, coded = 0;
};

GstPadProbeReturn grab_decoded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<Capture *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  GstMapInfo m;
  fail_unless(gst_buffer_map(b, &m, GST_MAP_READ));
  c->frames.emplace_back(m.data, m.data + m.size);
  gst_buffer_unmap(b, &m);
  c->exact.push_back(gst_buffer_get_custom_meta(b, "GstBalanceExact") != nullptr);
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn grab_coded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<Capture *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  guint8 flags = 0;
  if (gst_buffer_extract(b, 16, &flags, 1) == 1 && (flags & balance::kFlagLossless)) ++c->lossless;
  ++c->coded;
  return GST_PAD_PROBE_OK;
}

// Drops every 50th packet arriving at the depayloader (2 % loss).
GstPadProbeReturn lossy(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *n = static_cast<int *>(data);
  if (!(info->type & GST_PAD_PROBE_TYPE_BUFFER_LIST)) return ++*n % 50 == 0 ? GST_PAD_PROBE_DROP : GST_PAD_PROBE_OK;
  GstBufferList *list = gst_buffer_list_make_writable(GST_PAD_PROBE_INFO_BUFFER_LIST(info));
  for (guint i = 0; i < gst_buffer_list_length(list);)
    if (++*n % 50 == 0)
      gst_buffer_list_remove(list, i, 1);
    else
      ++i;
  GST_PAD_PROBE_INFO_DATA(info) = list;
  return GST_PAD_PROBE_OK;
}

// Runs `desc` (elements named enc and dec, if present) to EOS.
Capture run(const std::string &desc, const char *grab_at = "dec", int *dropped = nullptr) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  Capture c;
  GstElement *d = gst_bin_get_by_name(GST_BIN(p), grab_at);
  GstPad *dp = gst_element_get_static_pad(d, "src");
  gst_pad_add_probe(dp, GST_PAD_PROBE_TYPE_BUFFER, grab_decoded, &c, nullptr);
  GstElement *e = gst_bin_get_by_name(GST_BIN(p), "enc");
  GstPad *ep = e ? gst_element_get_static_pad(e, "src") : nullptr;
  if (ep) gst_pad_add_probe(ep, GST_PAD_PROBE_TYPE_BUFFER, grab_coded, &c, nullptr);
  if (GstElement *depay = gst_bin_get_by_name(GST_BIN(p), "depay")) {
    GstPad *pp = gst_element_get_static_pad(depay, "sink");
    gst_pad_add_probe(pp, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
                      lossy, dropped, nullptr);
    gst_object_unref(pp);
    gst_object_unref(depay);
  }
  std::string error;
  run_to_eos(p, 90, &error);
  fail_unless(error.empty(), "%s", error.c_str());
  if (ep) gst_object_unref(ep);
  if (e) gst_object_unref(e);
  gst_object_unref(dp);
  gst_object_unref(d);
  gst_object_unref(p);
  return c;
}

const char *kView = "volraysrc name=src dataset-size=16 azimuth=30 elevation=20";
const char *kCaps = " ! video/x-raw,width=64,height=48,framerate=30/1";

std::vector<uint8_t> direct_render() {
  const Capture c = run(std::string(kView) + " frame-time=0 num-buffers=1" + kCaps + " ! fakesink", "src");
  fail_unless_equals_int(c.frames.size(), 1);
  return c.frames[0];
}

}  // namespace

GST_START_TEST(test_still_view_becomes_exact) {
  const std::vector<uint8_t> ref = direct_render();
  const Capture c = run(std::string(kView) + " num-buffers=40" + kCaps +
                        " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink");
  fail_unless(c.frames.size() >= 10, "%zu frames", c.frames.size());
  fail_unless(c.lossless > 0, "no lossless frame");
  size_t first_exact = c.frames.size();
  for (size_t i = 0; i < c.frames.size(); ++i) {
    // Never an exact mark on a frame that is not the direct render.
    if (c.exact[i]) fail_unless(c.frames[i] == ref, "frame %zu marked exact differs from the render", i);
    if (c.exact[i] && first_exact == c.frames.size()) first_exact = i;
  }
  fail_unless(first_exact < c.frames.size(), "never exact (%u lossless frames of %u)", c.lossless, c.coded);
  fail_unless(c.frames.back() == ref);
  fail_unless(c.exact.back());
}
GST_END_TEST;

// Over RTP with every 50th packet lost: a frame with a lost slice is never
// marked exact; the key frame balancedec asks for repairs it, and the view
// still ends exact.
GST_START_TEST(test_still_view_exact_over_lossy_rtp) {
  const std::vector<uint8_t> ref = direct_render();
  int packets = 0;
  const Capture c = run(std::string(kView) + " num-buffers=80" + kCaps +
                            " ! balanceenc name=enc latency=150 bandwidth=20000 ! rtpbalancepay mtu=400 ! "
                            "rtpbalancedepay name=depay ! balancedec name=dec ! fakesink",
                        "dec", &packets);
  fail_unless(packets >= 100, "%d packets: too few for the loss to bite", packets);
  fail_unless(c.lossless > 0);
  for (size_t i = 0; i < c.frames.size(); ++i)
    if (c.exact[i]) fail_unless(c.frames[i] == ref, "frame %zu marked exact differs from the render", i);
  fail_unless(c.frames.back() == ref);
  fail_unless(c.exact.back());
}
GST_END_TEST;

GST_START_TEST(test_moving_camera_sends_no_lossless_frame) {
  const std::string path = camera_path_file();
  const Capture c = run("volraysrc dataset-size=16 num-buffers=8 camera-path=" + path + kCaps +
                        " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink");
  unlink(path.c_str());
  fail_unless(c.coded >= 8);
  fail_unless_equals_int(c.lossless, 0);
  for (bool e : c.exact) fail_unless(!e);
}
GST_END_TEST;

static Suite *still_exact_suite() {
  Suite *s = suite_create("still_exact");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_still_view_becomes_exact);
  tcase_add_test(tc, test_still_view_exact_over_lossy_rtp);
  tcase_add_test(tc, test_moving_camera_sends_no_lossless_frame);
  return s;
}

GST_CHECK_MAIN(still_exact);
