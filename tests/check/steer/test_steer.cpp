// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc as the paper's controller: the steering loop with volraysrc, alpha
// against bandwidth, TWCC feedback, degenerate frames and links, model errors.
// Assertions are on structure and trends, never on how fast this machine is.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "gst/gstvolraymeta.h"
#include "gst/steering.h"
#include "tests/check/steer/steer_util.h"

using namespace steer_test;

static GstPadProbeReturn count_plans(GstPad *, GstPadProbeInfo *info, gpointer data) {
  GstEvent *ev = GST_PAD_PROBE_INFO_EVENT(info);
  if (ev && volray_plan_event_is(ev)) g_atomic_int_inc(static_cast<gint *>(data));
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn count_buffers(GstPad *, GstPadProbeInfo *, gpointer data) {
  g_atomic_int_inc(static_cast<gint *>(data));
  return GST_PAD_PROBE_OK;
}

struct LoopRun {
  std::vector<FrameMsg> msgs;
  int plans = 0, outputs = 0;
  int qos = 0;                  // QoS messages of balanceenc (a drop posts one)
  int empty = 0, discont = -1;  // empty output buffers; DISCONT flag of the first
};

static GstBusSyncReply count_qos(GstBus *, GstMessage *m, gpointer data) {
  if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_QOS && GST_IS_VIDEO_ENCODER(GST_MESSAGE_SRC(m)))
    g_atomic_int_inc(&static_cast<LoopRun *>(data)->qos);
  return GST_BUS_PASS;
}

static GstPadProbeReturn check_output(GstPad *, GstPadProbeInfo *info, gpointer data) {
  LoopRun *r = static_cast<LoopRun *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  if (gst_buffer_get_size(b) == 0) ++r->empty;
  if (r->discont < 0) r->discont = GST_BUFFER_IS_DISCONT(b) ? 1 : 0;
  return GST_PAD_PROBE_OK;
}

// volraysrc ! balanceenc ! fakesink, non-live, a camera path: a new request per
// frame, until `frames` frames were sent.  A target latency of 2 s leaves time
// for several iterations however slow the machine (valgrind included).
static LoopRun run_steering_loop(const std::string &enc_props, size_t frames = 5) {
  const std::string path = camera_path_file();
  const std::string desc = "volraysrc name=src dataset-size=16 camera-path=" + path +
                           " ! video/x-raw,width=64,height=48,framerate=10/1 ! balanceenc name=enc latency=2000 " +
                           enc_props + " ! fakesink name=sink sync=false";
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  LoopRun r;
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src"), *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  GstPad *sp = gst_element_get_static_pad(src, "src"), *kp = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(sp, GST_PAD_PROBE_TYPE_EVENT_UPSTREAM, count_plans, &r.plans, nullptr);
  gst_pad_add_probe(kp, GST_PAD_PROBE_TYPE_BUFFER, count_buffers, &r.outputs, nullptr);
  gst_pad_add_probe(kp, GST_PAD_PROBE_TYPE_BUFFER, check_output, &r, nullptr);
  GstBus *bus = gst_element_get_bus(p);
  gst_bus_set_sync_handler(bus, count_qos, &r, nullptr);
  std::string error;
  r.msgs = run_to_eos(p, 90, &error, frames);
  fail_unless(error.empty(), "%s", error.c_str());
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(sp);
  gst_object_unref(kp);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(p);
  unlink(path.c_str());
  return r;
}

GST_START_TEST(test_steering_loop) {
  LoopRun r = run_steering_loop("");
  fail_unless(r.msgs.size() >= 5, "only %zu frames", r.msgs.size());
  fail_unless_equals_int(r.outputs, static_cast<int>(r.msgs.size()));  // one message per sent frame
  std::set<guint64> requests;
  guint iteration_plans = 0;
  for (const FrameMsg &f : r.msgs) {
    fail_unless(f.finite(), "non-finite fields in frame %" G_GUINT64_FORMAT, f.request);
    fail_unless(f.steered);
    if (f.repeat) continue;
    fail_unless(requests.insert(f.request).second, "request %" G_GUINT64_FORMAT " sent twice", f.request);
    fail_unless(f.iterations >= 2, "request %" G_GUINT64_FORMAT ": %u iterations", f.request, f.iterations);
    fail_unless(f.bytes > 0 && f.render > 0);
    iteration_plans += f.iterations - 1;
  }
  fail_unless(requests.size() >= 4);
  // Every iteration but a source-final last one was answered with a plan.
  fail_unless(static_cast<guint>(r.plans) >= iteration_plans, "%d plans for %u iterations", r.plans, iteration_plans);
  // The iterations in between are absorbed, not dropped frames: no QoS drop
  // message for any of them, nothing empty downstream, and the stream still
  // starts discontinuous although its first finished frame was an iteration.
  fail_unless_equals_int(r.qos, 0);
  fail_unless_equals_int(r.empty, 0);
  fail_unless_equals_int(r.discont, 1);
}
GST_END_TEST;

