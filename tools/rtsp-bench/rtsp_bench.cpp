// SPDX-License-Identifier: LGPL-2.1-or-later
// rtsp-bench: N viewers of one volray-server on this machine (docs/results/evaluation.md,
// "Many viewers").  For each N in --clients it starts tools/volray-server as a
// child process (no login, loopback), connects N clients in this process
//
//   rtspsrc ! rtpbalancedepay ! balancedec ! volraynav protocol=rtsp ! appsink
//
// and turns every client's camera on its own orbit (a request every
// --interval ms, over RTSP SET_PARAMETER) for --seconds.  Per client: the
// requests sent, the share answered within the target latency T (request sent
// to the first frame answering it, here; a request overtaken by a newer one
// before it was answered counts as missed), frames per second, and the MS-SSIM
// of answering frames (every few) against the same view rendered to level 7.
// Per run: the server's CPU time over the wall time (renderer busy, in cores),
// its RSS with the sessions open (memory per session against the idle
// server).  Writes DIR/rtsp-bench.json and prints a Markdown table.
//
//   rtsp-bench --server build/tools/volray-server/volray-server [--clients 1,2,4,8]
//              [--seconds 20] [--width 384 --height 224] [--latency 200]
//              [--encoder-options "latency-feedback=false ..."] [--out DIR]
//
// --out DIR is made when missing.
//
// A bench, not a test: run it alone (flock /tmp/bench.lock rtsp-bench ...).
#include <gst/app/gstappsink.h>
#include <gst/gst.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "codec/metrics/image_metrics.h"
#include "control/quantile.h"
#include "tools/common/cli.h"
#include "tools/common/plugin_find.h"
#include "tools/common/proc_status.h"

namespace {

struct Options {
  std::string server = "build/tools/volray-server/volray-server";
  std::vector<int> clients = {1, 2, 4, 8};
  double seconds = 20.0;
  int width = 384, height = 224, fps = 30, latency_ms = 200, interval_ms = 150, port = 18554;
  std::string dataset = "supernova";
  int dataset_size = 64;  // volraysrc's default
  std::string out = ".";
  std::string encoder_options;  // volray-server --encoder-options
  int samples = 8;              // answering frames per client scored against a reference
};

struct Camera {
  double azimuth = 30, elevation = 20, distance = 2.2, fov = 35;
};

struct Sample {
  Camera camera;
  std::vector<guint8> rgb;
};

struct Answer {
  double latency_s;
  Camera camera;
};

struct ClientRun {
  GstElement *pipeline = nullptr, *nav = nullptr, *sink = nullptr;
  std::mutex lock;
  std::vector<Answer> answers;
  bool answer_pending = false;  // the next sample answers a request
  Camera pending_camera;
  guint64 frames = 0, frames_at_start = 0;
  std::vector<Sample> samples;
  int answers_seen = 0;
  std::string error;
  double azimuth = 0;
};

double proc_cpu_s(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const size_t close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream in(s.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

GstBusSyncReply on_sync_message(GstBus *, GstMessage *msg, gpointer data) {
  auto *c = static_cast<ClientRun *>(data);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError *err = nullptr;
    gst_message_parse_error(msg, &err, nullptr);
    std::lock_guard<std::mutex> guard(c->lock);
    if (c->error.empty()) c->error = err->message;
    g_error_free(err);
  } else if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
    const GstStructure *s = gst_message_get_structure(msg);
    if (s && gst_structure_has_name(s, "volraynav-latency")) {
      guint64 latency = 0;
      Answer a;
      gst_structure_get_uint64(s, "latency", &latency);
      gst_structure_get_double(s, "azimuth", &a.camera.azimuth);
      gst_structure_get_double(s, "elevation", &a.camera.elevation);
      gst_structure_get_double(s, "distance", &a.camera.distance);
      gst_structure_get_double(s, "fov", &a.camera.fov);
      a.latency_s = latency / 1e9;
      std::lock_guard<std::mutex> guard(c->lock);
      c->answers.push_back(a);
      c->answer_pending = true;  // posted in volraynav's transform: this buffer comes next
      c->pending_camera = a.camera;
    }
  }
  return GST_BUS_PASS;
}

GstFlowReturn on_sample(GstAppSink *sink, gpointer data) {
  auto *c = static_cast<ClientRun *>(data);
  GstSample *s = gst_app_sink_pull_sample(sink);
  if (!s) return GST_FLOW_OK;
  std::lock_guard<std::mutex> guard(c->lock);
  c->frames++;
  if (c->answer_pending) {
    c->answer_pending = false;
    // Every third answer is scored, up to `samples` (kept small: references cost).
    if ((c->answers_seen++ % 3) == 2) {
      GstMapInfo map;
      GstBuffer *b = gst_sample_get_buffer(s);
      if (gst_buffer_map(b, &map, GST_MAP_READ)) {
        c->samples.push_back(Sample{c->pending_camera, std::vector<guint8>(map.data, map.data + map.size)});
        gst_buffer_unmap(b, &map);
      }
    }
  }
  gst_sample_unref(s);
  return GST_FLOW_OK;
}

// The view rendered to level 7 (RGB), or empty.
std::vector<guint8> reference(const Options &o, const Camera &cam) {
  gchar *desc = g_strdup_printf(
      "volraysrc dataset=%s dataset-size=%d frame-time=0 num-buffers=1 azimuth=%.17g elevation=%.17g distance=%.17g "
      "fov=%.17g "
      "! video/x-raw,format=RGBA,width=%d,height=%d ! videoconvert ! video/x-raw,format=RGB ! appsink name=sink "
      "sync=false",
      o.dataset.c_str(), o.dataset_size, cam.azimuth, cam.elevation, cam.distance, cam.fov, o.width, o.height);
  GstElement *p = gst_parse_launch(desc, nullptr);
  g_free(desc);
  if (!p) return {};
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  gst_element_set_state(p, GST_STATE_PLAYING);
  std::vector<guint8> out;
  if (GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 60 * GST_SECOND)) {
    GstMapInfo map;
    if (gst_buffer_map(gst_sample_get_buffer(s), &map, GST_MAP_READ)) {
      out.assign(map.data, map.data + map.size);
      gst_buffer_unmap(gst_sample_get_buffer(s), &map);
    }
    gst_sample_unref(s);
  }
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(p);
  return out;
}

