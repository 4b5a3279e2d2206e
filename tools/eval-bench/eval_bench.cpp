// eval-bench: the paper's Table 5 (Frey, Sadlo, Ertl) on a shaped link, against
// volraysrc + x264enc and volraysrc + jpegenc.  docs/results.md shows its output.
//
// Per dataset and configuration one live pipeline runs (in this process, or
// split in two over the kernel link, see below):
//   volraysrc (live) -> encoder -> the link -> decoder -> appsink
// and the program acts as the user: it requests camera poses along a short orbit
// (one azimuth step per request, the next request when the previous frame was
// shown but not before one latency target after the previous request), and
// records each frame the client shows: request-to-display latency, render time
// (GstVolrayMeta), time on the link, and quality against an offline level-7
// reference of the same pose (volraysrc frame-time=0): PSNR (RGB), MS-SSIM (luma)
// and sigma_r, the RMS difference of the JPEG-weighted DCT frequencies (the error
// model's unit, codec/level_deviation.h).
//
// Scales: paper (1024x600, 150 ms, 2/16/64 MB/s); cpu (default) keeps the paper's
// ratios: latency target / full-render time = 150 / 128 (the control simulation's
// calibration), bytes per pixel per frame = B * 0.15 s / (1024 * 600);  quick is a
// smoke test for CI.  The link (--link) is either balanceshaper in this process
// (rate = the bandwidth) or, as root, the kernel: two network namespaces joined by
// a veth pair shaped with tc tbf, the server and the client pipeline as child
// processes of this program (--role server|client), one per namespace, over
// RTP/UDP (netns_link.h, run_config_netns below).  Fig. 1 (fig1.h): one frame's
// predicted and measured error per iteration.  Either way the encoder's
// bandwidth estimate starts at the link rate: the bench has no feedback path.
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gst/rtp/gstrtpbuffer.h>
#include <glib/gstdio.h>
#include <poll.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <atomic>

#include "codec/encoder.h"
#include "codec/metrics/image_metrics.h"
#include "gst/gstvolraymeta.h"
#include "tools/eval-bench/fig1.h"
#include "tools/eval-bench/netns_link.h"
#include "tools/eval-bench/plot.h"

namespace {

using Clock = std::chrono::steady_clock;
double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Scale {
  std::string name;
  int width, height, volume_size, poses;
  double latency_s;  // 0: derived from the full-render time
  std::vector<std::string> datasets;
};

struct Config {
  std::string name, group, method;  // method: balance | x264 | jpeg
  int bw = 1;                       // index into the bandwidths
  int quality = 0;                  // balance: 0 adaptive; jpeg: its quality
  std::string sampling = "predicted-error", interrupt = "standard";
  double latency_factor = 1.0;      // latency budget relative to the scale's
  bool needs_controller = true;
};

// What balanceenc's `balanceenc-frame` message says about a sent frame.
struct EncInfo {
  double quality = NAN, alpha = NAN, budget = NAN;
  int iterations = 0;
  std::string reason;
};

struct FrameRecord {
  double latency = 0, render = 0, transfer = 0, psnr = 0, msssim = 0, sigma = 0, quality = NAN;
  size_t bytes = 0;
  unsigned long long request = 0;  // volraysrc's request id (netns client protocol)
  int pose = -1;
  EncInfo enc;  // balanceenc only
};

struct RunResult {
  std::string config, dataset;
  int repetition = 0;
  bool available = true;
  std::string reason;
  int requested = 0;
  std::vector<FrameRecord> frames;
  double bandwidth = 0, latency_target = 0;
  unsigned long long lost_packets = 0;  // netns link: RTP sequence gaps at the client
};

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> rgba;
};

// --- pipeline helpers --------------------------------------------------------

struct Probes {
  std::mutex lock;
  std::map<GstClockTime, std::pair<guint64, double>> src;  // pts -> request, render s
  std::map<GstClockTime, double> link_in, link_out;
  std::map<GstClockTime, size_t> link_bytes;
  std::map<guint64, EncInfo> quality;  // request -> balanceenc's message
  guint64 last_request = G_MAXUINT64;
};

// Encoders may round timestamps to their own time base (x264: 1 / frame rate), so
// frames are matched to the nearest recorded timestamp within a tolerance.
template <class Map>
typename Map::iterator nearest(Map &m, GstClockTime pts, GstClockTime tol) {
  auto hi = m.lower_bound(pts > tol ? pts - tol : 0);
  auto best = m.end();
  for (; hi != m.end() && hi->first <= pts + tol; ++hi)
    if (best == m.end() || (hi->first > pts ? hi->first - pts : pts - hi->first) <
                               (best->first > pts ? best->first - pts : pts - best->first))
      best = hi;
  return best;
}

GstClockTime running_time(GstPad *pad, GstClockTime pts);

GstPadProbeReturn src_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  GstVolrayMeta *m = gst_buffer_get_volray_meta(buf);
  if (!m) return GST_PAD_PROBE_OK;
  std::lock_guard<std::mutex> g(p->lock);
  // A finished frame shown again (no rays cast) is not a new frame: it would only
  // occupy the link.  Every method gets one frame per request.
  if (m->rays == 0 && m->request_id == p->last_request) return GST_PAD_PROBE_DROP;
  p->last_request = m->request_id;
  p->src[running_time(GST_PAD_CAST(pad), GST_BUFFER_PTS(buf))] = {m->request_id, m->total_render_time / 1e9};
  return GST_PAD_PROBE_OK;
}

// Buffer time as running time (x264enc shifts timestamps by 1000 h and its
// segment with them), so that frames match across encoders.
GstClockTime running_time(GstPad *pad, GstClockTime pts) {
  GstEvent *ev = gst_pad_get_sticky_event(pad, GST_EVENT_SEGMENT, 0);
  if (!ev) return pts;
  const GstSegment *seg;
  gst_event_parse_segment(ev, &seg);
  const GstClockTime rt = gst_segment_to_running_time(seg, GST_FORMAT_TIME, pts);
  gst_event_unref(ev);
  return GST_CLOCK_TIME_IS_VALID(rt) ? rt : pts;
}

GstPadProbeReturn link_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstClockTime rt = running_time(pad, GST_BUFFER_PTS(buf));
  std::lock_guard<std::mutex> g(p->lock);
  if (GST_PAD_DIRECTION(pad) == GST_PAD_SINK) {
    p->link_in[rt] = now_s();
    p->link_bytes[rt] = gst_buffer_get_size(buf);
  } else {
    p->link_out[rt] = now_s();
  }
  return GST_PAD_PROBE_OK;
}

