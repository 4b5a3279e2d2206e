// SPDX-License-Identifier: LGPL-2.1-or-later
// See netns_roles.h.
#include "tools/eval-bench/netns_roles.h"

#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/rtp/gstrtpbuffer.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "tools/common/kernel_receive_time.h"
#include "tools/common/plugin_find.h"
#include "tools/common/tool_options.h"
#include "tools/eval-bench/frame_capture.h"
#include "tools/eval-bench/pipelines.h"
#include "tools/eval-bench/play_user.h"

namespace balance::eval {
namespace {

// The frame number of a balance frame (codec/frame_header.h: magic "BLNC",
// number little endian at byte 12); false for anything else.
bool balance_frame_number(GstBuffer *buf, guint64 &number) {
  guint8 h[16];
  if (gst_buffer_extract(buf, 0, h, sizeof h) != sizeof h || std::memcmp(h, "BLNC", 4) != 0) return false;
  number = static_cast<guint64>(h[12]) | static_cast<guint64>(h[13]) << 8 | static_cast<guint64>(h[14]) << 16 |
           static_cast<guint64>(h[15]) << 24;
  return true;
}

// Whether `e` was made by the factory `name`.
bool made_by(GstElement *e, const char *name) {
  GstElementFactory *f = gst_element_get_factory(e);
  return f && std::strcmp(GST_OBJECT_NAME(f), name) == 0;
}

// The RTP session of a feedback pipeline (rtpbin rb, session 0).  RTCP every
// rtcp_interval_s(T) at least, instead of rtpbin's 5 s minimum and its batched
// AVPF feedback, with an RTCP budget that allows it: rtpsession spaces its
// packets so that they stay within rtcp-fraction of the session's bandwidth
// (by default 5 % of what it measures), which for the receiver of a 60 kB/s
// stream meant one compound packet with five frames' TWCC feedback every
// 0.2 s; 100 kB/s of RTCP is a packet of ~100 bytes per millisecond.  No
// probation of a new sender: rtpsession holds a new source's packets until
// two in sequence arrived, and a balance frame of one packet (the warm-up
// frame can be) would wait there until the next frame, which volraysrc
// renders only when the client asks for it.  Returns the rtpbin (a reference)
// or nullptr without one.
GstElement *tune_rtp_session(GstElement *pipe, double T) {
  GstElement *rb = gst_bin_get_by_name(GST_BIN(pipe), "rb");
  if (!rb) return nullptr;
  GObject *session = nullptr;
  g_signal_emit_by_name(rb, "get-internal-session", 0u, &session);
  if (session) {
    g_object_set(session, "rtcp-min-interval", static_cast<guint64>(rtcp_interval_s(T) * GST_SECOND), "rtcp-fraction",
                 1e5, "probation", 0u, nullptr);
    g_object_unref(session);
  }
  return rb;
}

struct ServerState {
  Probes probes;
  GstClockTime tol = GST_MSECOND;
  bool header_key = false;  // rtpbalancepay: the key is the frame number
  std::mutex out;
};

GstPadProbeReturn pay_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *st = static_cast<ServerState *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstClockTime rt = running_time(pad, GST_BUFFER_PTS(buf));
  const double sent = now_s();
  guint64 request;
  double render;
  {
    std::lock_guard<std::mutex> g(st->probes.lock);
    auto it = nearest(st->probes.src, rt, st->tol);
    if (it == st->probes.src.end()) return GST_PAD_PROBE_OK;  // untagged: the client shows it as nothing new
    request = it->second.first, render = it->second.second;
  }
  guint64 key = request;
  if (st->header_key) {
    if (!balance_frame_number(buf, key)) return GST_PAD_PROBE_OK;
  } else {
    GstStructure *s = gst_structure_new("eval-frame", "request", G_TYPE_UINT64, request, nullptr);
    gst_pad_send_event(pad, gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM, s));
  }
  std::lock_guard<std::mutex> g(st->out);
  std::printf("sent %" G_GUINT64_FORMAT " %" G_GUINT64_FORMAT " %.9f %.9f %zu\n", key, request, render, sent,
              gst_buffer_get_size(buf));
  std::fflush(stdout);
  return GST_PAD_PROBE_OK;
}

