// See netns_roles.h.
#include "tools/eval-bench/netns_roles.h"

#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/rtp/gstrtpbuffer.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "tools/eval-bench/frame_capture.h"
#include "tools/eval-bench/pipelines.h"
#include "tools/eval-bench/play_user.h"

namespace balance::eval {
namespace {

struct ServerState {
  Probes probes;
  GstClockTime tol = GST_MSECOND;
  std::mutex out;
};

GstPadProbeReturn pay_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *st = static_cast<ServerState *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstClockTime rt = running_time(pad, GST_BUFFER_PTS(buf));
  guint64 request;
  double render;
  {
    std::lock_guard<std::mutex> g(st->probes.lock);
    auto it = nearest(st->probes.src, rt, st->tol);
    if (it == st->probes.src.end()) return GST_PAD_PROBE_OK;  // untagged: the client shows it as nothing new
    request = it->second.first, render = it->second.second;
  }
  GstStructure *s = gst_structure_new("eval-frame", "request", G_TYPE_UINT64, request, "render", G_TYPE_DOUBLE, render,
                                      "sent", G_TYPE_DOUBLE, now_s(), "bytes", G_TYPE_UINT64,
                                      static_cast<guint64>(gst_buffer_get_size(buf)), nullptr);
  gst_pad_send_event(pad, gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM, s));
  return GST_PAD_PROBE_OK;
}

GstBusSyncReply server_bus_sync(GstBus *bus, GstMessage *msg, gpointer data) {
  auto *st = static_cast<ServerState *>(data);
  bus_sync(bus, msg, &st->probes);
  guint64 req;
  EncInfo info;
  if (parse_enc_message(msg, req, info)) {
    std::lock_guard<std::mutex> g(st->out);
    std::printf("quality %" G_GUINT64_FORMAT " %.17g %.17g %.17g %d %s\n", req, info.quality, info.alpha,
                info.budget, info.iterations, info.reason.empty() ? "-" : info.reason.c_str());
    std::fflush(stdout);
  }
  return GST_BUS_PASS;
}

struct FrameTag {
  guint64 request = 0, bytes = 0;
  double render = 0, sent = 0, arrived = 0;
};

struct ClientProbes {
  std::mutex lock;
  bool pending = false;
  FrameTag next;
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
    FrameTag t;
    if (gst_structure_get_uint64(s, "request", &t.request) && gst_structure_get_double(s, "render", &t.render) &&
        gst_structure_get_double(s, "sent", &t.sent) && gst_structure_get_uint64(s, "bytes", &t.bytes)) {
      std::lock_guard<std::mutex> g(p->lock);
      p->next = t, p->pending = true;
    }
    return GST_PAD_PROBE_DROP;  // the bench's, not the decoder's
  }
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> g(p->lock);
  if (!p->pending) return GST_PAD_PROBE_OK;
  p->next.arrived = now_s();  // its last packet is in
  p->frames[running_time(pad, GST_BUFFER_PTS(buf))] = p->next;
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
  if (info->type & GST_PAD_PROBE_TYPE_BUFFER) count_seq(p, GST_PAD_PROBE_INFO_BUFFER(info));
  else if (GstBufferList *l = GST_PAD_PROBE_INFO_BUFFER_LIST(info))
    for (guint i = 0; i < gst_buffer_list_length(l); ++i) count_seq(p, gst_buffer_list_get(l, i));
  return GST_PAD_PROBE_OK;
}

}  // namespace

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

int client_role(const std::string &desc, double T, int poses, const std::string &frames_dir) {
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &e);
  if (!pipe) {
    std::printf("error pipeline: %s\n", e ? e->message : "parse error");
    return 1;
  }
  ClientProbes probes;
  GstElement *depay = gst_bin_get_by_name(GST_BIN(pipe), "depay");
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

  guint64 last_shown = G_MAXUINT64;
  auto await_frame = [&](double deadline, Image &img, FrameRecord &rec, double &shown_at) -> bool {
    GstClockTime pts;
    for (double t; pull_image(app, deadline, img, pts, t);) {
      std::lock_guard<std::mutex> g(probes.lock);
      auto it = nearest(probes.frames, pts, static_cast<GstClockTime>(T * GST_SECOND / 8));
      if (it == probes.frames.end() || (last_shown != G_MAXUINT64 && it->second.request <= last_shown)) continue;
      last_shown = it->second.request;
      rec.render = it->second.render;
      rec.transfer = it->second.arrived - it->second.sent;
      rec.bytes = it->second.bytes;
      rec.request = it->second.request;
      shown_at = t;
      return true;
    }
    return false;
  };
  RunResult res;
  int rc = 0;
  const bool warm = play_user(
      poses, T, res, await_frame, [&](int k) { g_object_set(nav, "azimuth", pose_azimuth(k), nullptr); },
      [&](int k, const Image &img, FrameRecord &rec) {
        const std::string path = frames_dir + "/" + std::to_string(k) + ".rgba";
        std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char *>(img.rgba.data()),
                                                    static_cast<std::streamsize>(img.rgba.size()));
        std::printf("frame %d %llu %.9f %.9f %.9f %zu\n", k, rec.request, rec.latency, rec.render, rec.transfer,
                    rec.bytes);
        std::fflush(stdout);
      });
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
  gst_object_unref(app);
  gst_object_unref(nav);
  gst_object_unref(depay);
  gst_object_unref(pipe);
  return rc;
}

}  // namespace balance::eval
