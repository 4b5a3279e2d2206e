// SPDX-License-Identifier: LGPL-2.1-or-later
// scale-bench: the method at several frame sizes, two benchmarks
// (not tests: they time real rendering on whatever machine runs them).
//
//   scale-bench refine   [--sizes 256x150,512x300,1024x600,1920x1080] [--budget-factor 2.5]
//                        [--datasets a,b,c] [--volume FILE]... [--out DIR]
//     Per size and volume: the direct level-7 render (volraysrc frame-time=0)
//     and its render time T_full; then one frame steered by balanceenc with a
//     latency budget of budget-factor x T_full and a link far wider than the
//     frame needs (20 bytes per pixel over the budget), decoded by balancedec,
//     against the direct render in PSNR.  A controller that works keeps
//     refining while the budget lasts: the target is >= 40 dB.
//
//   scale-bench overhead [--sizes 256x150,512x300,1024x600] [--dataset NAME | --volume FILE]
//                        [--seconds 8] [--latency-factor 1.17 | --latency-ms T] [--out DIR]
//     Per size: a live session along tests/data/orbit.cam (volraysrc is-live,
//     a camera path) steered by balanceenc with latency T = latency-factor x
//     T_full (or T itself: the same T for runs compared side by side, which a
//     measured T_full varies), iteration-time T / 15, bandwidth 3.9 bytes per pixel per frame
//     (the cpu scale's middle bandwidth).  From the balanceenc-iteration
//     messages, the mean time per iteration of each part (render, resolve,
//     output buffer, hand-off, sigma update, size probes, decision, plan
//     event, the source's wait for the plan); from the balanceenc-frame
//     messages the overhead share of a frame, median over the steered frames
//     after the first of (elapsed - render time) / elapsed.
//
// Both print a markdown table and write DIR/scale-<mode>.json (the series for
// tools/plots/plot_results.py).  GST_PLUGIN_PATH must point at the plugin.
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <glib/gstdio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "codec/metrics/image_metrics.h"
#include "control/quantile.h"
#include "gst/gstvolraymeta.h"
#include "tools/common/cli.h"
#include "tools/common/json_writer.h"
#include "tools/common/plugin_find.h"

namespace {

using balance::split_list;

struct Size {
  std::string name;
  int w = 0, h = 0;
};

struct Source {
  std::string name, props;  // volraysrc properties selecting it
};

double median(std::vector<double> v) { return balance::finite_median(std::move(v)); }

double mean(const std::vector<double> &v) {
  double s = 0.0;
  size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : NAN;
}

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> rgba;
  double render_s = 0.0;  // GstVolrayMeta total_render_time when present
};

// Runs `launch` (its sink named "out") until `frames` buffers arrived or EOS or
// an error; collects element messages.
struct RunOutput {
  std::vector<Image> images;
  std::vector<GstStructure *> messages;
  std::string error;
  ~RunOutput() {
    for (GstStructure *s : messages) gst_structure_free(s);
  }
};

void run_pipeline(const std::string &launch, size_t frames, double timeout_s, RunOutput &out) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  if (!pipe) {
    out.error = err ? err->message : "cannot build the pipeline";
    if (err) g_error_free(err);
    return;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "out");
  GstBus *bus = gst_element_get_bus(pipe);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  const gint64 deadline = g_get_monotonic_time() + static_cast<gint64>(timeout_s * 1e6);
  bool done = false;
  while (!done && g_get_monotonic_time() < deadline) {
    while (GstMessage *m = gst_bus_pop(bus)) {
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError *e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        out.error = e ? e->message : "error";
        if (e) g_error_free(e);
        done = true;
      } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS) {
        done = true;
      } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT && gst_message_get_structure(m)) {
        out.messages.push_back(gst_structure_copy(gst_message_get_structure(m)));
      }
      gst_message_unref(m);
    }
    if (done) break;
    if (sink && GST_IS_APP_SINK(sink)) {
      GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 20 * GST_MSECOND);
      if (s) {
        GstBuffer *b = gst_sample_get_buffer(s);
        GstVideoInfo info;
        if (gst_video_info_from_caps(&info, gst_sample_get_caps(s))) {
          GstVideoFrame f;
          if (gst_video_frame_map(&f, &info, b, GST_MAP_READ)) {
            Image img;
            img.w = GST_VIDEO_INFO_WIDTH(&info);
            img.h = GST_VIDEO_INFO_HEIGHT(&info);
            img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
            for (int y = 0; y < img.h; ++y)
              std::copy_n(static_cast<const uint8_t *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) +
                              static_cast<size_t>(y) * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0),
                          static_cast<size_t>(img.w) * 4, img.rgba.data() + static_cast<size_t>(y) * img.w * 4);
            gst_video_frame_unmap(&f);
            if (GstVolrayMeta *m = gst_buffer_get_volray_meta(b)) img.render_s = m->total_render_time / 1e9;
            out.images.push_back(std::move(img));
          }
        }
        gst_sample_unref(s);
        if (out.images.size() >= frames) done = true;
      }
    } else {
      g_usleep(20000);
    }
  }
  if (!done && out.error.empty() && frames > 0 && out.images.size() < frames) out.error = "timed out";
  // The bus flushes when the pipeline goes to NULL: read what is left first.
  gst_element_set_state(pipe, GST_STATE_PAUSED);
  while (GstMessage *m = gst_bus_pop(bus)) {
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT && gst_message_get_structure(m))
      out.messages.push_back(gst_structure_copy(gst_message_get_structure(m)));
    gst_message_unref(m);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  if (sink) gst_object_unref(sink);
  gst_object_unref(pipe);
}