struct ClientResult {
  guint64 sent = 0, answered = 0, within = 0;
  double fps = 0, latency_median = 0, ms_ssim = 0;
  std::vector<double> latencies;  // of the answers, in the order they came
  int scored = 0;
};

struct RunResult {
  int clients = 0;
  double wall = 0, server_cpu = 0;
  long rss_idle_kib = 0, rss_kib = 0;
  std::vector<ClientResult> per_client;
  std::string error;
};

pid_t start_server(const Options &o) {
  const std::string port = std::to_string(o.port), w = std::to_string(o.width), h = std::to_string(o.height),
                    fps = std::to_string(o.fps), lat = std::to_string(o.latency_ms);
  const std::string mount = "vol=dataset:" + o.dataset;
  const std::string size = "dataset-size=" + std::to_string(o.dataset_size);
  pid_t pid = fork();
  if (pid == 0) {
    execl(o.server.c_str(), o.server.c_str(), "--address", "127.0.0.1", "--port", port.c_str(), "--width", w.c_str(),
          "--height", h.c_str(), "--fps", fps.c_str(), "--latency", lat.c_str(), "--max-sessions", "32", "--status",
          "0", "--source-options", size.c_str(), "--encoder-options", o.encoder_options.c_str(), mount.c_str(),
          static_cast<char *>(nullptr));
    std::perror("rtsp-bench: exec volray-server");
    _exit(127);
  }
  return pid;
}

// Whether something accepts TCP connections on 127.0.0.1:port, polled for up to timeout_ms.
// A loaded host can take seconds to start the server (Mesa, the plugins): a fixed wait
// let the clients of a round find no listener.
bool wait_listening(int port, int timeout_ms) {
  for (int waited = 0; waited < timeout_ms; waited += 100) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr = {};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool up = fd >= 0 && connect(fd, reinterpret_cast<sockaddr *>(&addr), sizeof addr) == 0;
    if (fd >= 0) close(fd);
    if (up) return true;
    g_usleep(100 * 1000);
  }
  return false;
}