// The fixed-quality baseline still steers sampling but keeps its alpha; the
// variants of sampling and interrupt control all run the loop.
GST_START_TEST(test_fixed_quality_and_variants) {
  LoopRun q = run_steering_loop("quality=90");
  fail_unless(!q.msgs.empty());
  for (const FrameMsg &f : q.msgs) {
    fail_unless(std::fabs(f.alpha - 0.2) < 1e-6, "alpha %f at quality 90", f.alpha);
    if (!f.repeat) fail_unless(f.iterations >= 2);
  }
  const char *variants[] = {"sampling=level-error interrupt=bias-0.5", "sampling=error-gradient interrupt=bias-2",
                            "sampling=level-only interrupt=half-time"};
  for (const char *v : variants) {
    LoopRun r = run_steering_loop(v, 2);
    fail_unless(!r.msgs.empty(), "%s: no frame", v);
    fail_unless_equals_int(r.outputs, static_cast<int>(r.msgs.size()));
    for (const FrameMsg &f : r.msgs) fail_unless(f.finite(), "%s: non-finite fields", v);
  }
}
GST_END_TEST;

// A harness around balanceenc alone (frames without a meta), its messages on `bus`.
static GstHarness *encoder_harness(const char *props, GstBus **bus) {
  GstHarness *h = gst_harness_new("balanceenc");
  gchar **kv = g_strsplit(props, " ", -1);
  for (gchar **p = kv; *p; ++p) {
    gchar *eq = strchr(*p, '=');
    if (!eq) continue;
    *eq = '\0';
    gst_util_set_object_arg(G_OBJECT(h->element), *p, eq + 1);
  }
  g_strfreev(kv);
  *bus = gst_bus_new();
  gst_element_set_bus(h->element, *bus);
  gst_harness_set_src_caps_str(h, kRawCaps);
  return h;
}