// A balanceenc-frame message of a new (not repeated) frame: its request and what
// the encoder decided.  False for anything else.
bool parse_enc_message(GstMessage *msg, guint64 &req, EncInfo &info) {
  if (GST_MESSAGE_TYPE(msg) != GST_MESSAGE_ELEMENT) return false;
  const GstStructure *s = gst_message_get_structure(msg);
  gboolean repeat = FALSE;
  if (!s || !gst_structure_has_name(s, "balanceenc-frame") || !gst_structure_get_uint64(s, "request-id", &req) ||
      !gst_structure_get_double(s, "quality", &info.quality))
    return false;
  if (gst_structure_get_boolean(s, "repeat", &repeat) && repeat) return false;
  guint it = 0;
  gst_structure_get_double(s, "alpha", &info.alpha);
  gst_structure_get_double(s, "budget-bytes", &info.budget);
  if (gst_structure_get_uint(s, "iterations", &it)) info.iterations = static_cast<int>(it);
  if (const char *r = gst_structure_get_string(s, "stop-reason")) info.reason = r;
  return true;
}

GstBusSyncReply bus_sync(GstBus *, GstMessage *msg, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  guint64 req;
  EncInfo info;
  if (parse_enc_message(msg, req, info)) {
    std::lock_guard<std::mutex> g(p->lock);
    p->quality[req] = info;
  }
  return GST_BUS_PASS;
}

std::string bus_error(GstElement *pipe) {
  GstBus *bus = gst_element_get_bus(pipe);
  std::string err;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *e = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &e, &dbg);
    err += std::string(e->message) + " (" + (dbg ? dbg : "") + ") ";
    g_error_free(e);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  return err;
}

bool sample_to_image(GstSample *s, Image &img, GstClockTime *pts) {
  GstBuffer *buf = gst_sample_get_buffer(s);
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, gst_sample_get_caps(s))) return false;
  GstVideoFrame f;
  if (!gst_video_frame_map(&f, &info, buf, GST_MAP_READ)) return false;
  img.w = GST_VIDEO_INFO_WIDTH(&info), img.h = GST_VIDEO_INFO_HEIGHT(&info);
  img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
  const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0);
  for (int y = 0; y < img.h; ++y)
    std::memcpy(&img.rgba[static_cast<size_t>(y) * img.w * 4],
                static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * stride, img.w * 4);
  gst_video_frame_unmap(&f);
  if (pts) {
    *pts = GST_BUFFER_PTS(buf);
    if (const GstSegment *seg = gst_sample_get_segment(s)) {
      const GstClockTime rt = gst_segment_to_running_time(seg, GST_FORMAT_TIME, *pts);
      if (GST_CLOCK_TIME_IS_VALID(rt)) *pts = rt;
    }
  }
  return true;
}

// The next frame from the client's appsink as an image, with its running time
// and when it was pulled; false once `deadline` (now_s) has passed.
bool pull_image(GstAppSink *app, double deadline, Image &img, GstClockTime &pts, double &pulled_at) {
  while (now_s() < deadline) {
    GstSample *s = gst_app_sink_try_pull_sample(app, 20 * GST_MSECOND);
    if (!s) continue;
    pulled_at = now_s();
    const bool ok = sample_to_image(s, img, &pts);
    gst_sample_unref(s);
    if (ok) return true;
  }
  return false;
}

// --- metrics -------------------------------------------------------------------

double sigma_r(const Image &shown, const Image &ref) {
  balance::Encoder a(shown.w, shown.h), b(ref.w, ref.h);
  a.analyze(shown.rgba.data(), shown.w * 4, nullptr);
  b.analyze(ref.rgba.data(), ref.w * 4, nullptr);
  double sum = 0;
  float fa[64], fb[64];
  for (size_t blk = 0; blk < a.block_count(); ++blk)
    for (int c = 0; c < 3; ++c) {
      a.weighted_frequencies(blk, c, fa);
      b.weighted_frequencies(blk, c, fb);
      for (int k = 0; k < 64; ++k) sum += double(fa[k] - fb[k]) * (fa[k] - fb[k]);
    }
  return std::sqrt(sum / (a.block_count() * 3.0 * 64.0));
}

void score(FrameRecord &r, const Image &shown, const Image &ref) {
  namespace bm = balance::metrics;
  const bm::ImageView a{shown.rgba.data(), shown.w, shown.h, shown.w * 4, 4};
  const bm::ImageView b{ref.rgba.data(), ref.w, ref.h, ref.w * 4, 4};
  // Identical frames have infinite PSNR; averages cap each frame at 100 dB.
  r.psnr = std::min(100.0, bm::psnr_rgb(a, b));
  r.msssim = bm::ms_ssim(a, b);
  r.sigma = sigma_r(shown, ref);
}

// --- the runs ------------------------------------------------------------------

std::string source_desc(const std::string &dataset, const Scale &sc) {
  std::ostringstream s;
  if (dataset.find('.') != std::string::npos || dataset.find('/') != std::string::npos)
    s << "location=\"" << dataset << "\"";
  else
    s << "dataset=" << dataset << " dataset-size=" << sc.volume_size;
  s << " elevation=20 distance=2.2";
  return s.str();
}

double pose_azimuth(int k) { return 10.0 + 12.0 * k; }

