// SPDX-License-Identifier: LGPL-2.1-or-later
// volraynav protocol=rtsp finds its RTSP source by what it can do: the first
// element upstream with rtspsrc's "set-parameter" action signal, whatever its
// factory; or the application wires it with the rtsp-source property.  A fake
// source here records the SET_PARAMETERs and answers 200.
#include <gst/check/gstcheck.h>

#include <mutex>
#include <string>
#include <vector>

#include "control/frame_request.h"
#include "remote_util.h"

// ---- a fake RTSP source: a live test source in a bin, with the action signal

struct FakeRtspSrc {
  GstBin parent;
};
struct FakeRtspSrcClass {
  GstBinClass parent_class;
  gboolean (*set_parameter)(FakeRtspSrc *, const gchar *, const gchar *, const gchar *, GstPromise *);
};

static std::mutex g_lock;
static std::vector<balance::FrameRequest> g_received;  // decoded SET_PARAMETER bodies

static gboolean fake_set_parameter(FakeRtspSrc *, const gchar *name, const gchar *value, const gchar *,
                                   GstPromise *promise) {
  if (g_strcmp0(name, "volray-request") == 0 && value) {
    gsize size = 0;
    guchar *bytes = g_base64_decode(value, &size);
    std::lock_guard<std::mutex> guard(g_lock);
    g_received.push_back(balance::decode_frame_request(bytes, size));
    g_free(bytes);
  }
  if (promise) gst_promise_reply(promise, gst_structure_new("reply", "rtsp-code", G_TYPE_INT, 200, nullptr));
  return TRUE;
}

G_DEFINE_TYPE(FakeRtspSrc, fake_rtsp_src, GST_TYPE_BIN)

static void fake_rtsp_src_class_init(FakeRtspSrcClass *klass) {
  klass->set_parameter = fake_set_parameter;
  g_signal_new("set-parameter", G_TYPE_FROM_CLASS(klass),
               static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
               G_STRUCT_OFFSET(FakeRtspSrcClass, set_parameter), nullptr, nullptr, nullptr, G_TYPE_BOOLEAN, 4,
               G_TYPE_STRING, G_TYPE_STRING, G_TYPE_STRING, GST_TYPE_PROMISE);
}

static void fake_rtsp_src_init(FakeRtspSrc *self) {
  GstElement *src = gst_element_factory_make("videotestsrc", nullptr);
  g_object_set(src, "is-live", TRUE, nullptr);
  gst_bin_add(GST_BIN(self), src);
  GstPad *pad = gst_element_get_static_pad(src, "src");
  gst_element_add_pad(GST_ELEMENT(self), gst_ghost_pad_new("src", pad));
  gst_object_unref(pad);
}

static size_t received() {
  std::lock_guard<std::mutex> guard(g_lock);
  return g_received.size();
}

// Waits (bounded, polling) for a first SET_PARAMETER; returns its request.
static balance::FrameRequest wait_request() {
  for (int i = 0; i < 4000 && received() == 0; ++i) g_usleep(5000);
  std::lock_guard<std::mutex> guard(g_lock);
  fail_unless(!g_received.empty(), "no SET_PARAMETER reached the source");
  return g_received.front();
}

static GstElement *play(const char *desc) {
  {
    std::lock_guard<std::mutex> guard(g_lock);
    g_received.clear();
  }
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc, &err);
  fail_unless(pipe != nullptr && err == nullptr, "%s", err ? err->message : "");
  return pipe;
}

static void stop(GstElement *pipe) {
  fail_unless(gst_element_set_state(pipe, GST_STATE_NULL) == GST_STATE_CHANGE_SUCCESS);
  gst_object_unref(pipe);
}

GST_START_TEST(test_found_upstream_by_signal) {
  GstElement *pipe = play("fakertspsrc ! queue ! volraynav name=nav protocol=rtsp azimuth=120 elevation=10 ! fakesink");
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  const balance::FrameRequest r = wait_request();
  fail_unless(r.flags & balance::kRequestCamera);
  fail_unless(r.azimuth == 120.0 && r.elevation == 10.0);
  GstElement *nav = gst_bin_get_by_name(GST_BIN(pipe), "nav");
  fail_unless(wait_stat(nav, "stats", "sent", 1) >= 1);
  gst_object_unref(nav);
  stop(pipe);
}
GST_END_TEST;

// Not upstream of volraynav: the application names it.
GST_START_TEST(test_wired_by_property) {
  GstElement *pipe = play(
      "videotestsrc is-live=true ! volraynav name=nav protocol=rtsp azimuth=-75 ! fakesink "
      "fakertspsrc name=rtsp ! fakesink");
  GstElement *nav = gst_bin_get_by_name(GST_BIN(pipe), "nav");
  GstElement *rtsp = gst_bin_get_by_name(GST_BIN(pipe), "rtsp");
  g_object_set(nav, "rtsp-source", rtsp, nullptr);
  GstElement *got = nullptr;
  g_object_get(nav, "rtsp-source", &got, nullptr);
  fail_unless(got == rtsp);
  gst_object_unref(got);
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(wait_request().azimuth == -75.0);
  gst_object_unref(rtsp);
  gst_object_unref(nav);
  stop(pipe);
}
GST_END_TEST;

// No such element anywhere: sending fails (counted), nothing is sent.
GST_START_TEST(test_no_source) {
  GstElement *pipe = play("videotestsrc is-live=true ! volraynav name=nav protocol=rtsp ! fakesink");
  GstElement *nav = gst_bin_get_by_name(GST_BIN(pipe), "nav");
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(wait_stat(nav, "stats", "send-errors", 1) >= 1);
  fail_unless_equals_int(static_cast<int>(stat(nav, "stats", "sent")), 0);
  gst_object_unref(nav);
  stop(pipe);
}
GST_END_TEST;

static Suite *rtsp_source_suite() {
  gst_element_register(nullptr, "fakertspsrc", GST_RANK_NONE, fake_rtsp_src_get_type());
  Suite *s = suite_create("rtsp_source");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_found_upstream_by_signal);
  tcase_add_test(tc, test_wired_by_property);
  tcase_add_test(tc, test_no_source);
  return s;
}

GST_CHECK_MAIN(rtsp_source);
