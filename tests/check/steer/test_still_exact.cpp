// SPDX-License-Identifier: LGPL-2.1-or-later
// A still view converges to the direct level-7 render byte for byte (lossless
// frames after the lossy ones, codec/encoder.h emit_lossless); the decoder marks
// exactly those frames with GstBalanceExact; a moving camera never sends a
// lossless frame.  Also for remote requests (fed through submit-request as
// they would arrive on request-port): a view asked for again under new
// request ids still converges, a remote camera that moves never pays for it.
// Over TCP with volraynav as the client: test_still_remote.cpp.
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

#include <cstring>
#include <string>
#include <vector>

#include "control/frame_request.h"
#include "tests/check/steer/still_util.h"

using namespace steer_test;
using namespace still_test;

namespace {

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

// Runs `desc` (elements named enc and dec, if present) to EOS into `c`.
void run(const std::string &desc, Capture &c, int *dropped = nullptr) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  add_probe(p, "dec", "src", grab_decoded, &c);
  add_probe(p, "enc", "src", grab_coded, &c);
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
  gst_object_unref(p);
}

// A remote client on every coded frame: the next request (client 7, the
// next sequence) for the camera at `azimuth`, moved by `step` after each,
// through volraysrc's submit-request (the message as on request-port).  Runs
// on the streaming thread after the frame was coded, so volraysrc sees the
// request before its next buffer, however fast the machine.
struct Requester {
  GstElement *src = nullptr;
  double azimuth = 30.0, step = 0.0;
  guint32 sequence = 0;
};

GstPadProbeReturn request_per_frame(GstPad *, GstPadProbeInfo *, gpointer data) {
  auto *r = static_cast<Requester *>(data);
  balance::FrameRequest q;  // volraysrc's camera defaults, as kView's
  q.client_id = 7;
  q.sequence = ++r->sequence;
  q.flags = balance::kRequestCamera;
  q.azimuth = r->azimuth;
  r->azimuth += r->step;
  const auto msg = balance::encode_frame_request(q);
  GBytes *bytes = g_bytes_new(msg.data(), msg.size());
  gboolean ok = FALSE;
  g_signal_emit_by_name(r->src, "submit-request", bytes, "test", &ok);
  g_bytes_unref(bytes);
  fail_unless(ok, "request %u refused", q.sequence);
  return GST_PAD_PROBE_OK;
}

// `desc` to EOS with a Requester on balanceenc's output.
void run_requested(const std::string &desc, Requester &r, Capture &c) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  r.src = gst_bin_get_by_name(GST_BIN(p), "src");
  add_probe(p, "dec", "src", grab_decoded, &c);
  add_probe(p, "enc", "src", grab_coded, &c);
  add_probe(p, "enc", "src", request_per_frame, &r);
  std::string error;
  run_to_eos(p, 90, &error);
  fail_unless(error.empty(), "%s", error.c_str());
  gst_object_unref(r.src);
  gst_object_unref(p);
}

}  // namespace

GST_START_TEST(test_still_view_becomes_exact) {
  const std::vector<uint8_t> ref = direct_render();
  Capture c;
  run(std::string(kView) + " num-buffers=40" + kCaps +
          " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink",
      c);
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
  Capture c;
  run(std::string(kView) + " num-buffers=80" + kCaps +
          " ! balanceenc name=enc latency=150 bandwidth=20000 ! rtpbalancepay mtu=400 ! "
          "rtpbalancedepay name=depay ! balancedec name=dec ! fakesink",
      c, &packets);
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
  Capture c;
  run("volraysrc dataset-size=16 num-buffers=8 camera-path=" + path + kCaps +
          " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink",
      c);
  unlink(path.c_str());
  fail_unless(c.coded >= 8);
  fail_unless_equals_int(c.lossless, 0);
  for (bool e : c.exact) fail_unless(!e);
}
GST_END_TEST;

// The same view asked for again on every frame, each time under a new
// request id (a client re-sending its camera): every request is answered
// (its echo on a decoded frame), and the view converges all the same.
GST_START_TEST(test_rerequested_still_view_becomes_exact) {
  const std::vector<uint8_t> ref = direct_render();
  Requester r;
  Capture c;
  run_requested(std::string(kView) + " is-live=true num-buffers=40" + kCaps +
                    " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink",
                r, c);
  fail_unless(r.sequence >= 20, "%u requests", r.sequence);
  fail_unless(c.lossless > 0, "no lossless frame");
  for (size_t i = 0; i < c.frames.size(); ++i)
    if (c.exact[i]) fail_unless(c.frames[i] == ref, "frame %zu marked exact differs from the render", i);
  fail_unless(c.frames.back() == ref);
  fail_unless(c.exact.back());
  // Each frame answered the newest request (one echo per frame from the
  // second on): the client's latency matching sees every request answered.
  guint answered = 0;
  for (size_t i = 1; i < c.echo.size(); ++i) answered += c.echo[i] != 0 && c.echo[i] != c.echo[i - 1];
  fail_unless(answered + 2 >= c.echo.size(), "%u of %zu frames answered a new request", answered, c.echo.size());
}
GST_END_TEST;

// A remote client that moves the camera on every frame: every frame is a new
// view, never refined in repeats, never a lossless frame.
GST_START_TEST(test_remote_moving_camera_sends_no_lossless_frame) {
  Requester r;
  r.azimuth = 37.0;  // every request another view, the first one too
  r.step = 7.0;
  Capture c;
  run_requested(std::string(kView) + " is-live=true num-buffers=12" + kCaps +
                    " ! balanceenc name=enc latency=150 bandwidth=20000 ! balancedec name=dec ! fakesink",
                r, c);
  fail_unless(c.coded >= 12, "%u frames", c.coded);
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
  tcase_add_test(tc, test_rerequested_still_view_becomes_exact);
  tcase_add_test(tc, test_remote_moving_camera_sends_no_lossless_frame);
  return s;
}

GST_CHECK_MAIN(still_exact);