// Offline references: level 7 (frame-time=0) for poses -1..n-1; also the full-render time.
bool render_references(const std::string &dataset, const Scale &sc, std::vector<Image> &refs, double &full_s,
                       std::string &err) {
  const std::string desc = "volraysrc name=src frame-time=0 azimuth=" + std::to_string(pose_azimuth(0)) + " " +
                           source_desc(dataset, sc) + " ! video/x-raw,format=RGBA,width=" +
                           std::to_string(sc.width) + ",height=" + std::to_string(sc.height) +
                           " ! appsink name=sink sync=false max-buffers=1";
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &e);
  if (!pipe) {
    err = e ? e->message : "parse error";
    if (e) g_error_free(e);
    return false;
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstAppSink *sink = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  refs.assign(sc.poses, Image{});
  std::vector<double> times;
  guint64 last = G_MAXUINT64;
  bool ok = true;
  for (int k = 0; k < sc.poses && ok; ++k) {
    if (k > 0) g_object_set(src, "azimuth", pose_azimuth(k), nullptr);
    for (;;) {
      GstSample *s = gst_app_sink_try_pull_sample(sink, 60 * GST_SECOND);
      if (!s) {
        err = "no reference frame: " + bus_error(pipe);
        ok = false;
        break;
      }
      GstVolrayMeta *m = gst_buffer_get_volray_meta(gst_sample_get_buffer(s));
      if (m && m->request_id != last && m->final) {
        last = m->request_id;
        sample_to_image(s, refs[k], nullptr);
        times.push_back(m->total_render_time / 1e9);
        gst_sample_unref(s);
        break;
      }
      gst_sample_unref(s);
    }
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(src);
  gst_object_unref(pipe);
  if (!ok) return false;
  std::sort(times.begin(), times.end());
  full_s = times[times.size() / 2];
  return true;
}

bool has_controller() {
  GstElementFactory *f = gst_element_factory_find("balanceenc");
  if (!f) return false;
  GstElement *e = gst_element_factory_create(f, nullptr);
  gst_object_unref(f);
  if (!e) return false;
  bool ok = true;
  for (const char *p : {"latency", "iteration-time", "bandwidth", "sampling", "interrupt", "quality"})
    ok = ok && g_object_class_find_property(G_OBJECT_GET_CLASS(e), p) != nullptr;
  gst_object_unref(e);
  return ok;
}

// The two halves of a configuration's pipeline: the server up to the encoder's
// output, and the client from the decoder on.  The link goes in between.
struct PipelineParts {
  std::string server, decoder;
  int T_ms = 1;
};

PipelineParts pipeline_parts(const Config &cfg, const std::string &dataset, const Scale &sc, double T,
                             double bandwidth, const std::string &source_extra) {
  PipelineParts pp;
  pp.T_ms = std::max(1, static_cast<int>(std::lround(T * 1000)));
  std::ostringstream d;
  // Frames come per request (repeats are dropped); the caps rate, four per latency
  // target, bounds how long a request waits for volraysrc to pick it up (T / 4).
  d << "volraysrc name=src is-live=true azimuth=" << pose_azimuth(0) - 12 << " " << source_desc(dataset, sc)
    << source_extra;
  const std::string raw = " ! video/x-raw,format=RGBA,width=" + std::to_string(sc.width) +
                          ",height=" + std::to_string(sc.height) + ",framerate=4000/" + std::to_string(pp.T_ms);
  // The baselines render in volraysrc's own budget mode: half the latency target,
  // the other half is left for the transfer.
  const int budget_ms = std::max(1, pp.T_ms / 2);
  if (cfg.method == "balance") {
    d << raw << " ! balanceenc name=enc quality=" << cfg.quality << " latency=" << pp.T_ms
      << " iteration-time=" << T * 1000 / 15 << " bandwidth=" << bandwidth << " sampling=" << cfg.sampling
      << " interrupt=" << cfg.interrupt;
    pp.decoder = "balancedec";
  } else if (cfg.method == "x264") {
    const int kbps = std::max(1, static_cast<int>(bandwidth * 8 / 1000));
    d << " frame-time=" << budget_ms << raw << " ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast bitrate="
      << kbps << " key-int-max=60 ! h264parse";
    pp.decoder = "avdec_h264 max-threads=1";
  } else {
    d << " frame-time=" << budget_ms << raw << " ! videoconvert ! jpegenc quality=" << cfg.quality;
    pp.decoder = "jpegdec";
  }
  pp.server = d.str();
  return pp;
}

const char *kSink = " ! videoconvert ! video/x-raw,format=RGBA ! appsink name=sink sync=false";

// The user: a warm-up request (pose -1, start-up is not measured), then pose
// after pose, the next request when the previous frame was shown but not before
// one latency target after the previous request.  `await_frame(deadline, img,
// rec, shown_at)` waits for the first frame of a request newer than the last one
// shown; `request(k)` asks for pose k.  False if the warm-up frame never came.
template <class Await, class Request, class OnFrame>
bool play_user(int poses, double T, RunResult &res, Await await_frame, Request request, OnFrame on_frame) {
  Image img;
  FrameRecord warm;
  double shown = now_s();
  if (!await_frame(now_s() + 10.0, img, warm, shown)) return false;
  double last_request = shown - T;
  for (int k = 0; k < poses; ++k) {
    const double at = std::max(last_request + T, shown);
    while (now_s() < at) std::this_thread::sleep_for(std::chrono::microseconds(500));
    last_request = now_s();
    request(k);
    res.requested++;
    FrameRecord rec;
    if (!await_frame(last_request + 20 * T + 5.0, img, rec, shown)) continue;  // never shown
    rec.latency = shown - last_request;
    on_frame(k, img, rec);
  }
  return true;
}

RunResult run_config(const Config &cfg, const std::string &dataset, const Scale &sc, double latency_s,
                     double bandwidth, const std::vector<Image> &refs, bool controller) {
  RunResult res;
  res.config = cfg.name, res.dataset = dataset, res.bandwidth = bandwidth;
  const double T = latency_s * cfg.latency_factor;
  res.latency_target = T;
  if (cfg.needs_controller && !controller) {
    res.available = false;
    res.reason = "balanceenc has no controller properties (latency, iteration-time, bandwidth, sampling, interrupt)";
    return res;
  }
  const PipelineParts pp = pipeline_parts(cfg, dataset, sc, T, bandwidth, "");
  const std::string desc = pp.server + " ! balanceshaper name=link rate=" +
                           std::to_string(static_cast<guint64>(bandwidth)) + " ! " + pp.decoder + kSink;
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &e);
  if (!pipe) {
    res.available = false;
    res.reason = std::string("pipeline: ") + (e ? e->message : "parse error");
    if (e) g_error_free(e);
    return res;
  }
  Probes probes;
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *lnk = gst_bin_get_by_name(GST_BIN(pipe), "link");
  GstAppSink *app = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  GstPad *sp = gst_element_get_static_pad(src, "src");
  gst_pad_add_probe(sp, GST_PAD_PROBE_TYPE_BUFFER, src_probe, &probes, nullptr);
  gst_object_unref(sp);
  for (const char *pn : {"sink", "src"}) {
    GstPad *p = gst_element_get_static_pad(lnk, pn);
    gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, link_probe, &probes, nullptr);
    gst_object_unref(p);
  }
  GstBus *bus = gst_element_get_bus(pipe);
  gst_bus_set_sync_handler(bus, bus_sync, &probes, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);

  guint64 last_shown = G_MAXUINT64;
  auto await_frame = [&](double deadline, Image &img, FrameRecord &rec, double &shown_at) -> bool {
    GstClockTime pts;
    for (double t; pull_image(app, deadline, img, pts, t);) {
      std::lock_guard<std::mutex> g(probes.lock);
      const GstClockTime tol = static_cast<GstClockTime>(T * GST_SECOND / 8);
      auto it = nearest(probes.src, pts, tol);
      if (it == probes.src.end() || (last_shown != G_MAXUINT64 && it->second.first <= last_shown)) continue;
      last_shown = it->second.first;
      rec.render = it->second.second;
      auto li = nearest(probes.link_in, pts, tol);
      auto lo = nearest(probes.link_out, pts, tol);
      auto lb = nearest(probes.link_bytes, pts, tol);
      if (li != probes.link_in.end() && lo != probes.link_out.end()) rec.transfer = lo->second - li->second;
      rec.bytes = lb != probes.link_bytes.end() ? lb->second : 0;
      rec.request = last_shown;  // its encoder message is matched after the run
      shown_at = t;
      return true;
    }
    return false;
  };
  const bool warm = play_user(
      sc.poses, T, res, await_frame, [&](int k) { g_object_set(src, "azimuth", pose_azimuth(k), nullptr); },
      [&](int k, const Image &img, FrameRecord &rec) {
        score(rec, img, refs[k]);
        rec.pose = k;
        res.frames.push_back(rec);
      });
  if (!warm) {
    res.available = false;
    res.reason = "no frame shown: " + bus_error(pipe);
  } else if (res.frames.empty()) {
    res.available = false;
    res.reason = "no frame shown after the warm-up: " + bus_error(pipe);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  {
    // balanceenc posts its message after pushing the frame, so it may come after
    // the frame was shown: matched by request now that the pipeline stopped.
    std::lock_guard<std::mutex> g(probes.lock);
    for (FrameRecord &rec : res.frames) {
      auto q = probes.quality.find(rec.request);
      if (q != probes.quality.end()) rec.enc = q->second, rec.quality = q->second.quality;
    }
  }
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(app);
  gst_object_unref(lnk);
  gst_object_unref(src);
  gst_object_unref(pipe);
  return res;
}

