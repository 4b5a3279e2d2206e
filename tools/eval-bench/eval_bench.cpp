// eval-bench: the paper's Table 5 (Frey, Sadlo, Ertl) on a shaped link, against
// volraysrc + x264enc and volraysrc + jpegenc.  docs/results.md shows its output.
//
// Per dataset and configuration one live pipeline runs in this process:
//   volraysrc (live) -> encoder -> balanceshaper (the link) -> decoder -> appsink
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
// smoke test for CI.  The link is balanceshaper (rate = the bandwidth; kernel
// traffic shaping between network namespaces is not implemented here); the
// encoder's bandwidth estimate starts at that rate because an in-process link
// gives no network feedback.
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

#include <sys/utsname.h>

#include "codec/encoder.h"
#include "codec/metrics/image_metrics.h"
#include "gst/gstvolraymeta.h"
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

struct FrameRecord {
  double latency = 0, render = 0, transfer = 0, psnr = 0, msssim = 0, sigma = 0, quality = NAN;
  size_t bytes = 0;
};

struct RunResult {
  std::string config, dataset;
  bool available = true;
  std::string reason;
  int requested = 0;
  std::vector<FrameRecord> frames;
  double bandwidth = 0, latency_target = 0;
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
  std::map<guint64, double> quality;  // request -> quality from balanceenc's message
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

GstBusSyncReply bus_sync(GstBus *, GstMessage *msg, gpointer data) {
  auto *p = static_cast<Probes *>(data);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
    const GstStructure *s = gst_message_get_structure(msg);
    guint64 req;
    double q;
    gboolean repeat = FALSE;
    if (s && gst_structure_has_name(s, "balanceenc-frame") && gst_structure_get_uint64(s, "request-id", &req) &&
        gst_structure_get_double(s, "quality", &q)) {
      gst_structure_get_boolean(s, "repeat", &repeat);
      if (!repeat) {
        std::lock_guard<std::mutex> g(p->lock);
        p->quality[req] = q;
      }
    }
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

RunResult run_config(const Config &cfg, const std::string &dataset, const Scale &sc, double latency_s,
                     double bandwidth, const std::vector<Image> &refs, bool controller) {
  RunResult res;
  res.config = cfg.name, res.dataset = dataset, res.bandwidth = bandwidth;
  const double T = latency_s * cfg.latency_factor;
  res.latency_target = T;
  const int T_ms = std::max(1, static_cast<int>(std::lround(T * 1000)));
  if (cfg.needs_controller && !controller) {
    res.available = false;
    res.reason = "balanceenc has no controller properties (latency, iteration-time, bandwidth, sampling, interrupt)";
    return res;
  }
  std::ostringstream d;
  // Frames come per request (repeats are dropped); the caps rate, four per latency
  // target, bounds how long a request waits for volraysrc to pick it up (T / 4).
  d << "volraysrc name=src is-live=true azimuth=" << pose_azimuth(0) - 12 << " " << source_desc(dataset, sc);
  const std::string raw = " ! video/x-raw,format=RGBA,width=" + std::to_string(sc.width) +
                          ",height=" + std::to_string(sc.height) + ",framerate=4000/" + std::to_string(T_ms);
  const std::string link = " ! balanceshaper name=link rate=" + std::to_string(static_cast<guint64>(bandwidth));
  const std::string sink = " ! videoconvert ! video/x-raw,format=RGBA ! appsink name=sink sync=false";
  // The baselines render in volraysrc's own budget mode: half the latency target,
  // the other half is left for the transfer.
  const int budget_ms = std::max(1, T_ms / 2);
  if (cfg.method == "balance") {
    d << raw << " ! balanceenc name=enc quality=" << cfg.quality << " latency=" << T_ms
      << " iteration-time=" << T * 1000 / 15 << " bandwidth=" << bandwidth << " sampling=" << cfg.sampling
      << " interrupt=" << cfg.interrupt << link << " ! balancedec" << sink;
  } else if (cfg.method == "x264") {
    const int kbps = std::max(1, static_cast<int>(bandwidth * 8 / 1000));
    d << " frame-time=" << budget_ms << raw << " ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast bitrate="
      << kbps << " key-int-max=60 ! h264parse" << link << " ! avdec_h264 max-threads=1" << sink;
  } else {
    d << " frame-time=" << budget_ms << raw << " ! videoconvert ! jpegenc quality=" << cfg.quality << link << " ! jpegdec" << sink;
  }
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(d.str().c_str(), &e);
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
  // Waits for the first frame of a request newer than the last one shown.
  auto await_frame = [&](double deadline, Image &img, FrameRecord &rec, double &shown_at) -> bool {
    while (now_s() < deadline) {
      GstSample *s = gst_app_sink_try_pull_sample(app, 20 * GST_MSECOND);
      if (!s) continue;
      const double t = now_s();
      GstClockTime pts;
      const bool ok = sample_to_image(s, img, &pts);
      gst_sample_unref(s);
      if (!ok) continue;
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
      auto q = probes.quality.find(last_shown);
      if (q != probes.quality.end()) rec.quality = q->second;
      shown_at = t;
      return true;
    }
    return false;
  };

  Image img;
  FrameRecord warm;
  double shown = now_s();
  // Warm-up request (pose -1): start-up (EGL, caps, first key frame) is not measured.
  if (!await_frame(now_s() + 10.0, img, warm, shown)) {
    res.available = false;
    res.reason = "no frame shown: " + bus_error(pipe);
  }
  double last_request = shown - T;
  for (int k = 0; k < sc.poses && res.available; ++k) {
    const double at = std::max(last_request + T, shown);
    while (now_s() < at) std::this_thread::sleep_for(std::chrono::microseconds(500));
    last_request = now_s();
    g_object_set(src, "azimuth", pose_azimuth(k), nullptr);
    res.requested++;
    FrameRecord rec;
    if (!await_frame(last_request + 20 * T + 5.0, img, rec, shown)) continue;  // never shown
    rec.latency = shown - last_request;
    score(rec, img, refs[k]);
    res.frames.push_back(rec);
  }
  if (res.available && res.frames.empty()) {
    res.available = false;
    res.reason = "no frame shown after the warm-up: " + bus_error(pipe);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(app);
  gst_object_unref(lnk);
  gst_object_unref(src);
  gst_object_unref(pipe);
  return res;
}

// --- summaries -------------------------------------------------------------------

struct Summary {
  double msssim = NAN, psnr = NAN, sigma = NAN, render = NAN, transfer = NAN, within = NAN, latency = NAN,
         quality = NAN, bytes = NAN;
  int shown = 0, requested = 0;
};

Summary summarize(const std::vector<const RunResult *> &runs) {
  Summary s;
  double sum[9] = {0};
  int nq = 0, n = 0, within = 0;
  for (const RunResult *r : runs) {
    s.requested += r->requested;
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
               "usage: eval-bench [--quick | --scale quick|cpu|paper] [--out DIR] [--dataset NAME]... [--only SUBSTRING] [VOLUME]...\n"
               "  writes DIR/results.json, DIR/quality-vs-bandwidth.png, DIR/quality-vs-latency.png\n");
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  std::string scale_name = "cpu", out = ".", only;
  std::vector<std::string> datasets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") scale_name = "quick";
    else if (a == "--scale" && i + 1 < argc) scale_name = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--dataset" && i + 1 < argc) datasets.push_back(argv[++i]);
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else if (a == "-h" || a == "--help") return usage(), 0;
    else if (!a.empty() && a[0] == '-') return usage(), 2;
    else datasets.push_back(a);
  }
  Scale sc;
  if (scale_name == "quick") sc = {"quick", 128, 72, 32, 3, 0.0, {"supernova"}};
  else if (scale_name == "cpu") sc = {"cpu", 256, 150, 64, 20, 0.0, {"supernova", "marschner-lobb", "rayleigh-taylor"}};
  else if (scale_name == "paper") sc = {"paper", 1024, 600, 128, 20, 0.150, {"supernova", "marschner-lobb", "rayleigh-taylor"}};
  else return usage(), 2;
  if (!datasets.empty()) sc.datasets = datasets;

  const bool controller = has_controller();
  const double paper_bpp[3] = {2e6 * 0.15 / (1024 * 600), 16e6 * 0.15 / (1024 * 600), 64e6 * 0.15 / (1024 * 600)};
  const std::vector<Config> configs = configurations({});
  std::vector<RunResult> results;
  std::map<std::string, double> latency_of, full_of;
  std::map<std::string, std::vector<double>> bws_of;
  const double t_start = now_s();
  std::printf("eval-bench: scale %s, %dx%d, link balanceshaper (in-process; kernel shaping not used), controller %s\n",
              sc.name.c_str(), sc.width, sc.height, controller ? "available" : "NOT available");
  for (const std::string &ds : sc.datasets) {
    std::vector<Image> refs;
    double full = 0;
    std::string err;
    if (!render_references(ds, sc, refs, full, err)) {
      std::fprintf(stderr, "eval-bench: references for %s failed: %s\n", ds.c_str(), err.c_str());
      return 1;
    }
    // Paper: 150 ms against a full render of ~128 ms; never below 40 ms here (the
    // per-iteration overhead of the pipeline would dominate).
    const double T = sc.latency_s > 0 ? sc.latency_s : std::max(0.040, full * 150.0 / 128.0);
    std::vector<double> bws;
    for (double bpp : paper_bpp)
      bws.push_back(sc.name == "paper" ? bpp * 1024 * 600 / 0.15 : bpp * sc.width * sc.height / T);
    latency_of[ds] = T, full_of[ds] = full, bws_of[ds] = bws;
    std::printf("dataset %s: full render %.1f ms, latency target %.1f ms, bandwidths %.0f / %.0f / %.0f B/s\n",
                ds.c_str(), full * 1000, T * 1000, bws[0], bws[1], bws[2]);
    std::fflush(stdout);
    for (const Config &c : configs) {
      if (!only.empty() && c.name.find(only) == std::string::npos) continue;
      results.push_back(run_config(c, ds, sc, T, bws[c.bw], refs, controller));
      const RunResult &r = results.back();
      std::printf("  %-22s %s\n", c.name.c_str(),
                  r.available ? (std::to_string(r.frames.size()) + "/" + std::to_string(r.requested) + " shown").c_str()
                              : ("unavailable: " + r.reason).c_str());
      std::fflush(stdout);
    }
  }
  const double elapsed = now_s() - t_start;

  // Tables (averaged over datasets) and JSON.
  std::ostringstream js;
  js << "{\n  \"scale\": \"" << sc.name << "\", \"width\": " << sc.width << ", \"height\": " << sc.height
     << ",\n  \"link\": \"balanceshaper\", \"controller\": " << (controller ? "true" : "false")
     << ",\n  \"machine\": \"" << machine() << "\", \"seconds\": " << num(elapsed, 1) << ",\n  \"datasets\": [";
  for (size_t i = 0; i < sc.datasets.size(); ++i) {
    const std::string &ds = sc.datasets[i];
    js << (i ? ", " : "") << "{\"name\": \"" << ds << "\", \"full_render_s\": " << num(full_of[ds])
       << ", \"latency_target_s\": " << num(latency_of[ds]) << ", \"bandwidths\": [" << num(bws_of[ds][0], 0) << ", "
       << num(bws_of[ds][1], 0) << ", " << num(bws_of[ds][2], 0) << "]}";
  }
  js << "],\n  \"configurations\": [\n";
  std::printf("\n%-22s %7s %7s %7s %8s %8s %7s %8s %6s %8s %5s\n", "configuration", "MS-SSIM", "PSNR", "sigma_r",
              "render s", "trans. s", "in tgt", "lat. s", "qual.", "bytes", "shown");
  std::map<std::string, Summary> sums;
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
    const Summary s = summarize(runs);
    sums[c.name] = s;
    if (available)
      std::printf("%-22s %7.4f %7.2f %7.3f %8.4f %8.4f %6.1f%% %8.4f %6.1f %8.0f %2d/%-2d\n", c.name.c_str(), s.msssim,
                  s.psnr, s.sigma, s.render, s.transfer, 100 * s.within, s.latency, s.quality, s.bytes, s.shown,
                  s.requested);
    else
      std::printf("%-22s unavailable: %s\n", c.name.c_str(), reason.c_str());
    js << "    {\"name\": \"" << c.name << "\", \"group\": \"" << c.group << "\", \"method\": \"" << c.method
       << "\", \"bandwidth_index\": " << c.bw << ", \"quality_setting\": " << c.quality << ", \"latency_factor\": "
       << num(c.latency_factor, 2) << ", \"available\": " << (available ? "true" : "false");
    if (!available) js << ", \"reason\": \"" << reason << "\"";
    js << ", \"ms_ssim\": " << num(s.msssim) << ", \"psnr\": " << num(s.psnr) << ", \"sigma_r\": " << num(s.sigma)
       << ", \"render_s\": " << num(s.render) << ", \"transfer_s\": " << num(s.transfer)
       << ", \"within_target\": " << num(s.within) << ", \"latency_s\": " << num(s.latency)
       << ", \"quality\": " << num(s.quality, 1) << ", \"bytes\": " << num(s.bytes, 0) << ", \"shown\": " << s.shown
       << ", \"requested\": " << s.requested << "}" << (ci + 1 < configs.size() ? "," : "") << "\n";
  }
  js << "  ]\n}\n";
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
  std::printf("total %.1f s; JSON in %s/results.json\n", elapsed, out.c_str());
  return 0;
}
