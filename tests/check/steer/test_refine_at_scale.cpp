// SPDX-License-Identifier: LGPL-2.1-or-later
// Refinement at frame sizes where the controller used to stop early (issue
// 10): with a latency budget far above what the frame needs (60 s, so the
// outcome does not depend on the machine's speed) and a link far wider than
// the frame, balanceenc refines until the frame is at level 7 or its predicted
// error at the quantization floor, and the decoded frame is within 40 dB of
// volraysrc's direct level-7 render.  At 768x450 the one-step rule of the
// error model before version 3 stopped after 2 iterations with 31-33 dB.
#include <gst/app/gstappsink.h>
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

struct Frame {
  int w = 0, h = 0;
  std::vector<uint8_t> rgba;
};

// The first buffer an appsink named "out" receives, and the element messages.
Frame first_frame(const std::string &launch, std::vector<GstStructure *> *messages) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  fail_unless(pipe != nullptr, "%s: %s", launch.c_str(), err ? err->message : "?");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "out");
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  GstSample *sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 120 * GST_SECOND);
  fail_unless(sample != nullptr, "no frame from %s", launch.c_str());
  GstVideoInfo info;
  fail_unless(gst_video_info_from_caps(&info, gst_sample_get_caps(sample)));
  GstVideoFrame vf;
  fail_unless(gst_video_frame_map(&vf, &info, gst_sample_get_buffer(sample), GST_MAP_READ));
  Frame f;
  f.w = GST_VIDEO_INFO_WIDTH(&info);
  f.h = GST_VIDEO_INFO_HEIGHT(&info);
  f.rgba.resize(static_cast<size_t>(f.w) * f.h * 4);
  for (int y = 0; y < f.h; ++y)
    memcpy(f.rgba.data() + static_cast<size_t>(y) * f.w * 4,
           static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&vf, 0)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(&vf, 0),
           static_cast<size_t>(f.w) * 4);
  gst_video_frame_unmap(&vf);
  gst_sample_unref(sample);
  // The frame message is posted right after the push that delivered the frame.
  g_usleep(100000);
  GstBus *bus = gst_element_get_bus(pipe);
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
    if (messages && gst_message_get_structure(m)) messages->push_back(gst_structure_copy(gst_message_get_structure(m)));
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return f;
}

double psnr(const Frame &a, const Frame &b) {
  double se = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = static_cast<double>(a.rgba[i]) - b.rgba[i];
    se += d * d;
    ++n;
  }
  return se > 0 ? 10.0 * std::log10(255.0 * 255.0 / (se / n)) : INFINITY;
}

void check_refines(int w, int h) {
  const std::string src = "volraysrc dataset=supernova dataset-size=32 azimuth=30 elevation=10 ";
  const std::string caps = "video/x-raw,format=RGBA,width=" + std::to_string(w) + ",height=" + std::to_string(h);
  const Frame direct =
      first_frame(src + "frame-time=0 num-buffers=1 ! " + caps + " ! appsink name=out sync=false", nullptr);
  std::vector<GstStructure *> msgs;
  const Frame sent =
      first_frame(src + "num-buffers=100000 ! " + caps +
                      " ! balanceenc latency=60000 iteration-time=40 bandwidth=1000000000 post-iterations=true"
                      " ! balancedec ! " +
                      caps + " ! appsink name=out sync=false",
                  &msgs);
  fail_unless(sent.w == w && sent.h == h);
  const GstStructure *frame = nullptr;
  for (const GstStructure *s : msgs)
    if (gst_structure_has_name(s, "balanceenc-frame") && !frame) frame = s;
  fail_unless(frame != nullptr, "no balanceenc-frame message");
  guint iterations = 0;
  fail_unless(gst_structure_get_uint(frame, "iterations", &iterations));
  const char *reason = gst_structure_get_string(frame, "stop-reason");
  const double p = psnr(direct, sent);
  GST_INFO("%dx%d: %u iterations, %s, %.2f dB", w, h, iterations, reason, p);
  fail_unless(g_strcmp0(reason, "time-up") != 0, "%dx%d: ran out of a 60 s budget", w, h);
  fail_unless(iterations >= 6, "%dx%d: stopped after %u iterations (%s)", w, h, iterations, reason);
  fail_unless(p >= 40.0, "%dx%d: %.2f dB against the direct render (%u iterations, %s)", w, h, p, iterations, reason);
  // A stop on an error crossing only where nothing reachable beats sending now.
  for (const GstStructure *s : msgs) {
    if (!gst_structure_has_name(s, "balanceenc-iteration") ||
        g_strcmp0(gst_structure_get_string(s, "decision"), "error-crossing") != 0)
      continue;
    double now = 0, far = NAN;
    fail_unless(gst_structure_get_double(s, "error-predicted", &now));
    gst_structure_get_double(s, "error-far", &far);
    fail_unless(std::isfinite(far) && far >= 0.99 * now - 1e-12, "stopped at E_now %g with E_far %g", now, far);
  }
  for (GstStructure *s : msgs) gst_structure_free(s);
}

}  // namespace

GST_START_TEST(test_refines_at_160x96) { check_refines(160, 96); }
GST_END_TEST;

GST_START_TEST(test_refines_at_768x450) { check_refines(768, 450); }
GST_END_TEST;

static Suite *refine_suite(void) {
  Suite *s = suite_create("refine_at_scale");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 240);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_refines_at_160x96);
  tcase_add_test(tc, test_refines_at_768x450);
  return s;
}

GST_CHECK_MAIN(refine);