GstBusSyncReply server_bus_sync(GstBus *bus, GstMessage *msg, gpointer data) {
  auto *st = static_cast<ServerState *>(data);
  bus_sync(bus, msg, &st->probes);
  guint64 req;
  EncInfo info;
  if (parse_enc_message(msg, req, info)) {
    std::lock_guard<std::mutex> g(st->out);
    std::printf("quality %" G_GUINT64_FORMAT
                " %.17g %.17g %.17g %d %s %.17g %s %llu %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                req, info.quality, info.alpha, info.budget, info.iterations,
                info.reason.empty() ? "-" : info.reason.c_str(), info.bandwidth,
                info.source.empty() ? "-" : info.source.c_str(), info.twcc_reports, info.delivery_margin,
                info.released_margin, info.delivery_miss, info.elapsed, info.planned_latency, info.latency_estimate,
                info.error_predicted, info.error_quantization, info.rays);
    std::fflush(stdout);
  }
  return GST_BUS_PASS;
}

struct FrameTag {
  guint64 key = 0;
  double arrived = 0;
};

struct ClientProbes {
  std::mutex lock;
  bool header_key = false;  // rtpbalancedepay: the key is the frame number
  bool pending = false;
  guint64 next_key = 0;
  std::map<GstClockTime, FrameTag> frames;  // depayloaded frame's running time -> its tag
  bool have_seq = false;
  guint16 seq = 0;
  guint64 lost = 0;
};

GstPadProbeReturn depay_src_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<ClientProbes *>(data);
  if (info->type & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
    GstEvent *ev = GST_PAD_PROBE_INFO_EVENT(info);
    const GstStructure *s = gst_event_get_structure(ev);
    if (GST_EVENT_TYPE(ev) != GST_EVENT_CUSTOM_DOWNSTREAM || !s || !gst_structure_has_name(s, "eval-frame"))
      return GST_PAD_PROBE_OK;
    guint64 request;
    if (gst_structure_get_uint64(s, "request", &request)) {
      std::lock_guard<std::mutex> g(p->lock);
      p->next_key = request, p->pending = true;
    }
    return GST_PAD_PROBE_DROP;  // the bench's, not the decoder's
  }
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> g(p->lock);
  if (p->header_key) p->pending = balance_frame_number(buf, p->next_key);
  if (!p->pending) return GST_PAD_PROBE_OK;
  // Its last packet is in.
  p->frames[running_time(pad, GST_BUFFER_PTS(buf))] = FrameTag{p->next_key, now_s()};
  p->pending = false;
  return GST_PAD_PROBE_OK;
}

void count_seq(ClientProbes *p, GstBuffer *buf) {
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  if (!gst_rtp_buffer_map(buf, GST_MAP_READ, &rtp)) return;
  const guint16 seq = gst_rtp_buffer_get_seq(&rtp);
  gst_rtp_buffer_unmap(&rtp);
  if (p->have_seq) {
    const guint16 gap = static_cast<guint16>(seq - p->seq - 1);
    if (gap < 0x8000) p->lost += gap;  // otherwise reordered or duplicated
  }
  p->have_seq = true, p->seq = seq;
}

GstPadProbeReturn depay_sink_probe(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<ClientProbes *>(data);
  std::lock_guard<std::mutex> g(p->lock);
  if (info->type & GST_PAD_PROBE_TYPE_BUFFER)
    count_seq(p, GST_PAD_PROBE_INFO_BUFFER(info));
  else if (GstBufferList *l = GST_PAD_PROBE_INFO_BUFFER_LIST(info))
    for (guint i = 0; i < gst_buffer_list_length(l); ++i) count_seq(p, gst_buffer_list_get(l, i));
  return GST_PAD_PROBE_OK;
}

}  // namespace

double rtcp_interval_s(double T) { return std::clamp(T / 4, 0.005, 0.1); }