// --- the kernel-shaped link: server and client as child processes ----------------
//
// Protocol.  The server child tags every frame it sends: a custom downstream
// event "eval-frame" (request id, render s, the monotonic time the frame left the
// encoder, bytes) goes in front of the frame into rtpgstpay, which carries
// serialized custom events in band; the client catches it behind rtpgstdepay and
// keys it by the next buffer's timestamp.  So the client knows, for every
// encoder, which request a decoded frame answers.  Requests go the other way as
// frame requests (volraynav -> volraysrc request-port, UDP).  Both children
// print lines on stdout: the server "quality REQUEST Q" (balanceenc's message,
// posted after the push, so not in the tag); the client "ready", then per shown
// frame "frame K REQUEST LATENCY RENDER TRANSFER BYTES" with the image in
// FRAMES/K.rgba, "lost PACKETS" and "done" (or "error TEXT").  Times are
// steady_clock (CLOCK_MONOTONIC), the same in both namespaces.
constexpr int kVideoPort = 5000, kRequestPort = 5010;
const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)96";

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

// Runs until stdin closes (the bench is done with this configuration, or died).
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

// Reads `fd` into `text` until a line equal to `line` arrived; false at `deadline` or EOF.
bool await_line(int fd, const std::string &line, double deadline, std::string &text) {
  char buf[1024];
  while (now_s() < deadline) {
    if (("\n" + text).find("\n" + line + "\n") != std::string::npos) return true;
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return false;
    text.append(buf, static_cast<size_t>(n));
  }
  return false;
}

RunResult run_config_netns(const Config &cfg, const std::string &dataset, const Scale &sc, double latency_s,
                           double bandwidth, const std::vector<Image> &refs, bool controller,
                           balance::eval::NetnsLink &link, const std::string &self) {
  using balance::eval::NetnsLink;
  RunResult res;
  res.config = cfg.name, res.dataset = dataset, res.bandwidth = bandwidth;
  const double T = latency_s * cfg.latency_factor;
  res.latency_target = T;
  if (cfg.needs_controller && !controller) {
    res.available = false;
    res.reason = "balanceenc has no controller properties (latency, iteration-time, bandwidth, sampling, interrupt)";
    return res;
  }
  std::string err;
  if (!link.shape(bandwidth, err)) {
    res.available = false, res.reason = "tc: " + err;
    return res;
  }
  const PipelineParts pp =
      pipeline_parts(cfg, dataset, sc, T, bandwidth,
                     std::string(" request-port=") + std::to_string(kRequestPort) + " request-address=" +
                         NetnsLink::kServerAddress + " request-protocol=udp");
  const std::string server = pp.server + " ! rtpgstpay name=pay pt=96 config-interval=1 mtu=" +
                             std::to_string(NetnsLink::kRtpMtu) + " ! udpsink host=" +
                             NetnsLink::kClientAddress + " port=" + std::to_string(kVideoPort) +
                             " sync=false async=false";
  std::ostringstream client;
  client << "udpsrc port=" << kVideoPort << " buffer-size=4194304 caps=\"" << kRtpCaps
         << "\" ! rtpgstdepay name=depay ! " << pp.decoder << " ! volraynav name=nav protocol=udp host="
         << NetnsLink::kServerAddress << " port=" << kRequestPort << " azimuth=" << pose_azimuth(0) - 12
         << " elevation=20 distance=2.2" << kSink;
  gchar *dir = g_dir_make_tmp("eval-bench-XXXXXX", nullptr);
  if (!dir) {
    res.available = false, res.reason = "no temporary directory";
    return res;
  }
  const std::string frames_dir = dir;
  g_free(dir);
  char tbuf[32];
  std::snprintf(tbuf, sizeof tbuf, "%.9f", T);
  int cin = -1, cout = -1, sin = -1, sout = -1;
  const pid_t cpid = link.spawn(false, {self, "--role", "client", "--pipeline", client.str(), "--T", tbuf, "--poses",
                                        std::to_string(sc.poses), "--frames", frames_dir},
                                cin, cout);
  std::string ctext, stext;
  pid_t spid = -1;
  if (cpid > 0 && await_line(cout, "ready", now_s() + 20, ctext))
    spid = link.spawn(true, {self, "--role", "server", "--pipeline", server, "--T", tbuf}, sin, sout);
  int cst = -1, sst = -1;
  if (cpid > 0) {
    // The client gives up on its own (10 s warm-up, 20 T + 5 s per request); this is the backstop.
    ctext += balance::eval::collect_child(cpid, cout, now_s() + 20 + sc.poses * (20 * T + 6), cst);
    close(cin);
  }
  if (spid > 0) {
    close(sin);  // the server stops when its stdin closes
    stext = balance::eval::collect_child(spid, sout, now_s() + 10, sst);
  }
  // Parse: qualities by request, frames in order.
  std::map<guint64, EncInfo> quality;
  std::istringstream sl(stext), cl(ctext);
  std::string errors;
  for (std::string line; std::getline(sl, line);) {
    guint64 r;
    EncInfo e;
    char reason[64] = "";
    if (std::sscanf(line.c_str(), "quality %" G_GUINT64_FORMAT " %lf %lf %lf %d %63s", &r, &e.quality, &e.alpha,
                    &e.budget, &e.iterations, reason) == 6) {
      e.reason = reason;
      quality[r] = e;
    } else if (line.rfind("error", 0) == 0) {
      errors += line + "; ";
    }
  }
  bool done = false;
  for (std::string line; std::getline(cl, line);) {
    int k;
    FrameRecord rec;
    unsigned long long lost;
    if (std::sscanf(line.c_str(), "frame %d %llu %lf %lf %lf %zu", &k, &rec.request, &rec.latency, &rec.render,
                    &rec.transfer, &rec.bytes) == 6 && k >= 0 && k < static_cast<int>(refs.size())) {
      auto q = quality.find(rec.request);
      if (q != quality.end()) rec.enc = q->second, rec.quality = q->second.quality;
      rec.pose = k;
      Image img;
      img.w = sc.width, img.h = sc.height;
      img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
      const std::string path = frames_dir + "/" + std::to_string(k) + ".rgba";
      std::ifstream f(path, std::ios::binary);
      if (f.read(reinterpret_cast<char *>(img.rgba.data()), static_cast<std::streamsize>(img.rgba.size()))) {
        score(rec, img, refs[k]);
        res.frames.push_back(rec);
      }
      std::remove(path.c_str());
    } else if (std::sscanf(line.c_str(), "lost %llu", &lost) == 1) {
      res.lost_packets = lost;
    } else if (line == "done") {
      done = true;
    } else if (line.rfind("error", 0) == 0) {
      errors += line + "; ";
    }
  }
  g_rmdir(frames_dir.c_str());
  res.requested = done ? sc.poses : static_cast<int>(res.frames.size());
  if (!done) errors += "client did not finish (status " + std::to_string(cst) + "); ";
  if (cpid <= 0 || spid <= 0) errors += "could not start the client/server in the namespaces; ";
  if (res.frames.empty() || !done) {
    res.available = false;
    res.reason = errors.empty() ? "no frame shown" : errors;
  }
  return res;
}

