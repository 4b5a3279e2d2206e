// SPDX-License-Identifier: LGPL-2.1-or-later
// rtsp-trace: where a request's frame spends its time between volraynav and
// the client's frame (docs/results/evaluation.md, "Many viewers", the latency split).  One
// volray-server (VolrayServer) and one client in this process, so that every
// stage is timed on one clock (g_get_monotonic_time) by pad probes:
//
//   request sent (volraynav)  -> arrival at volraysrc (GstVolrayMeta request_time)
//   -> first / final iteration out of volraysrc -> balanceenc out -> payloader out
//   -> the network sink's sink pad (before any clock wait) -> the client's udpsrc
//   (the packet really sent) -> rtspsrc out (jitterbuffer) -> depayloader out
//   -> decoder out -> volraynav (the answer)
//
// The camera turns every --interval ms as in rtsp-bench.  Prints the server
// pipeline's latency, the network sinks' sync, and per stage the median of the
// answered frames' times (ms after the request was sent), over --seconds.
//
//   rtsp-trace [--width 384 --height 224] [--latency 200] [--seconds 10]
//
// A bench, not a test: run it alone (flock /tmp/bench.lock rtsp-trace ...).
#include <gst/gst.h>
#include <gst/rtp/gstrtpbuffer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "control/frame_request.h"
#include "control/quantile.h"
#include "gst/gstvolraymeta.h"
#include "tools/common/cli.h"
#include "tools/common/plugin_find.h"
#include "tools/volray-server/volray_server.h"

namespace {

enum Stage {
  kSent,
  kArrived,
  kFirstIteration,
  kFinalIteration,
  kEncoded,
  kPayloaded,
  kAtNetSink,
  kReceived,
  kJitterOut,
  kDepayOut,
  kDecodedOut,
  kAnswered,
  kStages
};
const char *kStageNames[kStages] = {"request sent (volraynav)",
                                    "request at volraysrc",
                                    "first iteration out of volraysrc",
                                    "final iteration out of volraysrc",
                                    "balanceenc out",
                                    "payloader out (last packet)",
                                    "network sink's sink pad (last packet)",
                                    "client udpsrc (last packet)",
                                    "rtspsrc out (last packet)",
                                    "depayloader out",
                                    "decoder out",
                                    "volraynav (answer)"};

struct Frame {
  double t[kStages];
  int iterations = 0;
  double render_ms = 0, plan_wait_ms = 0, first_start = NAN;  // the source's iterations
  Frame() { std::fill(t, t + kStages, NAN); }
};

std::mutex lock;
std::map<guint32, Frame> frames;         // by echo
std::map<GstClockTime, guint32> by_pts;  // server PTS -> echo
std::map<guint32, guint32> by_rtp;       // RTP timestamp -> echo
thread_local guint32 current_rtp = 0;    // the client's streaming thread: the frame in flight

double now_ms() { return g_get_monotonic_time() / 1000.0; }

// first_only: the stage's first time; otherwise its last (a frame's packets),
// up to the answer: a still view's later frames answer the same request (the
// refinement and its lossless frames carry its tag), and their packets are not
// the answering frame's.
void set(guint32 echo, Stage s, double t, bool first_only) {
  if (echo == 0) return;
  Frame &f = frames[echo];
  if (first_only && !std::isnan(f.t[s])) return;
  if (!first_only && !std::isnan(f.t[kAnswered])) return;
  f.t[s] = t;
}

bool rtp_timestamp(GstBuffer *buf, guint32 &ts) {
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  if (!gst_rtp_buffer_map(buf, GST_MAP_READ, &rtp)) return false;
  ts = gst_rtp_buffer_get_timestamp(&rtp);
  gst_rtp_buffer_unmap(&rtp);
  return true;
}

// Calls `f` for the buffer or each buffer of a list.
template <typename F>
void each_buffer(GstPadProbeInfo *info, F f) {
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) f(GST_PAD_PROBE_INFO_BUFFER(info));
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER_LIST) {
    GstBufferList *l = GST_PAD_PROBE_INFO_BUFFER_LIST(info);
    for (guint i = 0; i < gst_buffer_list_length(l); ++i) f(gst_buffer_list_get(l, i));
  }
}

void probe(GstElement *e, const char *pad, GstPadProbeCallback cb) {
  GstPad *p = gst_element_get_static_pad(e, pad);
  gst_pad_add_probe(p, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST), cb,
                    nullptr, nullptr);
  gst_object_unref(p);
}