static FrameMsg push_frame(GstHarness *h, GstBus *bus, const std::vector<uint8_t> &px, int index) {
  fail_unless_equals_int(gst_harness_push(h, buffer_of(px, index)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  fail_unless(out != nullptr);
  const guint64 size = gst_buffer_get_size(out);
  gst_buffer_unref(out);
  std::vector<FrameMsg> m = drain(bus);
  fail_unless_equals_int(m.size(), 1);
  fail_unless_equals_uint64(m[0].bytes, size);
  fail_unless(m[0].finite());
  return m[0];
}

static void teardown(GstHarness *h, GstBus *bus) {
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}

GST_START_TEST(test_alpha_falls_as_bandwidth_rises) {
  const double bandwidths[] = {2e3, 2e4, 2e5, 2e6};
  std::vector<double> alphas;
  std::vector<guint64> sizes;
  for (double bw : bandwidths) {
    GstBus *bus;
    gchar *props = g_strdup_printf("bandwidth=%g", bw);
    GstHarness *h = encoder_harness(props, &bus);
    g_free(props);
    FrameMsg last;
    for (int i = 0; i < 4; ++i) last = push_frame(h, bus, textured(i), i);
    fail_unless(!last.steered && last.iterations == 1);
    alphas.push_back(last.alpha);
    sizes.push_back(last.bytes);
    teardown(h, bus);
  }
  for (size_t i = 1; i < alphas.size(); ++i) {
    fail_unless(alphas[i] <= alphas[i - 1] + 1e-9, "alpha %f at %g B/s above %f at %g B/s", alphas[i], bandwidths[i],
                alphas[i - 1], bandwidths[i - 1]);
    fail_unless(sizes[i] >= sizes[i - 1]);
  }
  fail_unless(alphas.front() > 4 * alphas.back(), "alpha %f .. %f", alphas.front(), alphas.back());

  // A longer target latency leaves more bytes: alpha does not rise.
  double prev = 11.0;
  for (const char *latency : {"latency=20", "latency=100", "latency=600"}) {
    GstBus *bus;
    gchar *props = g_strdup_printf("bandwidth=2e4 %s", latency);
    GstHarness *h = encoder_harness(props, &bus);
    g_free(props);
    FrameMsg last;
    for (int i = 0; i < 4; ++i) last = push_frame(h, bus, textured(i), i);
    fail_unless(last.alpha <= prev + 1e-9, "%s: alpha %f above %f", latency, last.alpha, prev);
    prev = last.alpha;
    teardown(h, bus);
  }
}
GST_END_TEST;

// A synthetic TWCC report: `n` packets of `size` bytes, sent 100 us apart,
// received at `rate` bytes/s, starting at send time t0 (ns).
static GstEvent *twcc_event(double rate, guint64 t0, int n = 12, guint size = 1200) {
  G_GNUC_BEGIN_IGNORE_DEPRECATIONS
  GValueArray *arr = g_value_array_new(n);
  for (int i = 0; i < n; ++i) {
    GValue v = G_VALUE_INIT;
    g_value_init(&v, GST_TYPE_STRUCTURE);
    GstStructure *p =
        gst_structure_new("RTPTWCCPacket", "seqnum", G_TYPE_UINT, static_cast<guint>(i), "local-ts", G_TYPE_UINT64,
                          static_cast<guint64>(t0 + i * 100 * GST_USECOND), "remote-ts", G_TYPE_UINT64,
                          static_cast<guint64>(5 * GST_SECOND + t0 + i * size / rate * 1e9), "payload-type",
                          G_TYPE_UCHAR, 96, "size", G_TYPE_UINT, size, "lost", G_TYPE_BOOLEAN, FALSE, nullptr);
    gst_value_set_structure(&v, p);
    gst_structure_free(p);
    g_value_array_append(arr, &v);
    g_value_unset(&v);
  }
  GstStructure *s = gst_structure_new_empty("RTPTWCCPackets");
  GValue av = G_VALUE_INIT;
  g_value_init(&av, g_value_array_get_type());
  g_value_take_boxed(&av, arr);
  gst_structure_take_value(s, "packets", &av);
  G_GNUC_END_IGNORE_DEPRECATIONS
  return gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);
}

GST_START_TEST(test_twcc_bandwidth_drop) {
  GstBus *bus;
  GstHarness *h = encoder_harness("bandwidth=1e6", &bus);
  std::vector<FrameMsg> frames;
  guint64 t = 0;
  for (int i = 0; i < 12; ++i) {
    const double rate = i < 6 ? 4e6 : 3e4;  // the link drops after frame 5
    fail_unless(gst_harness_push_upstream_event(h, twcc_event(rate, t)));
    t += 100 * GST_MSECOND;
    frames.push_back(push_frame(h, bus, textured(i), i));
  }
  for (int i = 0; i < 12; ++i)
    fail_unless(frames[i].source == "twcc", "frame %d: source %s", i, frames[i].source.c_str());
  // Before the drop the estimate follows the feedback up to ~4 MB/s.
  fail_unless(frames[5].bandwidth > 2e6, "%f", frames[5].bandwidth);
  // The drop is followed within a few frames: bandwidth and alpha.
  int followed = -1;
  for (int i = 6; i < 12 && followed < 0; ++i)
    if (frames[i].bandwidth < 1e5 && frames[i].alpha > 2 * frames[5].alpha) followed = i;
  fail_unless(followed >= 6 && followed <= 8, "drop followed at frame %d (alpha %f -> %f)", followed, frames[5].alpha,
              frames[11].alpha);
  fail_unless(frames[11].bytes < frames[5].bytes);
  teardown(h, bus);
}
GST_END_TEST;

// QoS: a sink reports each frame 50 ms after it left balanceenc (running
// time + diff): the estimate becomes bytes / (50 ms - 5 ms latency), from "qos".
GST_START_TEST(test_qos_lateness_feeds_estimate) {
  GstBus *bus;
  GstHarness *h = encoder_harness("bandwidth=1e9", &bus);
  std::vector<FrameMsg> frames;
  for (int i = 0; i < 8; ++i) {
    gst_harness_set_time(h, i * kDur);  // pushed at its own running time
    frames.push_back(push_frame(h, bus, textured(i), i));
    fail_unless(
        gst_harness_push_upstream_event(h, gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 1.0, 50 * GST_MSECOND, i * kDur)));
  }
  const FrameMsg &last = frames.back();
  fail_unless(last.source == "qos", "source %s", last.source.c_str());
  double lo = 1e30, hi = 0;
  for (size_t i = 2; i + 1 < frames.size(); ++i) {
    lo = std::min(lo, frames[i].bytes / 0.045);
    hi = std::max(hi, frames[i].bytes / 0.045);
  }
  fail_unless(last.bandwidth >= 0.5 * lo && last.bandwidth <= 2 * hi, "estimate %.3g for %.3g .. %.3g", last.bandwidth,
              lo, hi);
  fail_unless(frames[0].bandwidth > 1e8);  // before any QoS: the start value
  teardown(h, bus);
}
GST_END_TEST;