// --- summaries -------------------------------------------------------------------

struct Summary {
  double msssim = NAN, psnr = NAN, sigma = NAN, render = NAN, transfer = NAN, within = NAN, latency = NAN,
         quality = NAN, bytes = NAN;
  int shown = 0, requested = 0;
  unsigned long long lost = 0;
};

Summary summarize(const std::vector<const RunResult *> &runs) {
  Summary s;
  double sum[9] = {0};
  int nq = 0, n = 0, within = 0;
  for (const RunResult *r : runs) {
    s.requested += r->requested;
    s.lost += r->lost_packets;
    for (const FrameRecord &f : r->frames) {
      sum[0] += f.msssim, sum[1] += f.psnr, sum[2] += f.sigma, sum[3] += f.render, sum[4] += f.transfer;
      sum[5] += f.latency, sum[6] += f.bytes;
      if (std::isfinite(f.quality)) sum[7] += f.quality, nq++;
      within += f.latency <= r->latency_target;
      n++;
    }
  }
  s.shown = n;
  if (n == 0) return s;
  s.msssim = sum[0] / n, s.psnr = sum[1] / n, s.sigma = sum[2] / n, s.render = sum[3] / n;
  s.transfer = sum[4] / n, s.latency = sum[5] / n, s.bytes = sum[6] / n;
  // Frames never shown count as outside the target.
  s.within = s.requested ? double(within) / s.requested : NAN;
  if (nq) s.quality = sum[7] / nq;
  return s;
}

double median_of(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Field-wise median of per-repetition summaries (counts are summed).
Summary median_summary(const std::vector<Summary> &reps) {
  if (reps.size() == 1) return reps.front();
  Summary m;
  auto med = [&](double Summary::*f) {
    std::vector<double> v;
    for (const Summary &r : reps) v.push_back(r.*f);
    return median_of(v);
  };
  m.msssim = med(&Summary::msssim), m.psnr = med(&Summary::psnr), m.sigma = med(&Summary::sigma);
  m.render = med(&Summary::render), m.transfer = med(&Summary::transfer), m.within = med(&Summary::within);
  m.latency = med(&Summary::latency), m.quality = med(&Summary::quality), m.bytes = med(&Summary::bytes);
  for (const Summary &r : reps) m.shown += r.shown, m.requested += r.requested, m.lost += r.lost;
  return m;
}

std::string json_string(const std::string &v) {
  std::string o = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) o += ch;
  }
  return o + "\"";
}

// The calibration file: one line per dataset, "NAME FULL_RENDER_SECONDS".
std::map<std::string, double> read_calibration(const std::string &path) {
  std::map<std::string, double> m;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    std::istringstream in(line);
    std::string name;
    double v;
    if (line.empty() || line[0] == '#') continue;
    if (in >> name >> v && std::isfinite(v) && v > 0 && v < 60) m[name] = v;
    else throw std::runtime_error("calibration file " + path + ": bad line '" + line + "'");
  }
  return m;
}

std::string num(double v, int prec = 4) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::vector<Config> configurations(const std::vector<double> &) {
  std::vector<Config> c;
  const char *bwn[] = {"low", "mid", "high"};
  // (a) sampling criteria, adaptive alpha, standard interrupt, middle bandwidth.
  for (const char *s : {"predicted-error", "level-error", "error-gradient", "level-only"}) {
    Config k;
    k.name = std::string("a:") + s, k.group = "a", k.method = "balance", k.sampling = s;
    c.push_back(k);
  }
  // (b) fixed quality 10, 20, 90 against adaptive, three bandwidths.
  for (int b = 0; b < 3; ++b)
    for (int q : {0, 10, 20, 90}) {
      Config k;
      k.name = std::string("b:") + (q ? "q" + std::to_string(q) : "adaptive") + "@" + bwn[b];
      k.group = "b", k.method = "balance", k.quality = q, k.bw = b;
      c.push_back(k);
    }
  // (c) interrupt variants at the middle bandwidth.
  for (const char *i : {"standard", "bias-0.5", "bias-2", "half-time"}) {
    Config k;
    k.name = std::string("c:") + i, k.group = "c", k.method = "balance", k.interrupt = i;
    c.push_back(k);
  }
  // Baselines over the same link.
  for (int b = 0; b < 3; ++b) {
    Config x;
    x.name = std::string("x264@") + bwn[b], x.group = "baseline", x.method = "x264", x.bw = b;
    x.needs_controller = false;
    c.push_back(x);
    Config j = x;
    j.name = std::string("jpeg-q50@") + bwn[b], j.method = "jpeg", j.quality = 50;
    c.push_back(j);
  }
  // Quality against the latency budget (adaptive, middle bandwidth).
  for (double f : {0.5, 2.0}) {
    Config k;
    k.name = "budget:x" + num(f, 1), k.group = "budget", k.method = "balance", k.latency_factor = f;
    c.push_back(k);
  }
  return c;
}

std::string machine() {
  struct utsname u;
  uname(&u);
  std::string cpu = "unknown CPU";
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads, " + u.sysname + " " + u.release;
}