double field(const GstStructure *s, const char *name) {
  double v = NAN;
  gst_structure_get_double(s, name, &v);
  return v;
}

std::string caps(const Size &sz, const char *extra = "") {
  return "video/x-raw,format=RGBA,width=" + std::to_string(sz.w) + ",height=" + std::to_string(sz.h) + extra;
}

struct Direct {
  Image image;
  double seconds = NAN;
  std::string error;
};

// The direct level-7 render and its render time (the median of three renders).
Direct direct_render(const Source &src, const Size &sz, const std::string &pose) {
  Direct d;
  RunOutput o;
  run_pipeline("volraysrc " + src.props + " " + pose + " frame-time=0 num-buffers=3 ! " + caps(sz) +
                   " ! appsink name=out sync=false",
               3, 600.0, o);
  if (!o.error.empty() || o.images.empty()) {
    d.error = o.error.empty() ? "no frame" : o.error;
    return d;
  }
  // The first buffer renders; the others repeat it (their meta says the same).
  std::vector<double> t;
  for (const Image &i : o.images) t.push_back(i.render_s);
  d.seconds = median(t);
  d.image = o.images.front();
  return d;
}

// A figure through tools/plots/plot_results.py series (where /usr/bin/python3
// has matplotlib; the JSON is written either way).
struct Series {
  std::string label;
  std::vector<double> x, y;
};

void plot_series(const std::string &path_stem, const std::string &title, const std::string &xlabel,
                 const std::string &ylabel, bool logx, const std::vector<Series> &series, bool logy = false) {
  std::ostringstream text;
  balance::JsonWriter j(text, 0);
  j.begin_object().key("title").value(title).key("xlabel").value(xlabel).key("ylabel").value(ylabel).key("logx").value(
      logx);
  j.key("logy").value(logy);
  j.key("series").begin_array();
  for (const Series &s : series) {
    j.begin_object().key("label").value(s.label).key("x").begin_array();
    for (double v : s.x) j.value(v);
    j.end_array().key("y").begin_array();
    for (double v : s.y) j.value(v);
    j.end_array().end_object();
  }
  j.end_array().end_object();
  balance::write_text_file(path_stem + ".json", text.str());
  const std::string cmd = "/usr/bin/python3 " BALANCE_SOURCE_ROOT "/tools/plots/plot_results.py series '" + path_stem +
                          ".json' --out '" + path_stem + ".png' > /dev/null";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "scale-bench: no plot %s.png (needs /usr/bin/python3 with matplotlib)\n", path_stem.c_str());
}