// Drives balanceenc as volraysrc would: answers its plans by raising the
// planned blocks one level, until the encoder sends the frame.
static FrameMsg steer_until_sent(GstHarness *h, GstBus *bus, const std::vector<uint8_t> &px, guint64 request, int index,
                                 int *iterations) {
  const guint bx = (kW + 7) / 8, by = (kH + 7) / 8;
  std::vector<guint8> levels(bx * by, 0);
  for (guint it = 0; it < 64; ++it) {
    GstBuffer *b = buffer_of(px, index);
    GstVolrayMeta *meta = gst_buffer_add_volray_meta(b, bx, by);
    meta->request_id = request;
    meta->iteration = it;
    bool complete = true;
    for (guint8 l : levels) complete = complete && l >= 7;
    meta->final = complete;
    std::copy(levels.begin(), levels.end(), meta->levels);
    meta->rays = 1000;  // a scripted throughput: 1000 pass rays per ms
    meta->render_time = GST_MSECOND;
    meta->total_rays = 1000 * (it + 1);
    meta->total_render_time = (it + 1) * GST_MSECOND;
    fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_OK);
    if (GstBuffer *out = gst_harness_try_pull(h)) {
      gst_buffer_unref(out);
      std::vector<FrameMsg> m = drain(bus);
      fail_unless_equals_int(m.size(), 1);
      *iterations = static_cast<int>(it + 1);
      return m[0];
    }
    fail_unless(!complete, "a final iteration was not sent");  // (the buffer is gone by now)
    // The plan for this iteration.
    GstEvent *plan = nullptr;
    while (GstEvent *ev = gst_harness_try_pull_upstream_event(h)) {
      if (volray_plan_event_is(ev)) {
        if (plan) gst_event_unref(plan);
        plan = ev;
      } else {
        gst_event_unref(ev);
      }
    }
    fail_unless(plan != nullptr, "no plan after iteration %u", it);
    const GstStructure *s = gst_event_get_structure(plan);
    guint64 rid = 0;
    guint pit = 0;
    gboolean done = TRUE;
    fail_unless(gst_structure_get_uint64(s, "request-id", &rid) && rid == request);
    fail_unless(gst_structure_get_uint(s, "iteration", &pit) && pit == it);
    fail_unless(gst_structure_get_boolean(s, "done", &done) && !done);
    GBytes *blocks = nullptr;
    gst_structure_get(s, "blocks", G_TYPE_BYTES, &blocks, nullptr);
    fail_unless(blocks != nullptr);
    gsize size = 0;
    const guint8 *d = static_cast<const guint8 *>(g_bytes_get_data(blocks, &size));
    fail_unless(size >= 4, "empty plan while blocks can advance");
    for (gsize i = 0; i + 4 <= size; i += 4) {
      const guint32 blk = GST_READ_UINT32_LE(d + i);
      fail_unless(blk < levels.size());
      levels[blk] = std::min<guint8>(7, levels[blk] + 1);
    }
    g_bytes_unref(blocks);
    gst_event_unref(plan);
  }
  fail("no frame after 64 iterations");
  return {};
}

static GstHarness *steered_harness(const char *props, GstBus **bus) {
  GstHarness *h = encoder_harness(props, bus);
  GstQuery *q = volray_steering_query_new();
  fail_unless(gst_pad_peer_query(h->srcpad, q));
  fail_unless(volray_steering_query_parse(q));
  gst_query_unref(q);
  return h;
}

GST_START_TEST(test_steered_harness_loop) {
  GstBus *bus;
  GstHarness *h = steered_harness("", &bus);
  int iterations = 0;
  for (int i = 0; i < 3; ++i) {
    FrameMsg f = steer_until_sent(h, bus, textured(i), i + 1, i, &iterations);
    fail_unless(f.steered && f.finite());
    fail_unless_equals_uint64(f.request, static_cast<guint64>(i + 1));
    fail_unless_equals_int(f.iterations, iterations);
    fail_unless(iterations >= 2);
  }
  teardown(h, bus);
}
GST_END_TEST;