GstPadProbeReturn on_src(GstPad *, GstPadProbeInfo *info, gpointer) {
  const double t = now_ms();
  GstBuffer *b =
      (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) ? GST_PAD_PROBE_INFO_BUFFER(info) : nullptr;
  GstVolrayMeta *m = b ? gst_buffer_get_volray_meta(b) : nullptr;
  if (!m || m->client_request == 0) return GST_PAD_PROBE_OK;
  const guint32 echo = balance::request_echo(m->client_request);
  std::lock_guard<std::mutex> g(lock);
  by_pts[GST_BUFFER_PTS(b)] = echo;
  set(echo, kArrived, m->request_time / 1e6, true);
  set(echo, kFirstIteration, t, true);
  Frame &f = frames[echo];
  if (by_pts.size() > 1 && f.iterations > 0 && m->iteration == 0) return GST_PAD_PROBE_OK;  // a repeat
  if (f.iterations == 0) f.first_start = m->pushed_at / 1e6 - (m->render_time + m->resolve_time + m->output_time) / 1e6;
  f.iterations++;
  f.render_ms += m->render_time / 1e6;
  f.plan_wait_ms += m->plan_wait_time / 1e6;
  if (m->final) set(echo, kFinalIteration, t, true);
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_enc(GstPad *, GstPadProbeInfo *info, gpointer) {
  const double t = now_ms();
  std::lock_guard<std::mutex> g(lock);
  each_buffer(info, [&](GstBuffer *b) {
    auto it = by_pts.find(GST_BUFFER_PTS(b));
    if (it != by_pts.end()) set(it->second, kEncoded, t, true);
  });
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_pay(GstPad *, GstPadProbeInfo *info, gpointer) {
  const double t = now_ms();
  std::lock_guard<std::mutex> g(lock);
  each_buffer(info, [&](GstBuffer *b) {
    auto it = by_pts.find(GST_BUFFER_PTS(b));
    guint32 ts;
    if (it == by_pts.end() || !rtp_timestamp(b, ts)) return;
    by_rtp[ts] = it->second;
    set(it->second, kPayloaded, t, false);
  });
  return GST_PAD_PROBE_OK;
}

// Stages keyed by the RTP timestamp of the packet.
GstPadProbeReturn on_rtp(GstPad *, GstPadProbeInfo *info, gpointer stage) {
  const double t = now_ms();
  std::lock_guard<std::mutex> g(lock);
  each_buffer(info, [&](GstBuffer *b) {
    guint32 ts;
    if (gst_buffer_get_size(b) < 12 || !rtp_timestamp(b, ts)) return;
    const Stage s = static_cast<Stage>(GPOINTER_TO_INT(stage));
    if (s == kJitterOut) current_rtp = ts;
    auto it = by_rtp.find(ts);
    if (it != by_rtp.end()) set(it->second, s, t, false);
  });
  return GST_PAD_PROBE_OK;
}

// Stages downstream of the depayloader: in the thread that pushed the frame's last packet.
GstPadProbeReturn on_client(GstPad *, GstPadProbeInfo *, gpointer stage) {
  const double t = now_ms();
  std::lock_guard<std::mutex> g(lock);
  auto it = by_rtp.find(current_rtp);
  if (it != by_rtp.end()) set(it->second, static_cast<Stage>(GPOINTER_TO_INT(stage)), t, true);
  return GST_PAD_PROBE_OK;
}

GstBusSyncReply on_client_message(GstBus *, GstMessage *msg, gpointer) {
  const GstStructure *s = gst_message_get_structure(msg);
  if (GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT || !s || !gst_structure_has_name(s, "volraynav-latency"))
    return GST_BUS_PASS;
  const double t = now_ms();
  guint64 latency = 0;
  gst_structure_get_uint64(s, "latency", &latency);
  std::lock_guard<std::mutex> g(lock);
  auto it = by_rtp.find(current_rtp);
  if (it != by_rtp.end()) {
    set(it->second, kAnswered, t, true);
    set(it->second, kSent, t - latency / 1e6, true);
  }
  return GST_BUS_PASS;
}

// Probes on every element of `bin` (recursively) whose factory is `factory`.
void probe_all(GstElement *bin, const char *factory, const char *pad, GstPadProbeCallback cb, Stage stage,
               bool report_sync) {
  GstIterator *it = gst_bin_iterate_recurse(GST_BIN(bin));
  GValue v = G_VALUE_INIT;
  while (gst_iterator_next(it, &v) == GST_ITERATOR_OK) {
    GstElement *e = GST_ELEMENT(g_value_get_object(&v));
    GstElementFactory *f = gst_element_get_factory(e);
    if (f && std::strcmp(gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(f)), factory) == 0) {
      GstPad *p = gst_element_get_static_pad(e, pad);
      if (p) {
        gst_pad_add_probe(p, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
                          cb, GINT_TO_POINTER(stage), nullptr);
        gst_object_unref(p);
      }
      if (report_sync) {
        gboolean sync = FALSE;
        gint64 lateness = 0;
        g_object_get(e, "sync", &sync, "max-lateness", &lateness, nullptr);
        std::printf("server %s %s: sync=%d max-lateness=%lld\n", factory, GST_OBJECT_NAME(e), sync,
                    static_cast<long long>(lateness));
      }
    }
    g_value_reset(&v);
  }
  gst_iterator_free(it);
}

GstElement *top(GstElement *e) {
  GstObject *o = GST_OBJECT(gst_object_ref(e));
  while (GstObject *p = gst_object_get_parent(o)) {
    gst_object_unref(o);
    o = p;
  }
  return GST_ELEMENT(o);
}

}  // namespace