RunResult run(const Options &o, int n) {
  RunResult r;
  r.clients = n;
  const pid_t server = start_server(o);
  if (!wait_listening(o.port, 60 * 1000)) std::fprintf(stderr, "rtsp-bench: the server did not listen within 60 s\n");
  g_usleep(500 * 1000);  // its idle RSS, settled
  r.rss_idle_kib = balance::proc_rss_kib(std::to_string(server));
  std::vector<std::unique_ptr<ClientRun>> clients;
  const std::string url = "rtsp://127.0.0.1:" + std::to_string(o.port) + "/vol";
  for (int i = 0; i < n; ++i) {
    auto c = std::make_unique<ClientRun>();
    gchar *desc = g_strdup_printf(
        "rtspsrc location=%s latency=0 ! rtpbalancedepay ! balancedec ! volraynav name=nav protocol=rtsp ! "
        "videoconvert ! video/x-raw,format=RGB ! appsink name=sink sync=false max-buffers=2 drop=true",
        url.c_str());
    c->pipeline = gst_parse_launch(desc, nullptr);
    g_free(desc);
    c->nav = gst_bin_get_by_name(GST_BIN(c->pipeline), "nav");
    c->sink = gst_bin_get_by_name(GST_BIN(c->pipeline), "sink");
    GstAppSinkCallbacks cb = {};
    cb.new_sample = on_sample;
    gst_app_sink_set_callbacks(GST_APP_SINK(c->sink), &cb, c.get(), nullptr);
    GstBus *bus = gst_element_get_bus(c->pipeline);
    gst_bus_set_sync_handler(bus, on_sync_message, c.get(), nullptr);
    gst_object_unref(bus);
    c->azimuth = 45.0 * i;
    gst_element_set_state(c->pipeline, GST_STATE_PLAYING);
    clients.push_back(std::move(c));
  }
  // Every client streaming before the clock starts.
  for (int k = 0; k < 1200; ++k) {
    bool all = true;
    for (auto &c : clients) {
      std::lock_guard<std::mutex> guard(c->lock);
      all = all && c->frames > 0;
    }
    if (all) break;
    g_usleep(50 * 1000);
  }
  for (auto &c : clients) {
    std::lock_guard<std::mutex> guard(c->lock);
    c->frames_at_start = c->frames;
    c->answers.clear();
    c->samples.clear();
  }
  guint64 sent_at_start[64] = {};
  for (int i = 0; i < n; ++i) {
    GstStructure *st = nullptr;
    g_object_get(clients[i]->nav, "stats", &st, nullptr);
    gst_structure_get_uint64(st, "sent", &sent_at_start[i]);
    gst_structure_free(st);
  }
  const double cpu0 = proc_cpu_s(server);
  const gint64 t0 = g_get_monotonic_time();
  long rss_sum = 0;
  int rss_n = 0;
  while ((g_get_monotonic_time() - t0) / 1e6 < o.seconds) {
    for (auto &c : clients) {
      c->azimuth = std::fmod(c->azimuth + 4.0, 360.0);
      g_object_set(c->nav, "azimuth", c->azimuth, nullptr);
    }
    g_usleep(o.interval_ms * 1000);
    rss_sum += balance::proc_rss_kib(std::to_string(server));
    ++rss_n;
  }
  // The last requests' answers.
  g_usleep(static_cast<gulong>(2 * o.latency_ms) * 1000);
  r.wall = (g_get_monotonic_time() - t0) / 1e6;
  r.server_cpu = proc_cpu_s(server) - cpu0;
  r.rss_kib = rss_n ? rss_sum / rss_n : 0;
  for (int i = 0; i < n; ++i) {
    ClientRun &c = *clients[i];
    ClientResult cr;
    GstStructure *st = nullptr;
    g_object_get(c.nav, "stats", &st, nullptr);
    gst_structure_get_uint64(st, "sent", &cr.sent);
    gst_structure_free(st);
    cr.sent -= sent_at_start[i];
    std::lock_guard<std::mutex> guard(c.lock);
    cr.answered = c.answers.size();
    for (const auto &a : c.answers) {
      cr.latencies.push_back(a.latency_s);
      if (a.latency_s <= o.latency_ms / 1000.0) cr.within++;
    }
    cr.latency_median = cr.latencies.empty() ? 0 : balance::upper_median(cr.latencies.data(), cr.latencies.size());
    cr.fps = (c.frames - c.frames_at_start) / r.wall;
    if (!c.error.empty() && r.error.empty()) r.error = c.error;
    r.per_client.push_back(cr);
  }
  for (auto &c : clients) {
    gst_element_set_state(c->pipeline, GST_STATE_NULL);
    gst_object_unref(c->nav);
    gst_object_unref(c->sink);
    gst_object_unref(c->pipeline);
  }
  kill(server, SIGTERM);
  int status = 0;
  waitpid(server, &status, 0);
  // Score the kept answering frames against the full-quality views.
  for (int i = 0; i < n; ++i) {
    ClientRun &c = *clients[i];
    ClientResult &cr = r.per_client[i];
    double sum = 0;
    const size_t step = std::max<size_t>(1, c.samples.size() / static_cast<size_t>(o.samples));
    for (size_t k = 0; k < c.samples.size() && cr.scored < o.samples; k += step) {
      const auto ref = reference(o, c.samples[k].camera);
      if (ref.size() != c.samples[k].rgb.size()) continue;
      balance::metrics::ImageView a{c.samples[k].rgb.data(), o.width, o.height, o.width * 3, 3};
      balance::metrics::ImageView b{ref.data(), o.width, o.height, o.width * 3, 3};
      try {
        sum += balance::metrics::ms_ssim(a, b);
        cr.scored++;
      } catch (const std::exception &e) {
        std::fprintf(stderr, "rtsp-bench: MS-SSIM: %s\n", e.what());
        break;
      }
    }
    cr.ms_ssim = cr.scored ? sum / cr.scored : 0;
  }
  return r;
}

