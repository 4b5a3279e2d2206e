// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc element tests (GstHarness and small pipelines, tiny frames).
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/navigation.h>
#include <gst/video/video.h>

#include <cstdio>
#include <string>
#include <vector>

#include "gst/gstvolraymeta.h"
#include "gst/steering.h"

static const char *kSmallCaps = "video/x-raw,format=RGBA,width=32,height=24,framerate=10/1";

// A harness around one volraysrc with "name=value ..." properties (not a bin,
// so h->element is the source itself).
static GstHarness *new_harness(const std::string &props) {
  GstElement *src = gst_element_factory_make("volraysrc", nullptr);
  fail_unless(src != nullptr);
  gchar **kv = g_strsplit(props.c_str(), " ", -1);
  for (gchar **p = kv; *p; ++p) {
    gchar *eq = strchr(*p, '=');
    if (!eq) continue;
    *eq = '\0';
    gst_util_set_object_arg(G_OBJECT(src), *p, eq + 1);
  }
  g_strfreev(kv);
  GstHarness *h = gst_harness_new_with_element(src, nullptr, "src");
  gst_object_unref(src);
  return h;
}

static GstHarness *small_harness(const char *props) {
  GstHarness *h = new_harness(std::string("dataset-size=16 ") + props);
  gst_harness_set_sink_caps_str(h, kSmallCaps);
  gst_harness_play(h);
  return h;
}

static std::vector<guint8> pixels(GstBuffer *buf) {
  GstMapInfo map;
  fail_unless(gst_buffer_map(buf, &map, GST_MAP_READ));
  std::vector<guint8> v(map.data, map.data + map.size);
  gst_buffer_unmap(buf, &map);
  return v;
}

GST_START_TEST(test_negotiation_and_meta) {
  GstHarness *h = small_harness("frame-time=0");
  GstBuffer *buf = gst_harness_pull(h);
  fail_unless(buf != nullptr);
  fail_unless_equals_int(gst_buffer_get_size(buf), 32 * 24 * 4);
  GstVolrayMeta *meta = gst_buffer_get_volray_meta(buf);
  fail_unless(meta != nullptr);
  fail_unless_equals_int(meta->blocks_x, 4);
  fail_unless_equals_int(meta->blocks_y, 3);
  fail_unless(meta->final);
  for (guint i = 0; i < meta->blocks_x * meta->blocks_y; ++i) fail_unless_equals_int(meta->levels[i], 7);
  fail_unless(meta->total_rays == 32 * 24 * 4);  // one direct render's ray passes
  fail_unless(meta->total_samples > 0);
  // Not everything is background: the dataset is visible.
  auto px = pixels(buf);
  int lit = 0;
  for (size_t i = 0; i < px.size(); i += 4) lit += px[i] > 20 || px[i + 1] > 20 || px[i + 2] > 20;
  fail_unless(lit > 32 * 24 / 10, "only %d lit pixels", lit);
  GstCaps *caps = gst_pad_get_current_caps(h->sinkpad);
  GstStructure *s = gst_caps_get_structure(caps, 0);
  fail_unless_equals_string(gst_structure_get_string(s, "format"), "RGBA");
  gst_caps_unref(caps);
  gst_buffer_unref(buf);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_default_caps) {
  GstHarness *h = new_harness("dataset-size=8 frame-time=1");
  gst_harness_play(h);
  GstBuffer *buf = gst_harness_pull(h);
  GstCaps *caps = gst_pad_get_current_caps(h->sinkpad);
  GstVideoInfo info;
  fail_unless(gst_video_info_from_caps(&info, caps));
  fail_unless_equals_int(GST_VIDEO_INFO_WIDTH(&info), 640);
  fail_unless_equals_int(GST_VIDEO_INFO_HEIGHT(&info), 360);
  fail_unless_equals_int(GST_VIDEO_INFO_FPS_N(&info), 30);
  gst_caps_unref(caps);
  gst_buffer_unref(buf);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_deterministic) {
  std::vector<guint8> first;
  for (int run = 0; run < 2; ++run) {
    GstHarness *h = small_harness("frame-time=0 dataset=supernova jitter=true");
    GstBuffer *buf = gst_harness_pull(h);
    auto px = pixels(buf);
    if (run == 0)
      first = px;
    else
      fail_unless(px == first, "two runs gave different pixels");
    gst_buffer_unref(buf);
    gst_harness_teardown(h);
  }
}
GST_END_TEST;