const char *kUsage =
    "usage: rtsp-trace [--width 384 --height 224] [--latency 200] [--seconds 10] [--interval 150]\n"
    "  where a request's frame spends its time between volraynav and the screen (see the head of rtsp_trace.cpp)\n";

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return std::fputs(kUsage, stdout), 0;
  gst_init(&argc, &argv);
  if (!balance::find_project_plugin("rtsp-trace")) return 1;
  int width = 384, height = 224, latency = 200, interval = 150;
  double seconds = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--width") width = std::atoi(argv[i + 1]);
    if (a == "--height") height = std::atoi(argv[i + 1]);
    if (a == "--latency") latency = std::atoi(argv[i + 1]);
    if (a == "--seconds") seconds = std::atof(argv[i + 1]);
    if (a == "--interval") interval = std::atoi(argv[i + 1]);
  }
  balance::ServerConfig c;
  c.address = "127.0.0.1";
  c.port = 0;
  c.mounts.push_back(balance::parse_mount("vol=dataset:supernova"));
  c.width = width;
  c.height = height;
  c.latency_ms = latency;
  c.source_options = "dataset-size=64";
  balance::VolrayServer server(c);
  GMainContext *ctx = g_main_context_new();
  GMainLoop *loop = g_main_loop_new(ctx, FALSE);
  server.attach(ctx);
  std::thread thread([&] { g_main_loop_run(loop); });

  const std::string url = "rtsp://127.0.0.1:" + std::to_string(server.port()) + "/vol";
  gchar *desc = g_strdup_printf(
      "rtspsrc name=rtsp location=%s latency=0 ! rtpbalancedepay name=depay ! balancedec name=dec ! volraynav "
      "name=nav protocol=rtsp ! videoconvert ! video/x-raw,format=RGB ! appsink name=sink sync=false max-buffers=2 "
      "drop=true",
      url.c_str());
  GstElement *client = gst_parse_launch(desc, nullptr);
  g_free(desc);
  GstBus *bus = gst_element_get_bus(client);
  gst_bus_set_sync_handler(bus, on_client_message, nullptr, nullptr);
  gst_object_unref(bus);
  GstElement *depay = gst_bin_get_by_name(GST_BIN(client), "depay"), *dec = gst_bin_get_by_name(GST_BIN(client), "dec"),
             *nav = gst_bin_get_by_name(GST_BIN(client), "nav"), *rtsp = gst_bin_get_by_name(GST_BIN(client), "rtsp");
  probe(depay, "sink", reinterpret_cast<GstPadProbeCallback>(+[](GstPad *p, GstPadProbeInfo *i, gpointer) {
          return on_rtp(p, i, GINT_TO_POINTER(kJitterOut));
        }));
  GstPad *dp = gst_element_get_static_pad(depay, "src");
  gst_pad_add_probe(dp, GST_PAD_PROBE_TYPE_BUFFER, on_client, GINT_TO_POINTER(kDepayOut), nullptr);
  gst_object_unref(dp);
  GstPad *cp = gst_element_get_static_pad(dec, "src");
  gst_pad_add_probe(cp, GST_PAD_PROBE_TYPE_BUFFER, on_client, GINT_TO_POINTER(kDecodedOut), nullptr);
  gst_object_unref(cp);
  gst_element_set_state(client, GST_STATE_PLAYING);

  // The server's media once it exists; its network sinks once the session plays.
  std::vector<balance::SessionInfo> sessions;
  for (int k = 0; k < 600 && sessions.empty(); ++k) {
    g_usleep(50000);
    sessions = server.sessions();
  }
  if (sessions.empty()) {
    std::fprintf(stderr, "rtsp-trace: no session\n");
    return 1;
  }
  probe(sessions[0].source, "src", on_src);
  probe(sessions[0].encoder, "src", on_enc);
  GstElement *pipeline = top(sessions[0].source);
  GstElement *pay = gst_bin_get_by_name(GST_BIN(pipeline), "pay0");
  probe(pay, "src", on_pay);
  g_usleep(3 * G_USEC_PER_SEC);  // PLAY done, the stream flows
  probe_all(pipeline, "multiudpsink", "sink", on_rtp, kAtNetSink, true);
  probe_all(rtsp, "udpsrc", "src", on_rtp, kReceived, false);
  GstQuery *q = gst_query_new_latency();
  if (gst_element_query(pipeline, q)) {
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(q, &live, &min, &max);
    std::printf("server pipeline latency query: live=%d min=%.1f ms max=%s\n", live, min / 1e6,
                GST_CLOCK_TIME_IS_VALID(max) ? std::to_string(max / 1e6).c_str() : "none");
  }
  gst_query_unref(q);
  // What each element's src pad answers (the latency accumulated up to it).
  for (GstElement *e : {sessions[0].source, sessions[0].encoder, pay}) {
    gboolean live = FALSE;
    GstClockTime max = 0;
    GstQuery *sq = gst_query_new_latency();
    GstClockTime own = 0;
    if (gst_element_query(e, sq)) gst_query_parse_latency(sq, &live, &own, &max);
    std::printf("  latency up to %s's src pad: %.1f ms\n", GST_OBJECT_NAME(e), own / 1e6);
    gst_query_unref(sq);
  }
  std::printf("server pipeline configured latency: %.1f ms\n", gst_pipeline_get_latency(GST_PIPELINE(pipeline)) / 1e6);
  gst_object_unref(pay);
  {
    std::lock_guard<std::mutex> g(lock);
    frames.clear();
  }
  double azimuth = 0;
  const gint64 t0 = g_get_monotonic_time();
  while ((g_get_monotonic_time() - t0) / 1e6 < seconds) {
    azimuth = std::fmod(azimuth + 4.0, 360.0);
    g_object_set(nav, "azimuth", azimuth, nullptr);
    g_usleep(interval * 1000);
  }
  g_usleep(2 * latency * 1000);

  std::vector<std::vector<double>> d(kStages);
  std::vector<double> iters, render, waits, starts;
  int answered = 0;
  {
    std::lock_guard<std::mutex> g(lock);
    for (auto &kv : frames) {
      const Frame &f = kv.second;
      if (std::isnan(f.t[kSent]) || std::isnan(f.t[kAnswered])) continue;
      ++answered;
      iters.push_back(f.iterations);
      render.push_back(f.render_ms);
      waits.push_back(f.plan_wait_ms);
      starts.push_back(f.first_start - f.t[kArrived]);
      for (int s = 0; s < kStages; ++s)
        if (!std::isnan(f.t[s])) d[s].push_back(f.t[s] - f.t[kSent]);
    }
  }
  std::printf("%d answered frames, %dx%d, T = %d ms; ms after the request was sent (median / min / max):\n", answered,
              width, height, latency);
  double prev = 0;
  for (int s = 0; s < kStages; ++s) {
    auto &v = d[s];
    if (v.empty()) {
      std::printf("  %-40s -\n", kStageNames[s]);
      continue;
    }
    std::sort(v.begin(), v.end());
    const double med = v[v.size() / 2];
    std::printf("  %-40s %7.1f  (%6.1f .. %6.1f)  +%.1f  [%zu]\n", kStageNames[s], med, v.front(), v.back(), med - prev,
                v.size());
    prev = med;
  }
  auto median = [](const std::vector<double> &v) {
    return v.empty() ? NAN : balance::upper_median(v.data(), v.size());
  };
  std::printf(
      "per frame (median): %.0f iterations, %.1f ms casting, %.1f ms plan waits; first iteration began %.1f ms after "
      "the request's arrival\n",
      median(iters), median(render), median(waits), median(starts));
  std::fflush(stdout);
  balance::VolrayServer::release(sessions);
  gst_element_set_state(client, GST_STATE_NULL);
  for (GstElement *e : {depay, dec, nav, rtsp, pipeline, client}) gst_object_unref(e);
  g_main_loop_quit(loop);
  thread.join();
  g_main_loop_unref(loop);
  g_main_context_unref(ctx);
  return 0;
}