int server_role(const std::string &desc, double T) {
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &e);
  if (!pipe) {
    std::printf("error pipeline: %s\n", e ? e->message : "parse error");
    return 1;
  }
  ServerState st;
  st.tol = static_cast<GstClockTime>(T * GST_SECOND / 8);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *pay = gst_bin_get_by_name(GST_BIN(pipe), "pay");
  st.header_key = made_by(pay, "rtpbalancepay");
  if (GstElement *rb = tune_rtp_session(pipe, T)) {
    // The feedback goes to balanceenc through the rtpbin it is given, not found by walking pads.
    GstElement *enc = gst_bin_get_by_name(GST_BIN(pipe), "enc");
    if (enc && g_object_class_find_property(G_OBJECT_GET_CLASS(enc), "rtpbin"))
      g_object_set(enc, "rtpbin", rb, "rtp-session", 0u, nullptr);
    if (enc) gst_object_unref(enc);
    gst_object_unref(rb);
  }
  GstPad *sp = gst_element_get_static_pad(src, "src");
  gst_pad_add_probe(sp, GST_PAD_PROBE_TYPE_BUFFER, src_probe, &st.probes, nullptr);
  gst_object_unref(sp);
  GstPad *pp = gst_element_get_static_pad(pay, "sink");
  gst_pad_add_probe(pp, GST_PAD_PROBE_TYPE_BUFFER, pay_probe, &st, nullptr);
  gst_object_unref(pp);
  GstBus *bus = gst_element_get_bus(pipe);
  gst_bus_set_sync_handler(bus, server_bus_sync, &st, nullptr);
  static std::atomic<bool> stdin_closed{false};
  std::thread([] {
    char c;
    while (read(0, &c, 1) > 0) {
    }
    stdin_closed = true;
  }).detach();
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  int rc = 0;
  while (!stdin_closed) {
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 50 * GST_MSECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
    if (!m) continue;
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      gst_message_parse_error(m, &err, nullptr);
      std::lock_guard<std::mutex> g(st.out);
      std::printf("error server: %s\n", err ? err->message : "?");
      std::fflush(stdout);
      if (err) g_error_free(err);
      rc = 1;
    }
    gst_message_unref(m);
    break;
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(pay);
  gst_object_unref(src);
  gst_object_unref(pipe);
  return rc;
}

int client_role(const std::string &desc, double T, int poses, int warm_up, const std::string &frames_dir,
                int step_requests) {
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &e);
  if (!pipe) {
    std::printf("error pipeline: %s\n", e ? e->message : "parse error");
    return 1;
  }
  if (GstElement *rb = tune_rtp_session(pipe, T)) gst_object_unref(rb);
  // TWCC's arrival times as rtp-client reports them: the kernel's
  // (EVAL_BENCH_READ_TIME: udpsrc's read times, to compare).
  std::unique_ptr<KernelReceiveTime> receive_time;
  if (GstElement *video =
          g_getenv("EVAL_BENCH_READ_TIME") ? nullptr : gst_bin_get_by_name(GST_BIN(pipe), "video_src")) {
    receive_time = std::make_unique<KernelReceiveTime>(video);
    gst_object_unref(video);
  }
  ClientProbes probes;
  GstElement *depay = gst_bin_get_by_name(GST_BIN(pipe), "depay");
  probes.header_key = made_by(depay, "rtpbalancedepay");
  GstElement *nav = gst_bin_get_by_name(GST_BIN(pipe), "nav");
  GstAppSink *app = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  GstPad *ds = gst_element_get_static_pad(depay, "src");
  gst_pad_add_probe(ds, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
                    depay_src_probe, &probes, nullptr);
  gst_object_unref(ds);
  GstPad *dk = gst_element_get_static_pad(depay, "sink");
  gst_pad_add_probe(dk, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
                    depay_sink_probe, &probes, nullptr);
  gst_object_unref(dk);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  gst_element_get_state(pipe, nullptr, nullptr, 2 * GST_SECOND);  // udpsrc is bound from PAUSED on
  std::printf("ready\n");
  std::fflush(stdout);

  // balancedec's frames answer a request only when volraynav says so by their
  // echo (frame_capture.h, Answers), whatever their frame number; the
  // baselines' frames, which carry no echo here, by the server's request id.
  const bool by_echo = desc.find("balancedec") != std::string::npos;
  Answers answers;
  GstBus *bus = gst_element_get_bus(pipe);
  gst_bus_set_sync_handler(
      bus,
      [](GstBus *, GstMessage *m, gpointer a) {
        record_answer(m, *static_cast<Answers *>(a));
        return GST_BUS_PASS;
      },
      &answers, nullptr);
  double wanted = NAN;  // the azimuth of the request awaited; NaN: the source's first frame
  guint64 last_shown = G_MAXUINT64;
  double arrived = 0;
  auto await_frame = [&](double deadline, Image &img, FrameRecord &rec, double &shown_at) -> bool {
    GstClockTime pts, buffer_pts;
    for (double t; pull_image(app, deadline, img, pts, buffer_pts, t);) {
      if (by_echo && !std::isnan(wanted) && !answers_request(answers, buffer_pts, wanted)) continue;
      std::lock_guard<std::mutex> g(probes.lock);
      auto it = nearest(probes.frames, pts, static_cast<GstClockTime>(T * GST_SECOND / 8));
      if (it == probes.frames.end() || (last_shown != G_MAXUINT64 && it->second.key <= last_shown)) continue;
      last_shown = it->second.key;
      rec.request = it->second.key;  // the bench replaces it with the request when it joins the server's lines
      arrived = it->second.arrived;
      shown_at = t;
      return true;
    }
    return false;
  };
  // The bench changes the link's rate between two requests, while nothing is in flight.
  auto before_request = [&](int k) {
    if (step_requests <= 0 || k == 0 || k % step_requests != 0) return;
    std::printf("step %d\n", k);
    std::fflush(stdout);
    char line[64];
    if (!std::fgets(line, sizeof line, stdin)) return;  // the bench is gone: go on, it kills us
  };
  RunResult res;
  int rc = 0;
  const bool warm = play_user(
      poses, warm_up, T, res, await_frame,
      [&](int k) {
        wanted = pose_azimuth(k);
        g_object_set(nav, "azimuth", wanted, nullptr);
      },
      [&](int k, const Image &img, FrameRecord &rec) {
        const std::string path = frames_dir + "/" + std::to_string(k) + ".rgba";
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char *>(img.rgba.data()), static_cast<std::streamsize>(img.rgba.size()));
        std::printf("frame %d %llu %.9f %.9f %.9f\n", k, rec.request, rec.latency, rec.requested_at, arrived);
        std::fflush(stdout);
      },
      before_request);
  if (!warm) {
    std::printf("error no frame shown: %s\n", bus_error(pipe).c_str());
    rc = 1;
  }
  {
    std::lock_guard<std::mutex> g(probes.lock);
    std::printf("lost %" G_GUINT64_FORMAT "\ndone\n", probes.lost);
  }
  std::fflush(stdout);
  gst_element_set_state(pipe, GST_STATE_NULL);
  receive_time.reset();
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(app);
  gst_object_unref(nav);
  gst_object_unref(depay);
  gst_object_unref(pipe);
  return rc;
}