std::vector<int> parse_list(const std::string &s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoi(item));
  return v;
}

}  // namespace

const char *kUsage =
    "usage: rtsp-bench --server build/tools/volray-server/volray-server [--clients 1,2,4,8] [--seconds 20]\n"
    "                  [--width 384 --height 224] [--latency 200] [--interval MS] [--port P]\n"
    "                  [--dataset NAME] [--dataset-size N] [--encoder-options \"...\"] [--out DIR]\n"
    "  N clients in this process steering one volray-server each round (see the head of rtsp_bench.cpp)\n";

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return std::fputs(kUsage, stdout), 0;
  gst_init(&argc, &argv);
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "rtsp-bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--server")
        o.server = next();
      else if (a == "--clients")
        o.clients = parse_list(next());
      else if (a == "--seconds")
        o.seconds = std::stod(next());
      else if (a == "--width")
        o.width = std::stoi(next());
      else if (a == "--height")
        o.height = std::stoi(next());
      else if (a == "--latency")
        o.latency_ms = std::stoi(next());
      else if (a == "--interval")
        o.interval_ms = std::stoi(next());
      else if (a == "--port")
        o.port = std::stoi(next());
      else if (a == "--dataset")
        o.dataset = next();
      else if (a == "--dataset-size")
        o.dataset_size = std::stoi(next());
      else if (a == "--out")
        o.out = next();
      else if (a == "--encoder-options")
        o.encoder_options = next();
      else {
        std::fprintf(stderr, "rtsp-bench: unknown option %s\n%s", a.c_str(), kUsage);
        return 2;
      }
    } catch (const std::exception &) {
      std::fprintf(stderr, "rtsp-bench: bad value for %s\n", a.c_str());
      return 2;
    }
  }
  for (int n : o.clients)
    if (n < 1 || n > 64) {
      std::fprintf(stderr, "rtsp-bench: 1..64 clients\n");
      return 2;
    }
  if (access(o.server.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "rtsp-bench: %s is not an executable (--server)\n", o.server.c_str());
    return 2;
  }
  if (!balance::find_project_plugin("rtsp-bench")) return 1;
  std::vector<RunResult> results;
  for (int n : o.clients) {
    std::fprintf(stderr, "rtsp-bench: %d client(s), %.0f s\n", n, o.seconds);
    results.push_back(run(o, n));
    if (!results.back().error.empty())
      std::fprintf(stderr, "rtsp-bench: a client reported: %s\n", results.back().error.c_str());
  }
  // JSON for tools/plots/plot_rtsp.py, and the table.
  const std::string path = o.out + "/rtsp-bench.json";
  if (g_mkdir_with_parents(o.out.c_str(), 0755) != 0) {
    std::fprintf(stderr, "rtsp-bench: cannot make %s: %s\n", o.out.c_str(), g_strerror(errno));
    return 1;
  }
  std::ofstream js(path);
  js << "{\"width\": " << o.width << ", \"height\": " << o.height << ", \"latency_ms\": " << o.latency_ms
     << ", \"interval_ms\": " << o.interval_ms << ", \"seconds\": " << o.seconds << ", \"dataset\": \"" << o.dataset
     << "\", \"dataset_size\": " << o.dataset_size << ", \"runs\": [";
  std::printf(
      "| clients | share within T (min / mean / max) | fps per client (min / max) | median latency ms "
      "(max) | MS-SSIM (min / mean) | server CPU (cores) | RSS MB (idle + per session) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (size_t k = 0; k < results.size(); ++k) {
    const RunResult &r = results[k];
    double smin = 1, smax = 0, ssum = 0, fmin = 1e9, fmax = 0, lmax = 0, lsum = 0, qmin = 1, qsum = 0;
    js << (k ? ", " : "") << "{\"clients\": " << r.clients << ", \"wall_s\": " << r.wall
       << ", \"server_cpu_cores\": " << r.server_cpu / r.wall << ", \"rss_idle_kib\": " << r.rss_idle_kib
       << ", \"rss_kib\": " << r.rss_kib << ", \"per_client\": [";
    for (size_t i = 0; i < r.per_client.size(); ++i) {
      const ClientResult &c = r.per_client[i];
      const double share = c.sent ? double(c.within) / c.sent : 0;
      smin = std::min(smin, share);
      smax = std::max(smax, share);
      ssum += share;
      fmin = std::min(fmin, c.fps);
      fmax = std::max(fmax, c.fps);
      lmax = std::max(lmax, c.latency_median);
      lsum += c.latency_median;
      qmin = std::min(qmin, c.ms_ssim);
      qsum += c.ms_ssim;
      js << (i ? ", " : "") << "{\"sent\": " << c.sent << ", \"answered\": " << c.answered
         << ", \"within\": " << c.within << ", \"share_within\": " << share << ", \"fps\": " << c.fps
         << ", \"latency_median_s\": " << c.latency_median << ", \"ms_ssim\": " << c.ms_ssim
         << ", \"scored\": " << c.scored << ", \"latencies_s\": [";
      for (size_t k = 0; k < c.latencies.size(); ++k) js << (k ? ", " : "") << c.latencies[k];
      js << "]}";
    }
    js << "]}";
    const double n = static_cast<double>(r.per_client.size());
    std::printf("| %d | %.2f / %.2f / %.2f | %.1f / %.1f | %.0f (%.0f) | %.3f / %.3f | %.2f | %.1f + %.1f |\n",
                r.clients, smin, ssum / n, smax, fmin, fmax, lsum / n * 1e3, lmax * 1e3, qmin, qsum / n,
                r.server_cpu / r.wall, r.rss_idle_kib / 1024.0, (r.rss_kib - r.rss_idle_kib) / 1024.0 / n);
  }
  js << "]}\n";
  js.close();
  if (!js) {
    std::fprintf(stderr, "rtsp-bench: cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(stderr, "rtsp-bench: wrote %s\n", path.c_str());
  return 0;
}