void usage() {
  std::fprintf(stderr,
               "usage: eval-bench [--quick | --scale quick|cpu|paper] [--link shaper|netns|auto] [--out DIR] [--dataset NAME]...\n"
               "                  [--only SUBSTRING[,SUBSTRING...]] [--calibration FILE] [--repeat N] [VOLUME]...\n"
               "  --link shaper|netns|auto: in-process balanceshaper, or tc tbf between two network namespaces\n"
               "  (root); auto (default; --quick: shaper) takes netns where it works.  --only A,B: configurations\n"
               "  whose name contains A or B.  Exit status 77: --link netns asked for but unavailable.\n"
               "  --calibration FILE: full-render times per dataset (T and the bandwidths of the cpu scale follow\n"
               "  from them); read if present, datasets it lacks are measured and added.  --repeat N: the whole\n"
               "  table N times, interleaved; the table shows medians of the per-repetition means.\n"
               "  writes DIR/results.json (per configuration the summary, each repetition and every frame),\n"
               "  DIR/quality-vs-bandwidth.png, DIR/quality-vs-latency.png\n");
}

// --only: configurations whose name contains one of the comma-separated substrings.
bool selected(const std::string &name, const std::string &only) {
  if (only.empty()) return true;
  std::istringstream in(only);
  for (std::string part; std::getline(in, part, ',');)
    if (!part.empty() && name.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  std::string scale_name = "cpu", out = ".", only, link_opt, role, role_pipeline, role_frames, calibration;
  double role_T = 0.1;
  int role_poses = 0, repeats = 1;
  std::vector<std::string> datasets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") scale_name = "quick";
    else if (a == "--scale" && i + 1 < argc) scale_name = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--dataset" && i + 1 < argc) datasets.push_back(argv[++i]);
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else if (a == "--link" && i + 1 < argc) link_opt = argv[++i];
    else if (a == "--calibration" && i + 1 < argc) calibration = argv[++i];
    else if (a == "--repeat" && i + 1 < argc) repeats = std::atoi(argv[++i]);
    // The children of the netns link (not for users).
    else if (a == "--role" && i + 1 < argc) role = argv[++i];
    else if (a == "--pipeline" && i + 1 < argc) role_pipeline = argv[++i];
    else if (a == "--T" && i + 1 < argc) role_T = std::atof(argv[++i]);
    else if (a == "--poses" && i + 1 < argc) role_poses = std::atoi(argv[++i]);
    else if (a == "--frames" && i + 1 < argc) role_frames = argv[++i];
    else if (a == "-h" || a == "--help") return usage(), 0;
    else if (!a.empty() && a[0] == '-') return usage(), 2;
    else datasets.push_back(a);
  }
  if (role == "server") return server_role(role_pipeline, role_T);
  if (role == "client") return client_role(role_pipeline, role_T, role_poses, role_frames);
  if (!role.empty()) return usage(), 2;
  if (repeats < 1 || repeats > 100) return usage(), 2;
  Scale sc;
  if (scale_name == "quick") sc = {"quick", 128, 72, 32, 3, 0.0, {"supernova"}};
  else if (scale_name == "cpu") sc = {"cpu", 256, 150, 64, 20, 0.0, {"supernova", "marschner-lobb", "rayleigh-taylor"}};
  else if (scale_name == "paper") sc = {"paper", 1024, 600, 128, 20, 0.150, {"supernova", "marschner-lobb", "rayleigh-taylor"}};
  else return usage(), 2;
  if (!datasets.empty()) sc.datasets = datasets;
  // The quick mode (CI) stays on the in-process shaper unless netns is asked for.
  if (link_opt.empty()) link_opt = sc.name == "quick" ? "shaper" : "auto";
  if (link_opt != "shaper" && link_opt != "netns" && link_opt != "auto") return usage(), 2;

  std::unique_ptr<balance::eval::NetnsLink> netns;
  std::string link_desc = "balanceshaper (in-process)";
  if (link_opt != "shaper") {
    std::string why;
    netns = balance::eval::NetnsLink::create(why);
    if (!netns && link_opt == "netns") {
      std::fprintf(stderr, "eval-bench: --link netns unavailable: %s\n", why.c_str());
      return 77;  // meson's "skipped"
    }
    if (netns)
      link_desc = std::string("netns (veth ") + balance::eval::NetnsLink::kServerAddress + " -> " +
                  balance::eval::NetnsLink::kClientAddress + ", RTP/UDP, tc tbf at each bandwidth)";
    else
      link_desc = "balanceshaper (in-process; kernel shaping unavailable: " + why + ")";
  }
  char self[4096];
  const ssize_t self_n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (netns && self_n <= 0) {
    std::fprintf(stderr, "eval-bench: cannot find its own executable for the netns children\n");
    return 1;
  }
  const std::string self_path = self_n > 0 ? std::string(self, static_cast<size_t>(self_n)) : "";

  const bool controller = has_controller();
  const double paper_bpp[3] = {2e6 * 0.15 / (1024 * 600), 16e6 * 0.15 / (1024 * 600), 64e6 * 0.15 / (1024 * 600)};
  const std::vector<Config> configs = configurations({});
  std::vector<RunResult> results;
  std::map<std::string, double> latency_of, full_of;
  std::map<std::string, std::vector<double>> bws_of;
  std::map<std::string, std::vector<Image>> refs_of;
  std::map<std::string, double> measured_of;
  std::map<std::string, double> calib;
  if (!calibration.empty()) {
    try {
      calib = read_calibration(calibration);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "eval-bench: %s\n", e.what());
      return 2;
    }
  }
  const double t_start = now_s();
  std::printf("eval-bench: scale %s, %dx%d, link %s, controller %s, %d repetition%s\n", sc.name.c_str(), sc.width,
              sc.height, link_desc.c_str(), controller ? "available" : "NOT available", repeats,
              repeats == 1 ? "" : "s (medians of the per-repetition means)");
  for (const std::string &ds : sc.datasets) {
    std::vector<Image> &refs = refs_of[ds];
    double measured = 0;
    std::string err;
    if (!render_references(ds, sc, refs, measured, err)) {
      std::fprintf(stderr, "eval-bench: references for %s failed: %s\n", ds.c_str(), err.c_str());
      return 1;
    }
    // The calibration: this run's full-render time, or the one in --calibration
    // (so that runs on a machine under changing load share T and the bandwidths).
    measured_of[ds] = measured;
    const bool from_file = calib.count(ds) > 0;
    const double full = from_file ? calib[ds] : measured;
    // Paper: 150 ms against a full render of ~128 ms; never below 40 ms here (the
    // per-iteration overhead of the pipeline would dominate).
    const double T = sc.latency_s > 0 ? sc.latency_s : std::max(0.040, full * 150.0 / 128.0);
    std::vector<double> bws;
    for (double bpp : paper_bpp)
      bws.push_back(sc.name == "paper" ? bpp * 1024 * 600 / 0.15 : bpp * sc.width * sc.height / T);
    latency_of[ds] = T, full_of[ds] = full, bws_of[ds] = bws;
    std::printf("dataset %s: full render %.1f ms (%s), latency target %.1f ms, bandwidths %.0f / %.0f / %.0f B/s\n",
                ds.c_str(), full * 1000,
                from_file ? ("from " + calibration + "; measured now " + num(measured * 1000, 1) + " ms").c_str()
                          : "measured",
                T * 1000, bws[0], bws[1], bws[2]);
    std::fflush(stdout);
  }
  if (!calibration.empty()) {
    // Datasets the file did not have are added with this run's measurement.
    bool added = false;
    for (const std::string &ds : sc.datasets)
      if (!calib.count(ds)) calib[ds] = measured_of[ds], added = true;
    if (added) {
      std::ofstream f(calibration);
      f << "# eval-bench calibration: dataset, full level-7 render time in seconds (" << sc.width << "x"
        << sc.height << ")\n";
      for (const auto &kv : calib) f << kv.first << " " << num(kv.second, 6) << "\n";
      std::printf("calibration written to %s\n", calibration.c_str());
    }
  }
  // Repetitions run the whole table again, so that every configuration sees the
  // machine's load of its repetition (interleaved, not one configuration N times).
  for (int rep = 0; rep < repeats; ++rep) {
    if (repeats > 1) std::printf("repetition %d of %d\n", rep + 1, repeats);
    for (const std::string &ds : sc.datasets) {
      const double T = latency_of[ds];
      const std::vector<double> &bws = bws_of[ds];
      const std::vector<Image> &refs = refs_of[ds];
      for (const Config &c : configs) {
        if (!selected(c.name, only)) continue;
        results.push_back(netns ? run_config_netns(c, ds, sc, T, bws[c.bw], refs, controller, *netns, self_path)
                                : run_config(c, ds, sc, T, bws[c.bw], refs, controller));
        results.back().repetition = rep;
        const RunResult &r = results.back();
        std::printf("  %-14s %-22s %s%s\n", ds.c_str(), c.name.c_str(),
                    r.available ? (std::to_string(r.frames.size()) + "/" + std::to_string(r.requested) + " shown").c_str()
                                : ("unavailable: " + r.reason).c_str(),
                    netns ? (", " + std::to_string(r.lost_packets) + " RTP packets lost; tc " + netns->qdisc()).c_str()
                          : "");
        std::fflush(stdout);
      }
    }
  }
  const std::vector<Image> &fig1_refs = refs_of[sc.datasets.front()];
  // Fig. 1: one frame of b:adaptive@mid (first dataset, pose 1), in this process
  // without a link (the controller gets no feedback from either link).
  balance::eval::Fig1Result fig1;
  const bool want_fig1 = selected("fig1", only) || only.empty();
  if (want_fig1 && controller) {
    const std::string &ds = sc.datasets.front();
    const int k = sc.poses > 1 ? 1 : 0;
    Config c;
    c.method = "balance", c.bw = 1;
    const PipelineParts pp = pipeline_parts(c, ds, sc, latency_of[ds], bws_of[ds][1], "");
    fig1 = balance::eval::record_fig1(pp.server + " ! fakesink sync=false", latency_of[ds], pose_azimuth(k),
                                      fig1_refs[k].rgba.data(), sc.width, sc.height);
  }
  const double elapsed = now_s() - t_start;

  // Tables (averaged over datasets) and JSON.
  std::ostringstream js;
  js << "{\n  \"scale\": \"" << sc.name << "\", \"width\": " << sc.width << ", \"height\": " << sc.height
     << ",\n  \"link\": \"" << (netns ? "netns" : "balanceshaper") << "\", \"controller\": " << (controller ? "true" : "false")
     << ",\n  \"machine\": \"" << machine() << "\", \"seconds\": " << num(elapsed, 1) << ",\n  \"datasets\": [";
  for (size_t i = 0; i < sc.datasets.size(); ++i) {
    const std::string &ds = sc.datasets[i];
    js << (i ? ", " : "") << "{\"name\": \"" << ds << "\", \"full_render_s\": " << num(full_of[ds])
       << ", \"measured_full_render_s\": " << num(measured_of[ds]) << ", \"calibration\": \""
       << (calibration.empty() || measured_of[ds] == full_of[ds] ? "measured" : "file") << "\""
       << ", \"latency_target_s\": " << num(latency_of[ds]) << ", \"bandwidths\": [" << num(bws_of[ds][0], 0) << ", "
       << num(bws_of[ds][1], 0) << ", " << num(bws_of[ds][2], 0) << "]}";
  }
  js << "],\n  \"configurations\": [\n";
  std::printf("\n%-22s %7s %7s %7s %8s %8s %7s %8s %6s %8s %5s%s\n", "configuration", "MS-SSIM", "PSNR", "sigma_r",
              "render s", "trans. s", "in tgt", "lat. s", "qual.", "bytes", "shown",
              repeats > 1 ? "   MS-SSIM min..max" : "");
  std::map<std::string, Summary> sums;
  bool first_entry = true;
  for (size_t ci = 0; ci < configs.size(); ++ci) {
    const Config &c = configs[ci];
    std::vector<const RunResult *> runs;
    bool available = true;
    std::string reason;
    for (const RunResult &r : results)
      if (r.config == c.name) {
        if (r.available) runs.push_back(&r);
        else available = false, reason = r.reason;
      }
    if (runs.empty() && available) continue;  // not run (--only)
    // Per repetition the mean over datasets and poses; the table shows the median.
    std::vector<Summary> per_rep;
    double lo = INFINITY, hi = -INFINITY;
    for (int rep = 0; rep < repeats; ++rep) {
      std::vector<const RunResult *> these;
      for (const RunResult *r : runs)
        if (r->repetition == rep) these.push_back(r);
      if (these.empty()) continue;
      per_rep.push_back(summarize(these));
      lo = std::min(lo, per_rep.back().msssim), hi = std::max(hi, per_rep.back().msssim);
    }
    const Summary s = per_rep.empty() ? Summary{} : median_summary(per_rep);
    sums[c.name] = s;
    if (available)
      std::printf("%-22s %7.4f %7.2f %7.3f %8.4f %8.4f %6.1f%% %8.4f %6.1f %8.0f %2d/%-2d%s\n", c.name.c_str(), s.msssim,
                  s.psnr, s.sigma, s.render, s.transfer, 100 * s.within, s.latency, s.quality, s.bytes, s.shown,
                  s.requested, repeats > 1 ? ("   " + num(lo) + ".." + num(hi)).c_str() : "");
    else
      std::printf("%-22s unavailable: %s\n", c.name.c_str(), reason.c_str());
    js << (first_entry ? "" : ",\n") << "    {\"name\": \"" << c.name << "\", \"group\": \"" << c.group << "\", \"method\": \"" << c.method
       << "\", \"bandwidth_index\": " << c.bw << ", \"quality_setting\": " << c.quality << ", \"latency_factor\": "
       << num(c.latency_factor, 2) << ", \"available\": " << (available ? "true" : "false");
    if (!available) js << ", \"reason\": \"" << reason << "\"";
    js << ", \"ms_ssim\": " << num(s.msssim) << ", \"psnr\": " << num(s.psnr) << ", \"sigma_r\": " << num(s.sigma)
       << ", \"render_s\": " << num(s.render) << ", \"transfer_s\": " << num(s.transfer)
       << ", \"within_target\": " << num(s.within) << ", \"latency_s\": " << num(s.latency)
       << ", \"quality\": " << num(s.quality, 1) << ", \"bytes\": " << num(s.bytes, 0) << ", \"shown\": " << s.shown
       << ", \"requested\": " << s.requested << ", \"packets_lost\": " << s.lost;
    js << ", \"repetitions\": [";
    for (size_t i = 0; i < per_rep.size(); ++i)
      js << (i ? ", " : "") << "{\"ms_ssim\": " << num(per_rep[i].msssim) << ", \"psnr\": " << num(per_rep[i].psnr)
         << ", \"within_target\": " << num(per_rep[i].within) << ", \"latency_s\": " << num(per_rep[i].latency)
         << ", \"bytes\": " << num(per_rep[i].bytes, 0) << "}";
    js << "], \"frames\": [";
    bool first_frame = true;
    for (const RunResult *r : runs)
      for (const FrameRecord &f : r->frames) {
        js << (first_frame ? "" : ", ") << "{\"dataset\": " << json_string(r->dataset)
           << ", \"repetition\": " << r->repetition << ", \"pose\": " << f.pose << ", \"latency_s\": "
           << num(f.latency) << ", \"render_s\": " << num(f.render) << ", \"transfer_s\": " << num(f.transfer)
           << ", \"bytes\": " << f.bytes << ", \"ms_ssim\": " << num(f.msssim) << ", \"psnr\": " << num(f.psnr)
           << ", \"sigma_r\": " << num(f.sigma) << ", \"alpha\": " << num(f.enc.alpha)
           << ", \"budget_bytes\": " << num(f.enc.budget, 0) << ", \"iterations\": " << f.enc.iterations
           << ", \"stop_reason\": " << json_string(f.enc.reason) << "}";
        first_frame = false;
      }
    js << "]}";
    first_entry = false;
  }
  js << "\n  ],\n  \"fig1\": {\"dataset\": \"" << sc.datasets.front() << "\", \"request\": " << fig1.request
     << ", \"sent_iteration\": " << fig1.sent_iteration << ", \"stop_reason\": \"" << fig1.stop_reason
     << "\", \"error\": \"" << fig1.error << "\", \"iterations\": [";
  for (size_t i = 0; i < fig1.iterations.size(); ++i) {
    const balance::eval::Fig1Iteration &it = fig1.iterations[i];
    js << (i ? ", " : "") << "{\"iteration\": " << it.iteration << ", \"decision\": \"" << it.decision
       << "\", \"predicted_now\": " << num(it.predicted_now) << ", \"predicted_next\": " << num(it.predicted_next)
       << ", \"alpha\": " << num(it.alpha) << ", \"alpha_next\": " << num(it.alpha_next)
       << ", \"measured_now\": " << num(it.measured_now) << ", \"measured_next\": " << num(it.measured_next)
       << ", \"unquantized\": " << num(it.unquantized) << "}";
  }
  js << "]}\n}\n";
  std::ofstream(out + "/results.json") << js.str();

  // Plots: MS-SSIM against the bandwidth index (log2 of the paper's MB/s), per
  // method; MS-SSIM against the latency budget (adaptive, middle bandwidth).
  using balance::eval::Series;
  const double mbs[3] = {2, 16, 64};
  std::vector<Series> bw_series = {{"adaptive", 0xd62728, {}}, {"q10", 0x1f77b4, {}}, {"q20", 0x2ca02c, {}},
                                   {"q90", 0x9467bd, {}},      {"x264", 0xff7f0e, {}}, {"jpeg-q50", 0x7f7f7f, {}}};
  const char *bwn[] = {"low", "mid", "high"};
  for (int b = 0; b < 3; ++b) {
    auto add = [&](int i, const std::string &n) { bw_series[i].xy.push_back({mbs[b], sums[n].msssim}); };
    add(0, std::string("b:adaptive@") + bwn[b]), add(1, std::string("b:q10@") + bwn[b]);
    add(2, std::string("b:q20@") + bwn[b]), add(3, std::string("b:q90@") + bwn[b]);
    add(4, std::string("x264@") + bwn[b]), add(5, std::string("jpeg-q50@") + bwn[b]);
  }
  std::vector<Series> lat = {{"adaptive@mid", 0xd62728,
                              {{0.5, sums["budget:x0.5"].msssim}, {1.0, sums["b:adaptive@mid"].msssim},
                               {2.0, sums["budget:x2.0"].msssim}}}};
  try {
    std::printf("\nplot quality-vs-bandwidth.png (MS-SSIM vs paper MB/s): %s\n",
                balance::eval::write_plot(out + "/quality-vs-bandwidth.png", bw_series, true).c_str());
    std::printf("plot quality-vs-latency.png (MS-SSIM vs latency budget / target): %s\n",
                balance::eval::write_plot(out + "/quality-vs-latency.png", lat, true).c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "eval-bench: %s\n", e.what());
    return 1;
  }
  if (want_fig1 && controller) {
    std::printf("\nFig. 1 (%s, b:adaptive@mid, request %llu): sent iteration %d (%s)%s%s\n",
                sc.datasets.front().c_str(), fig1.request, fig1.sent_iteration, fig1.stop_reason.c_str(),
                fig1.error.empty() ? "" : ", ", fig1.error.c_str());
    std::printf("%4s %-14s %9s %9s %7s %7s %9s %9s %9s\n", "it.", "decision", "pred.now", "pred.next", "alpha",
                "alpha->", "meas.now", "meas.next", "unquant.");
    for (const balance::eval::Fig1Iteration &it : fig1.iterations)
      std::printf("%4u %-14s %9.4f %9.4f %7.3f %7.3f %9.4f %9.4f %9.4f\n", it.iteration, it.decision.c_str(),
                  it.predicted_now, it.predicted_next, it.alpha, it.alpha_next, it.measured_now, it.measured_next,
                  it.unquantized);
    if (!fig1.iterations.empty()) {
      try {
        std::printf("plot fig1-errors.png (error vs iteration): %s\n",
                    balance::eval::write_fig1(out + "/fig1-errors.png", fig1).c_str());
      } catch (const std::exception &e) {
        std::fprintf(stderr, "eval-bench: %s\n", e.what());
        return 1;
      }
    }
  }
  std::printf("total %.1f s; JSON in %s/results.json\n", elapsed, out.c_str());
  return 0;
}