GST_START_TEST(test_degenerate_frames_and_links) {
  std::vector<uint8_t> transparent(kW * kH * 4, 0), constant(kW * kH * 4, 128), opaque(kW * kH * 4, 255);
  for (size_t i = 3; i < constant.size(); i += 4) constant[i] = 255;
  std::vector<uint8_t> bright = transparent;
  bright[(static_cast<size_t>(kH / 2) * kW + kW / 2) * 4 + 0] = 255;
  bright[(static_cast<size_t>(kH / 2) * kW + kW / 2) * 4 + 3] = 255;
  const std::vector<uint8_t> *images[] = {&transparent, &constant, &opaque, &bright};
  const char *links[] = {"bandwidth=0", "bandwidth=1e13", "bandwidth=2e6 quality=5", "bandwidth=1 latency=1"};
  for (const char *link : links) {
    GstBus *bus;
    GstHarness *h = steered_harness(link, &bus);
    int n = 0;
    guint64 request = 1;
    for (const auto *img : images) {
      int iterations = 0;
      FrameMsg f = steer_until_sent(h, bus, *img, request, n, &iterations);
      fail_unless(f.finite(), "%s image %d: non-finite fields", link, n);
      ++request;
      ++n;
    }
    // Also without a meta.
    for (const auto *img : images) push_frame(h, bus, *img, n++);
    teardown(h, bus);
  }
}
GST_END_TEST;

static std::string model_error(const std::string &model_path) {
  const std::string desc =
      "videotestsrc num-buffers=2 ! video/x-raw,format=RGBA,width=64,height=48 ! balanceenc model=\"" + model_path +
      "\" ! fakesink";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  fail_unless(p != nullptr);
  std::string error;
  run_to_eos(p, 30, &error);
  gst_object_unref(p);
  return error;
}

static std::string write_temp(const std::vector<uint8_t> &bytes) {
  gchar *path = g_build_filename(g_get_tmp_dir(), "steer-model-XXXXXX", nullptr);
  const int fd = g_mkstemp(path);
  fail_unless(fd >= 0);
  fail_unless(write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size()));
  close(fd);
  std::string s = path;
  g_free(path);
  return s;
}

GST_START_TEST(test_model_errors) {
  const char *shipped = g_getenv("BALANCE_MODEL_FILE");
  fail_unless(shipped != nullptr);
  gchar *data = nullptr;
  gsize len = 0;
  fail_unless(g_file_get_contents(shipped, &data, &len, nullptr));
  const std::vector<uint8_t> good(data, data + len);
  g_free(data);
  fail_unless(model_error(shipped).empty());  // the shipped model loads

  std::vector<uint8_t> magic = good;
  magic[0] = 'X';
  std::vector<uint8_t> truncated(good.begin(), good.begin() + good.size() / 2);
  std::vector<uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x40;  // the checksum no longer matches
  std::vector<uint8_t> version = good;
  version[8] = 99;
  struct Case {
    std::vector<uint8_t> bytes;
    const char *reason;
  } cases[] = {{magic, "magic"}, {truncated, "truncated"}, {flipped, "checksum"}, {version, "version"}};
  for (const Case &c : cases) {
    const std::string path = write_temp(c.bytes);
    const std::string e = model_error(path);
    fail_unless(e.find("error model") != std::string::npos, "no clear error for %s: '%s'", c.reason, e.c_str());
    fail_unless(e.find(path) != std::string::npos, "error does not name the file: '%s'", e.c_str());
    gchar *lower = g_ascii_strdown(e.c_str(), -1);
    fail_unless(strstr(lower, c.reason) != nullptr, "error for %s does not say so: '%s'", c.reason, e.c_str());
    g_free(lower);
    unlink(path.c_str());
  }
  const std::string e = model_error("/nonexistent/model.bin");
  fail_unless(e.find("/nonexistent/model.bin") != std::string::npos, "'%s'", e.c_str());
}
GST_END_TEST;

static Suite *steer_suite(void) {
  Suite *s = suite_create("steer");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_steering_loop);
  tcase_add_test(tc, test_fixed_quality_and_variants);
  tcase_add_test(tc, test_alpha_falls_as_bandwidth_rises);
  tcase_add_test(tc, test_twcc_bandwidth_drop);
  tcase_add_test(tc, test_qos_lateness_feeds_estimate);
  tcase_add_test(tc, test_steered_harness_loop);
  tcase_add_test(tc, test_degenerate_frames_and_links);
  tcase_add_test(tc, test_model_errors);
  return s;
}

GST_CHECK_MAIN(steer);