int netns_role_main(int argc, char **argv) {
  // argv[1] (kNetnsRoleOption) and argv[2] (the role) are not options.
  if (argc < 3) {
    std::fprintf(stderr, "eval-bench %s: no role\n", kNetnsRoleOption);
    return 2;
  }
  const std::string role = argv[2];
  gchar *pipeline = nullptr, *frames = nullptr;
  gdouble T = 0.1;
  gint poses = 0, warm_up = 0, step_requests = 0;
  const GOptionEntry entries[] = {
      {"pipeline", 0, 0, G_OPTION_ARG_STRING, &pipeline, "the child's pipeline", "DESC"},
      {"T", 0, 0, G_OPTION_ARG_DOUBLE, &T, "the latency target, seconds", "S"},
      {"poses", 0, 0, G_OPTION_ARG_INT, &poses, "client: requests", "N"},
      {"warm-up", 0, 0, G_OPTION_ARG_INT, &warm_up, "client: warm-up requests", "N"},
      {"frames", 0, 0, G_OPTION_ARG_FILENAME, &frames, "client: where the shown frames go", "DIR"},
      {"step-requests", 0, 0, G_OPTION_ARG_INT, &step_requests, "client: requests per step (0: no steps)", "N"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  int rest_argc = argc - 2;
  char **rest_argv = argv + 2;  // the role stands in for the program name
  std::string error;
  int rc = 2;
  if (!parse_tool_options(rest_argc, rest_argv, nullptr, entries, nullptr, &error))
    std::fprintf(stderr, "eval-bench %s: %s\n", kNetnsRoleOption, error.c_str());
  else if (!find_project_plugin("eval-bench"))
    rc = 1;
  else if (!pipeline)
    std::fprintf(stderr, "eval-bench %s: no --pipeline\n", kNetnsRoleOption);
  else if (role == "server")
    rc = server_role(pipeline, T);
  else if (role == "client")
    rc = client_role(pipeline, T, poses, warm_up, frames ? frames : "", step_requests);
  else
    std::fprintf(stderr, "eval-bench %s: no role %s (server or client)\n", kNetnsRoleOption, role.c_str());
  g_free(pipeline);
  g_free(frames);
  return rc;
}

}  // namespace balance::eval