int refine(const std::vector<Size> &sizes, const std::vector<Source> &sources, double factor,
           const std::string &out_dir) {
  const std::string pose = "azimuth=30 elevation=10";
  std::printf(
      "| size | volume | full render (s) | budget (s) | iterations | stop | alpha | render (s) | PSNR (dB) |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  std::ostringstream text;
  balance::JsonWriter json(text, 0);
  json.begin_object()
      .key("title")
      .value("Refinement at scale: PSNR of the sent frame against the direct level-7 render")
      .key("budget_factor")
      .value(factor)
      .key("rows")
      .begin_array();
  int failures = 0;
  std::map<std::string, std::vector<std::pair<double, double>>> psnr_by_volume;
  for (const Size &sz : sizes)
    for (const Source &src : sources) {
      const Direct ref = direct_render(src, sz, pose);
      if (!ref.error.empty()) {
        std::printf("| %s | %s | %s |\n", sz.name.c_str(), src.name.c_str(), ref.error.c_str());
        ++failures;
        continue;
      }
      const double budget = std::max(factor * ref.seconds, 0.02);
      const double bw = 20.0 * sz.w * sz.h / budget;
      char props[256];
      std::snprintf(props, sizeof props, "latency=%u iteration-time=%u bandwidth=%.0f", unsigned(budget * 1e3 + 0.5),
                    std::max(1u, unsigned(budget * 1e3 / 15 + 0.5)), bw);
      RunOutput o;
      run_pipeline("volraysrc " + src.props + " " + pose + " num-buffers=100000 ! " + caps(sz) + " ! balanceenc " +
                       props + " ! balancedec ! " + caps(sz) + " ! appsink name=out sync=false",
                   2, 20.0 * budget + 60.0, o);  // the sent frame, then its first repeat
      const GstStructure *frame = nullptr;
      for (const GstStructure *s : o.messages)
        if (gst_structure_has_name(s, "balanceenc-frame")) {
          frame = s;
          break;
        }
      if (!o.error.empty() || o.images.empty() || !frame) {
        std::printf("| %s | %s | %.3f | %.3f | %s |\n", sz.name.c_str(), src.name.c_str(), ref.seconds, budget,
                    o.error.empty() ? "no frame" : o.error.c_str());
        ++failures;
        continue;
      }
      const Image &got = o.images.front();
      balance::metrics::ImageView a{ref.image.rgba.data(), sz.w, sz.h, sz.w * 4, 4};
      balance::metrics::ImageView b{got.rgba.data(), sz.w, sz.h, sz.w * 4, 4};
      const double psnr = balance::metrics::psnr_rgb(a, b);
      guint iterations = 0;
      gst_structure_get_uint(frame, "iterations", &iterations);
      const char *reason = gst_structure_get_string(frame, "stop-reason");
      const double alpha = field(frame, "alpha"), render = field(frame, "render-time");
      std::printf("| %s | %s | %.3f | %.3f | %u | %s | %.3g | %.3f | %.2f |\n", sz.name.c_str(), src.name.c_str(),
                  ref.seconds, budget, iterations, reason ? reason : "?", alpha, render, psnr);
      std::fflush(stdout);
      failures += !(psnr >= 40.0);
      psnr_by_volume[src.name].push_back({double(sz.w) * sz.h, psnr});
      json.begin_object()
          .key("size")
          .value(sz.name)
          .key("pixels")
          .value(double(sz.w) * sz.h)
          .key("volume")
          .value(src.name)
          .key("full_render_s")
          .value(ref.seconds)
          .key("budget_s")
          .value(budget)
          .key("iterations")
          .value(iterations)
          .key("stop_reason")
          .value(reason ? reason : "")
          .key("alpha")
          .value(alpha)
          .key("render_s")
          .value(render)
          .key("psnr_db")
          .value(psnr)
          .end_object();
    }
  json.end_array().end_object();
  balance::write_text_file(out_dir + "/scale-refine.json", text.str());
  std::vector<Series> per_volume;
  for (const auto &[name, points] : psnr_by_volume) {
    per_volume.push_back({name, {}, {}});
    for (const auto &[px, db] : points) per_volume.back().x.push_back(px), per_volume.back().y.push_back(db);
  }
  plot_series(out_dir + "/scale-refine",
              "Refinement at scale: the sent frame against the direct level-7 render (budget " +
                  std::to_string(factor).substr(0, 4) + "x the full render)",
              "frame size (pixels)", "PSNR (dB)", true, per_volume);
  std::printf("\n%d of %zu below 40 dB or failed\n", failures, sizes.size() * sources.size());
  return failures ? 1 : 0;
}

int overhead(const std::vector<Size> &sizes, const Source &src, double seconds, double latency_factor,
             double latency_ms, const std::string &out_dir) {
  static const char *parts[][2] = {{"render-time", "render"},
                                   {"time-resolve", "resolve + read-back"},
                                   {"time-output", "output buffer"},
                                   {"time-handoff", "push / hand-off"},
                                   {"time-sigma", "sigma update"},
                                   {"time-probe", "size probes"},
                                   {"time-decide", "planning"},
                                   {"time-plan", "plan event"},
                                   {"time-plan-wait", "source's wait for the plan"}};
  constexpr size_t kParts = sizeof parts / sizeof parts[0];
  std::ostringstream text;
  balance::JsonWriter json(text, 0);
  json.begin_object()
      .key("title")
      .value("Per-iteration cost by part")
      .key("volume")
      .value(src.name)
      .key("rows")
      .begin_array();
  std::printf("Mean per iteration (ms), %s along tests/data/orbit.cam:\n\n| part |", src.name.c_str());
  std::vector<std::vector<double>> table(kParts + 5, std::vector<double>(sizes.size(), NAN));
  std::vector<std::string> notes;
  for (size_t si = 0; si < sizes.size(); ++si) {
    const Size &sz = sizes[si];
    std::printf(" %s |", sz.name.c_str());
    const Direct ref = direct_render(src, sz, "azimuth=30 elevation=20");
    if (!ref.error.empty()) {
      notes.push_back(sz.name + ": " + ref.error);
      continue;
    }
    const double T = latency_ms > 0.0 ? latency_ms / 1e3 : std::max(latency_factor * ref.seconds, 0.02);
    const double bw = 3.9 * sz.w * sz.h / 0.15 * (0.15 / T);  // 3.9 bytes per pixel per frame of T
    char props[256];
    std::snprintf(props, sizeof props, "latency=%u iteration-time=%u bandwidth=%.0f post-iterations=true",
                  unsigned(T * 1e3 + 0.5), std::max(1u, unsigned(T * 1e3 / 15 + 0.5)), bw);
    char rate[64];
    std::snprintf(rate, sizeof rate, ",framerate=%d/1", std::max(1, static_cast<int>(std::floor(1.0 / T))));
    RunOutput o;
    run_pipeline("volraysrc is-live=true camera-path=" BALANCE_SOURCE_ROOT "/tests/data/orbit.cam " + src.props +
                     " ! " + caps(sz, rate) + " ! balanceenc " + props + " ! fakesink sync=false",
                 0, std::max(seconds, 4.0 * T), o);
    std::vector<std::vector<double>> values(kParts);
    std::vector<double> share, iterations;
    bool first = true;
    for (const GstStructure *s : o.messages) {
      if (gst_structure_has_name(s, "balanceenc-iteration")) {
        for (size_t p = 0; p < kParts; ++p) values[p].push_back(field(s, parts[p][0]));
      } else if (gst_structure_has_name(s, "balanceenc-frame")) {
        gboolean steered = FALSE, repeat = FALSE;
        gst_structure_get_boolean(s, "steered", &steered);
        gst_structure_get_boolean(s, "repeat", &repeat);
        if (!steered || repeat) continue;
        if (first) {  // the start-up frame
          first = false;
          continue;
        }
        const double elapsed = field(s, "elapsed"), render = field(s, "render-time");
        guint it = 0;
        gst_structure_get_uint(s, "iterations", &it);
        if (elapsed > 0) share.push_back((elapsed - render) / elapsed);
        iterations.push_back(it);
      }
    }
    // Means: the parts add up to the iteration (probes run every third one).
    for (size_t p = 0; p < kParts; ++p) table[p][si] = 1e3 * mean(values[p]);
    table[kParts][si] = 100.0 * median(share);
    table[kParts + 1][si] = median(iterations);
    table[kParts + 2][si] = static_cast<double>(share.size());
    table[kParts + 3][si] = 1e3 * T;
    table[kParts + 4][si] = 1e3 * ref.seconds;
    json.begin_object()
        .key("size")
        .value(sz.name)
        .key("pixels")
        .value(double(sz.w) * sz.h)
        .key("latency_s")
        .value(T)
        .key("full_render_s")
        .value(ref.seconds)
        .key("frames")
        .value(double(share.size()))
        .key("overhead_share_median")
        .value(median(share))
        .key("iterations_median")
        .value(median(iterations))
        .key("parts_ms")
        .begin_object();
    for (size_t p = 0; p < kParts; ++p) json.key(parts[p][1]).value(table[p][si]);
    json.end_object().end_object();
    if (!o.error.empty()) notes.push_back(sz.name + ": " + o.error);
  }
  std::printf("\n|---|");
  for (size_t si = 0; si < sizes.size(); ++si) std::printf("---|");
  std::printf("\n");
  static const char *extra[] = {"**overhead share of a frame (%, median)**", "iterations per frame (median)", "frames",
                                "latency target T (ms)", "full level-7 render (ms)"};
  for (size_t p = 0; p < kParts + 5; ++p) {
    const char *name = p < kParts ? parts[p][1] : extra[p - kParts];
    std::printf("| %s |", name);
    for (size_t si = 0; si < sizes.size(); ++si) std::printf(p < kParts ? " %.2f |" : " %.0f |", table[p][si]);
    std::printf("\n");
  }
  for (const auto &n : notes) std::printf("\nnote: %s\n", n.c_str());
  json.end_array().end_object();
  balance::write_text_file(out_dir + "/scale-overhead.json", text.str());
  std::vector<Series> per_part;
  for (size_t p = 0; p < kParts; ++p) {
    if (p + 1 == kParts) continue;  // the plan wait: 0 without a queue
    per_part.push_back({parts[p][1], {}, {}});
    for (size_t si = 0; si < sizes.size(); ++si)
      if (std::isfinite(table[p][si]))
        per_part.back().x.push_back(double(sizes[si].w) * sizes[si].h), per_part.back().y.push_back(table[p][si]);
  }
  plot_series(out_dir + "/scale-overhead-parts", "Time per refinement iteration by part (" + src.name + ", mean)",
              "frame size (pixels)", "ms per iteration", true, per_part, true);
  Series share{"overhead share of a frame (median)", {}, {}};
  for (size_t si = 0; si < sizes.size(); ++si)
    if (std::isfinite(table[kParts][si]))
      share.x.push_back(double(sizes[si].w) * sizes[si].h), share.y.push_back(table[kParts][si]);
  plot_series(out_dir + "/scale-overhead-share", "Share of a frame's time not rendering (" + src.name + ")",
              "frame size (pixels)", "% of request-to-send time", true, {share});
  return notes.empty() ? 0 : 1;
}

// On stdout for --help (exit 0), else on stderr (exit 2).
int usage(std::FILE *to = stderr) {
  std::fprintf(to,
               "usage: scale-bench refine [--sizes WxH,...] [--budget-factor F] [--datasets a,b] [--volume FILE]... "
               "[--out DIR]\n"
               "       scale-bench overhead [--sizes WxH,...] [--dataset NAME | --volume FILE] [--seconds S] "
               "[--latency-factor F | --latency-ms T] [--out DIR]\n");
  return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return usage(stdout);
  gst_init(&argc, &argv);
  if (argc < 2) return usage();
  if (!balance::find_project_plugin("scale-bench")) return 1;
  const std::string mode = argv[1];
  std::vector<std::string> size_names = mode == "refine"
                                            ? std::vector<std::string>{"256x150", "512x300", "1024x600", "1920x1080"}
                                            : std::vector<std::string>{"256x150", "512x300", "1024x600"};
  std::vector<std::string> datasets = {"marschner-lobb", "supernova", "rayleigh-taylor"};
  std::vector<std::string> volumes;
  std::string out = ".", single_dataset;
  double factor = 2.5, seconds = 8.0, latency_factor = 150.0 / 128.0, latency_ms = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--sizes")
      size_names = split_list(next(), ',');
    else if (a == "--datasets")
      datasets = split_list(next(), ',');
    else if (a == "--dataset")
      single_dataset = next();
    else if (a == "--volume")
      volumes.push_back(next());
    else if (a == "--budget-factor")
      factor = std::atof(next().c_str());
    else if (a == "--seconds")
      seconds = std::atof(next().c_str());
    else if (a == "--latency-factor")
      latency_factor = std::atof(next().c_str());
    else if (a == "--latency-ms")
      latency_ms = std::atof(next().c_str());
    else if (a == "--out")
      out = next();
    else
      return usage();
  }
  if (g_mkdir_with_parents(out.c_str(), 0755) != 0) {
    std::fprintf(stderr, "scale-bench: cannot create %s\n", out.c_str());
    return 1;
  }
  std::vector<Size> sizes;
  for (const auto &s : size_names) {
    const auto wh = split_list(s, 'x');
    if (wh.size() != 2) return usage();
    sizes.push_back({s, std::atoi(wh[0].c_str()), std::atoi(wh[1].c_str())});
  }
  std::vector<Source> sources;
  for (const auto &d : datasets) sources.push_back({d, "dataset=" + d + " dataset-size=96"});
  for (const auto &v : volumes) sources.push_back({v, "location=\"" + v + "\""});
  if (mode == "refine") {
    if (factor < 2.0) std::fprintf(stderr, "scale-bench: note: the 40 dB target assumes a budget of at least 2x\n");
    return refine(sizes, sources, factor, out);
  }
  if (mode == "overhead") {
    Source src = !volumes.empty()
                     ? sources.back()
                     : Source{single_dataset.empty() ? "marschner-lobb" : single_dataset,
                              "dataset=" + (single_dataset.empty() ? std::string("marschner-lobb") : single_dataset) +
                                  " dataset-size=96"};
    return overhead(sizes, src, seconds, latency_factor, latency_ms, out);
  }
  return usage();
}