static GstMessage *run_pipeline(const char *desc, GstState target, GstClockTime timeout) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc, &err);
  fail_unless(pipe != nullptr, "parse: %s", err ? err->message : "?");
  g_clear_error(&err);
  gst_element_set_state(pipe, target);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg =
      gst_bus_timed_pop_filtered(bus, timeout, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipe);
  return msg;
}

GST_START_TEST(test_eos) {
  GstMessage *msg =
      run_pipeline("volraysrc num-buffers=3 dataset-size=8 frame-time=0 ! video/x-raw,width=16,height=16 ! fakesink",
                   GST_STATE_PLAYING, 20 * GST_SECOND);
  fail_unless(msg != nullptr && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS);
  gst_message_unref(msg);
}
GST_END_TEST;

// num-buffers counts frames, not the refinement iterations of a steered
// frame: behind balanceenc, num-buffers=3 gives three finished frames (in more
// iterations) and at least three decoded pictures.
struct FrameCount {
  int iterations = 0, finals = 0, decoded = 0;
};

static GstPadProbeReturn count_source(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<FrameCount *>(data);
  GstVolrayMeta *meta = gst_buffer_get_volray_meta(GST_PAD_PROBE_INFO_BUFFER(info));
  c->iterations++;
  if (meta && meta->final) c->finals++;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn count_decoded(GstPad *, GstPadProbeInfo *, gpointer data) {
  static_cast<FrameCount *>(data)->decoded++;
  return GST_PAD_PROBE_OK;
}

GST_START_TEST(test_num_buffers_counts_frames) {
  GstElement *pipe = gst_parse_launch(
      "volraysrc name=src num-buffers=3 dataset-size=16 ! video/x-raw,width=64,height=48,framerate=30/1 ! "
      "balanceenc ! balancedec ! fakesink name=sink",
      nullptr);
  fail_unless(pipe != nullptr);
  FrameCount count;
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src"), *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  GstPad *src_pad = gst_element_get_static_pad(src, "src"), *sink_pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(src_pad, GST_PAD_PROBE_TYPE_BUFFER, count_source, &count, nullptr);
  gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, count_decoded, &count, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  fail_unless(msg != nullptr && GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS);
  gst_message_unref(msg);
  gst_element_set_state(pipe, GST_STATE_NULL);
  fail_unless_equals_int(count.finals, 3);
  fail_unless(count.iterations > count.finals, "steered frames refine in several iterations (%d)", count.iterations);
  fail_unless(count.decoded >= 3, "%d decoded pictures", count.decoded);
  gst_object_unref(src_pad);
  gst_object_unref(sink_pad);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(bus);
  gst_object_unref(pipe);
}
GST_END_TEST;

GST_START_TEST(test_state_changes) {
  GstElement *pipe = gst_parse_launch(
      "volraysrc dataset-size=8 frame-time=0 ! video/x-raw,width=16,height=16 ! fakesink sync=false", nullptr);
  fail_unless(pipe != nullptr);
  for (int i = 0; i < 6; ++i) {
    fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
    fail_unless(gst_element_get_state(pipe, nullptr, nullptr, 10 * GST_SECOND) == GST_STATE_CHANGE_SUCCESS);
    if (i % 2) g_usleep(20000);
    fail_unless(gst_element_set_state(pipe, i % 3 == 0 ? GST_STATE_READY : GST_STATE_NULL) == GST_STATE_CHANGE_SUCCESS);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}
GST_END_TEST;

GST_START_TEST(test_live) {
  GstHarness *h = new_harness("dataset-size=16 is-live=true frame-time=0");
  gst_harness_use_systemclock(h);  // the harness's test clock would never advance
  gst_harness_set_sink_caps_str(h, kSmallCaps);
  gst_harness_play(h);
  GstBuffer *a = gst_harness_pull(h);
  GstBuffer *b = gst_harness_pull(h);  // a repeat, one frame later
  fail_unless(GST_BUFFER_PTS_IS_VALID(a) && GST_BUFFER_PTS_IS_VALID(b));
  fail_unless(GST_BUFFER_PTS(b) > GST_BUFFER_PTS(a));
  GstQuery *q = gst_query_new_latency();
  fail_unless(gst_pad_peer_query(h->sinkpad, q));
  gboolean live = FALSE;
  gst_query_parse_latency(q, &live, nullptr, nullptr);
  fail_unless(live);
  gst_query_unref(q);
  fail_unless(pixels(a) == pixels(b));
  gst_buffer_unref(a);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}
GST_END_TEST;

static guint64 request_of(GstBuffer *buf) {
  GstVolrayMeta *m = gst_buffer_get_volray_meta(buf);
  fail_unless(m != nullptr);
  return m->request_id;
}

// A non-live source repeats a finished frame as fast as downstream takes it, so
// the harness may hold repeats made before a change: skip to the first buffer of
// a newer request.
static GstBuffer *pull_newer(GstHarness *h, guint64 than) {
  for (int i = 0; i < 100000; ++i) {
    GstBuffer *b = gst_harness_pull(h);
    fail_unless(b != nullptr);
    if (request_of(b) > than) return b;
    gst_buffer_unref(b);
  }
  fail("no new frame request arrived");
  return nullptr;
}

// A live source showing its finished frame again waits for the frame period
// on the pipeline clock; a request ends that wait.  Here the clock is the
// harness's test clock, which never advances: a wait that no request ends
// never returns (gst_harness_pull gives up after 60 s).  Each request is made
// right after the previous frame is pulled, while the source heads into that
// wait; one that lands between its read of the requests and the wait's start
// used to find no wait to end.  That window is narrow and this test hits it
// by chance only; frame_scheduler.cpp checks it deterministically.
GST_START_TEST(test_live_request_ends_repeat_wait) {
  GstHarness *h = new_harness("dataset-size=8 is-live=true frame-time=0");
  gst_harness_set_sink_caps_str(h, kSmallCaps);
  gst_harness_play(h);
  GstBuffer *prev = gst_harness_pull(h);
  fail_unless(prev != nullptr);
  for (int i = 1; i <= 40; ++i) {
    g_object_set(h->element, "azimuth", 9.0 * i, nullptr);
    GstBuffer *b = pull_newer(h, request_of(prev));
    fail_unless(request_of(b) > request_of(prev), "request %d", i);
    gst_buffer_unref(prev);
    prev = b;
  }
  gst_buffer_unref(prev);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_navigation_changes_frame) {
  GstHarness *h = small_harness("frame-time=0");
  GstBuffer *a = gst_harness_pull(h);
  GstBuffer *same = gst_harness_pull(h);
  fail_unless_equals_uint64(request_of(a), request_of(same));  // still scene: a repeat
  fail_unless(
      gst_harness_push_upstream_event(h, gst_navigation_event_new_key_press("Left", GST_NAVIGATION_MODIFIER_NONE)));
  GstBuffer *b = pull_newer(h, request_of(a));
  fail_unless(pixels(a) != pixels(b), "rotating did not change the image");
  // Drag with button 1: press, move, release.
  gst_harness_push_upstream_event(h,
                                  gst_navigation_event_new_mouse_button_press(1, 10, 10, GST_NAVIGATION_MODIFIER_NONE));
  gst_harness_push_upstream_event(h, gst_navigation_event_new_mouse_move(30, 14, GST_NAVIGATION_MODIFIER_NONE));
  gst_harness_push_upstream_event(
      h, gst_navigation_event_new_mouse_button_release(1, 30, 14, GST_NAVIGATION_MODIFIER_NONE));
  double az = 0;
  g_object_get(h->element, "azimuth", &az, nullptr);
  fail_unless(std::abs(az - (30.0 + 5.0 - 10.0)) < 1e-9, "azimuth %f", az);
  gst_harness_push_upstream_event(h, gst_navigation_event_new_mouse_scroll(5, 5, 0, 1, GST_NAVIGATION_MODIFIER_NONE));
  double dist = 0;
  g_object_get(h->element, "distance", &dist, nullptr);
  fail_unless(dist < 2.2);
  GstBuffer *c = pull_newer(h, request_of(b));
  fail_unless(pixels(c) != pixels(b));
  for (GstBuffer *x : {a, same, b, c}) gst_buffer_unref(x);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_property_changes_frame) {
  GstHarness *h = small_harness("frame-time=0 shading=false");
  GstBuffer *a = gst_harness_pull(h);
  g_object_set(h->element, "transfer-function", "grayscale", nullptr);
  GstBuffer *b = pull_newer(h, request_of(a));
  fail_unless(pixels(a) != pixels(b));
  g_object_set(h->element, "shading", TRUE, nullptr);
  GstBuffer *c = pull_newer(h, request_of(b));
  fail_unless(pixels(c) != pixels(b));
  for (GstBuffer *x : {a, b, c}) gst_buffer_unref(x);
  gst_harness_teardown(h);
}
GST_END_TEST;

// The test plays the controller: it answers the steering query and sends plans.
static GstPadProbeReturn answer_steering(GstPad *, GstPadProbeInfo *info, gpointer) {
  GstQuery *q = GST_PAD_PROBE_INFO_QUERY(info);
  if (volray_steering_query_is(q)) {
    volray_steering_query_set_steering(q, TRUE);
    return GST_PAD_PROBE_HANDLED;
  }
  return GST_PAD_PROBE_OK;
}

GST_START_TEST(test_steering_protocol) {
  GstHarness *h = new_harness("dataset-size=16 frame-time=0 plan-timeout=5000");
  gst_pad_add_probe(h->sinkpad, GST_PAD_PROBE_TYPE_QUERY_DOWNSTREAM, answer_steering, nullptr, nullptr);
  gst_harness_set_sink_caps_str(h, kSmallCaps);
  gst_harness_play(h);

  GstBuffer *it0 = gst_harness_pull(h);
  GstVolrayMeta *m0 = gst_buffer_get_volray_meta(it0);
  fail_unless_equals_int(m0->iteration, 0);
  fail_if(m0->final);
  for (int i = 0; i < 12; ++i) fail_unless_equals_int(m0->levels[i], 0);
  fail_unless_equals_uint64(m0->rays, 12);  // one ray per block

  const guint32 blocks[] = {0, 5};
  gst_harness_push_upstream_event(h, volray_plan_event_new(m0->request_id, 0, FALSE, blocks, 2, 0));
  GstBuffer *it1 = gst_harness_pull(h);
  GstVolrayMeta *m1 = gst_buffer_get_volray_meta(it1);
  fail_unless_equals_int(m1->iteration, 1);
  fail_unless_equals_int(m1->levels[0], 1);
  fail_unless_equals_int(m1->levels[5], 1);
  fail_unless_equals_int(m1->levels[1], 0);
  fail_unless_equals_uint64(m1->rays, 6);

  // A stale plan (older iteration) is ignored; the right one is applied.
  gst_harness_push_upstream_event(h, volray_plan_event_new(m0->request_id, 0, TRUE, nullptr, 0, 0));
  gst_harness_push_upstream_event(h, volray_plan_event_new(m1->request_id, 1, FALSE, blocks, 1, 0));
  GstBuffer *it2 = gst_harness_pull(h);
  GstVolrayMeta *m2 = gst_buffer_get_volray_meta(it2);
  fail_unless_equals_int(m2->iteration, 2);
  fail_unless_equals_int(m2->levels[0], 2);
  fail_unless_equals_int(m2->levels[5], 1);

  // "Done": the frame ends where the controller says; with no new request the
  // finished frame is repeated, marked final, and refines on towards level 7
  // in its repeats (a still view converges to the direct render).
  gst_harness_push_upstream_event(h, volray_plan_event_new(m2->request_id, 2, TRUE, nullptr, 0, 0));
  GstBuffer *rep = gst_harness_pull(h);
  GstVolrayMeta *mr = gst_buffer_get_volray_meta(rep);
  fail_unless(mr->final);
  fail_unless_equals_uint64(mr->request_id, m2->request_id);
  for (guint b = 0; b < mr->blocks_x * mr->blocks_y; ++b) fail_unless(mr->levels[b] >= m2->levels[b]);
  fail_unless(mr->levels[1] > m2->levels[1]);  // a block the plan left coarse

  // A new request starts again at iteration 0.
  g_object_set(h->element, "azimuth", 90.0, nullptr);
  GstBuffer *n0 = pull_newer(h, m2->request_id);
  GstVolrayMeta *mn = gst_buffer_get_volray_meta(n0);
  fail_unless_equals_int(mn->iteration, 0);

  // The newest request wins: changes made while a frame is refined coalesce
  // into one new request, started when the frame is done.
  g_object_set(h->element, "azimuth", 100.0, nullptr);
  g_object_set(h->element, "elevation", 45.0, nullptr);
  g_object_set(h->element, "azimuth", 120.0, nullptr);
  gst_harness_push_upstream_event(h, volray_plan_event_new(mn->request_id, 0, TRUE, nullptr, 0, 0));
  GstBuffer *n1 = gst_harness_pull(h);
  fail_unless_equals_uint64(request_of(n1), mn->request_id + 1);
  fail_unless_equals_int(gst_buffer_get_volray_meta(n1)->iteration, 0);
  gst_buffer_unref(n1);

  // No plan within plan-timeout: the source finishes the frame on its own.
  g_object_set(h->element, "plan-timeout", 20u, nullptr);
  GstBuffer *own = gst_harness_pull(h);
  GstVolrayMeta *mo = gst_buffer_get_volray_meta(own);
  fail_unless(mo->final);
  for (int i = 0; i < 12; ++i) fail_unless_equals_int(mo->levels[i], 7);

  for (GstBuffer *x : {it0, it1, it2, rep, n0, own}) gst_buffer_unref(x);
  gst_harness_teardown(h);
}
GST_END_TEST;

// Errors: a pipeline that cannot start posts an element error naming the cause.
static void expect_error(const std::string &props, const char *needle) {
  std::string desc = "volraysrc " + props + " ! fakesink";
  GstMessage *msg = run_pipeline(desc.c_str(), GST_STATE_PLAYING, 20 * GST_SECOND);
  fail_unless(msg != nullptr, "no message for %s", props.c_str());
  fail_unless(GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR, "no error for %s", props.c_str());
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(msg, &err, &dbg);
  std::string text = std::string(err->message) + " " + (dbg ? dbg : "");
  fail_unless(text.find(needle) != std::string::npos, "error for %s: '%s' lacks '%s'", props.c_str(), text.c_str(),
              needle);
  g_error_free(err);
  g_free(dbg);
  gst_message_unref(msg);
}

static std::string write_temp(const char *name, const std::string &content) {
  std::string path = std::string(g_get_tmp_dir()) + "/volraysrc-test-" + std::to_string(getpid()) + "-" + name;
  FILE *f = fopen(path.c_str(), "wb");
  fwrite(content.data(), 1, content.size(), f);
  fclose(f);
  return path;
}

GST_START_TEST(test_bad_input_errors) {
  expect_error("location=/nonexistent/head.nii", "/nonexistent/head.nii");
  expect_error("dataset-size=8 transfer-function=/nonexistent.tf", "nonexistent.tf");
  // Truncated raw: 4x4x4 u16 needs 128 bytes.
  std::string raw = write_temp("short.raw", std::string(100, '\0'));
  expect_error("location=" + raw + " raw-width=4 raw-height=4 raw-depth=4 raw-type=u16", "short.raw");
  // Raw without dimensions.
  expect_error("location=" + raw, "short.raw");
  // NRRD with an unknown type.
  std::string nrrd = write_temp(
      "bad.nrrd", "NRRD0004\ntype: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + std::string(8, '\0'));
  expect_error("location=" + nrrd, "complex");
  expect_error("dataset-size=8 camera-path=/nonexistent.path", "nonexistent.path");
  unlink(raw.c_str());
  unlink(nrrd.c_str());
}
GST_END_TEST;

// One finished frame (32x24) of a 4x4x4 f32 raw volume with the given voxels.
static std::vector<guint8> render_raw_f32(const std::vector<float> &voxels, const char *tag, const std::string &extra) {
  std::string data(reinterpret_cast<const char *>(voxels.data()), voxels.size() * sizeof(float));
  std::string raw = write_temp(tag, data);
  GstHarness *h =
      new_harness("frame-time=0 location=" + raw + " raw-width=4 raw-height=4 raw-depth=4 raw-type=f32 " + extra);
  gst_harness_set_sink_caps_str(h, kSmallCaps);
  gst_harness_play(h);
  GstBuffer *b = gst_harness_pull(h);
  fail_unless(b != nullptr);
  auto px = pixels(b);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
  unlink(raw.c_str());
  return px;
}

GST_START_TEST(test_nan_voxels_render) {
  // docs/user/volumes.md: NaN / +-Inf voxels are replaced by the lowest finite value
  // (min_value), so they render as the emptiest material: with every preset
  // transfer function transparent, i.e. the background.
  const std::string window = "window-min=0 window-max=63 background=0x336699";
  // (a) Only NaN and the minimum: the whole frame is the background colour.
  std::vector<float> empty(64, 0.0f);
  for (int i = 0; i < 64; ++i)
    if (i % 3 != 1) empty[i] = (i % 3 == 0) ? NAN : (i % 2 ? INFINITY : -INFINITY);
  for (const char *tf : {"grayscale", "bone", "fire", "cool-warm", "supernova", "iso", "interface", "ct-soft"}) {
    const auto px = render_raw_f32(empty, "nan-empty.raw", window + " transfer-function=" + tf);
    for (size_t i = 0; i < px.size(); i += 4)
      fail_unless(px[i] == 0x33 && px[i + 1] == 0x66 && px[i + 2] == 0x99,
                  "%s: pixel %zu is %02x%02x%02x, not the background 336699", tf, i / 4, px[i], px[i + 1], px[i + 2]);
  }
  // (b) NaN among finite values renders exactly as the minimum finite value
  // there (the window fixed, so the automatic window cannot differ), and not
  // as the maximum (the comparison can tell the ends apart).
  std::vector<float> with_nan(64), with_min(64), with_max(64);
  for (int i = 0; i < 64; ++i) {
    const bool bad = i % 7 == 0;  // voxel 0 too: the minimum finite value is 1
    with_nan[i] = bad ? NAN : static_cast<float>(i);
    with_min[i] = bad ? 1.0f : static_cast<float>(i);
    with_max[i] = bad ? 63.0f : static_cast<float>(i);
  }
  const auto a = render_raw_f32(with_nan, "nan.raw", window);
  const auto b = render_raw_f32(with_min, "min.raw", window);
  const auto c = render_raw_f32(with_max, "max.raw", window);
  fail_unless(a == b, "NaN voxels do not render as the minimum value");
  fail_unless(a != c);
  int lit = 0;  // and the volume is visible at all
  for (size_t i = 0; i < a.size(); i += 4) lit += a[i] != 0x33 || a[i + 1] != 0x66 || a[i + 2] != 0x99;
  fail_unless(lit > 32 * 24 / 10, "only %d pixels show the volume", lit);
}
GST_END_TEST;

GST_START_TEST(test_time_series) {
  // Two time steps; switching `timestep` in PLAYING renders the other at once.
  std::string base = std::string(g_get_tmp_dir()) + "/volraysrc-series-" + std::to_string(getpid()) + "-";
  for (int t = 0; t < 2; ++t) {
    std::string data(8 * 8 * 8, '\0');
    for (int i = 0; i < 512; ++i) data[i] = static_cast<char>(t == 0 ? (i % 8) * 30 : ((i / 64) % 8) * 30);
    FILE *f = fopen((base + std::to_string(t) + ".raw").c_str(), "wb");
    fwrite(data.data(), 1, data.size(), f);
    fclose(f);
  }
  std::string props =
      "location=" + base + "%d.raw raw-width=8 raw-height=8 raw-depth=8 frame-time=0 window-min=0 window-max=255";
  GstHarness *h = small_harness(props.c_str());
  GstBuffer *a = gst_harness_pull(h);
  g_object_set(h->element, "timestep", 1, nullptr);
  GstBuffer *b = pull_newer(h, request_of(a));
  fail_unless(pixels(a) != pixels(b));
  g_object_set(h->element, "timestep", 7, nullptr);  // clamped to the last step
  GstBuffer *c = pull_newer(h, request_of(b));
  fail_unless(pixels(c) == pixels(b));
  for (GstBuffer *x : {a, b, c}) gst_buffer_unref(x);
  gst_harness_teardown(h);
  for (int t = 0; t < 2; ++t) unlink((base + std::to_string(t) + ".raw").c_str());
}
GST_END_TEST;

GST_START_TEST(test_camera_path) {
  std::string path = write_temp("orbit.path", "# t az el dist\n0 0 20 2.2\n1 90 20 2.2\n");
  std::string props = "dataset-size=12 frame-time=0 camera-path=" + path;
  GstHarness *h = small_harness(props.c_str());
  GstBuffer *a = gst_harness_pull(h);
  GstBuffer *b = pull_newer(h, request_of(a));  // later on the path: another view
  fail_unless(pixels(a) != pixels(b));
  gst_buffer_unref(a);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
  unlink(path.c_str());
}
GST_END_TEST;

static Suite *volraysrc_suite(void) {
  Suite *s = suite_create("volraysrc");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_negotiation_and_meta);
  tcase_add_test(tc, test_default_caps);
  tcase_add_test(tc, test_deterministic);
  tcase_add_test(tc, test_eos);
  tcase_add_test(tc, test_num_buffers_counts_frames);
  tcase_add_test(tc, test_state_changes);
  tcase_add_test(tc, test_live);
  tcase_add_test(tc, test_live_request_ends_repeat_wait);
  tcase_add_test(tc, test_navigation_changes_frame);
  tcase_add_test(tc, test_property_changes_frame);
  tcase_add_test(tc, test_steering_protocol);
  tcase_add_test(tc, test_bad_input_errors);
  tcase_add_test(tc, test_nan_voxels_render);
  tcase_add_test(tc, test_time_series);
  tcase_add_test(tc, test_camera_path);
  return s;
}

GST_CHECK_MAIN(volraysrc);
