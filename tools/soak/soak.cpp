// SPDX-License-Identifier: LGPL-2.1-or-later
// soak: a long loopback session in one process, the way pipelines/server-udp.sh
// and client-udp.sh run one (tools/rtp-server's and tools/rtp-client's
// pipelines), watched for memory growth, stalls and errors:
//
//   volraysrc (supernova, camera path, frame requests on UDP)
//     ! balanceenc (adaptive: quality 0, latency 150 ms) ! rtpbalancepay
//     ! rtpbin (AVPF, TWCC, rtprtxsend) ! netsim (LOSS, default 2 %) ! udpsink
//   udpsrc ! rtpbin (rtprtxreceive) ! rtpbalancedepay ! balancedec
//     ! volraynav (frame requests back to volraysrc) ! appsink
//
// The camera moves all the time: volraysrc follows a generated path (a full
// orbit every 16 s, elevation and distance swinging), and every few seconds
// the client drags the view (navigation events into volraynav become frame
// requests to volraysrc).  Every SAMPLE seconds the resident set (VmRSS of
// this process: both pipelines) is sampled.
//
// Pass criteria (exit 0; 1 otherwise, 2 on bad options):
//   * memory: the mean RSS of the last minute at most 5 % above the mean of
//     the minute after the warm-up (both window lengths shrink for short runs);
//   * no stall: never more than STALL seconds without a frame at the appsink;
//   * no ERROR message on either bus.
// The figures (RSS start / after warm-up / end / peak, frames sent and shown,
// packets sent and dropped, retransmissions, key frames, largest gap between
// frames) go to stdout and, with --json, to a file.
//
// usage: soak [--duration S] [--warmup S] [--sample S] [--stall S] [--loss P]
//             [--size WxH] [--fps N] [--drag-every S] [--json FILE]
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/navigation.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <gio/gio.h>

#include "tools/common/cli.h"
#include "tools/common/plugin_find.h"
#include "tools/common/proc_status.h"
#include "tools/rtp-client/receiver_pipeline.h"
#include "tools/rtp-server/sender_pipeline.h"

namespace {

struct Options {
  double duration = 600, warmup = 60, sample = 5, stall = 2.0, loss = 0.02, drag_every = 3.0;
  int width = 256, height = 150, fps = 30;
  std::string json;
};

// VmRSS of this process in kB (0 if unreadable).
long rss_kb() { return std::max(0L, balance::proc_rss_kib()); }

guint free_udp_port() {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_DEFAULT, nullptr);
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *sa = g_inet_socket_address_new(lo, 0);
  guint port = 0;
  if (g_socket_bind(s, sa, FALSE, nullptr)) {
    GSocketAddress *local = g_socket_get_local_address(s, nullptr);
    port = g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(local));
    g_object_unref(local);
  }
  g_object_unref(sa);
  g_object_unref(lo);
  g_socket_close(s, nullptr);
  g_object_unref(s);
  return port;
}

bool udp_port_free(guint port) {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_DEFAULT, nullptr);
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *sa = g_inet_socket_address_new(lo, static_cast<guint16>(port));
  const bool ok = g_socket_bind(s, sa, FALSE, nullptr);
  g_object_unref(sa);
  g_object_unref(lo);
  g_socket_close(s, nullptr);
  g_object_unref(s);
  return ok;
}

// A port P with P+1 and P+5 free too (the session's port plan).
guint free_port_triple() {
  for (int i = 0; i < 50; ++i) {
    const guint p = free_udp_port();
    if (p > 0 && p + 5 < 65536 && udp_port_free(p + 1) && udp_port_free(p + 5)) return p;
  }
  throw std::runtime_error("no free UDP ports");
}

// A camera path of `seconds` (docs/user/volumes.md's format): a key every 2 s, an
// orbit every 16 s, elevation between -25 and 45, distance 1.6 .. 2.6.
std::string write_camera_path(double seconds) {
  const std::string path = std::string(g_get_tmp_dir()) + "/soak-" + std::to_string(getpid()) + ".cam";
  FILE *f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "# soak camera path: t azimuth elevation distance\n");
  for (double t = 0; t <= seconds + 4; t += 2) {
    const double k = t / 2;
    std::fprintf(f, "%g %g %g %g\n", t, 45.0 * k, 10.0 + 35.0 * std::sin(k * 0.37), 2.1 + 0.5 * std::cos(k * 0.23));
  }
  std::fclose(f);
  return path;
}

struct Counters {
  std::mutex lock;
  std::vector<double> frame_times;  // appsink arrivals, monotonic seconds (only the gaps are kept)
  double last_frame = -1, max_gap = 0, max_gap_at = 0, first_frame = -1;
  guint64 shown = 0, corrupted = 0;
  std::atomic<guint64> frames_sent{0}, keys_sent{0}, packets_sent{0}, loss_in{0}, loss_out{0};
  std::atomic<guint64> errors{0}, warnings{0};
  std::vector<std::string> error_texts;
};

double now_s() { return g_get_monotonic_time() / 1e6; }

GstFlowReturn on_sample(GstAppSink *sink, gpointer data) {
  auto *c = static_cast<Counters *>(data);
  GstSample *s = gst_app_sink_pull_sample(sink);
  if (!s) return GST_FLOW_OK;
  GstBuffer *b = gst_sample_get_buffer(s);
  const double t = now_s();
  {
    std::lock_guard<std::mutex> g(c->lock);
    if (c->last_frame >= 0 && t - c->last_frame > c->max_gap) {
      c->max_gap = t - c->last_frame;
      c->max_gap_at = t - c->first_frame;
    }
    if (c->first_frame < 0) c->first_frame = t;
    c->last_frame = t;
    ++c->shown;
    if (b && GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_CORRUPTED)) ++c->corrupted;
  }
  gst_sample_unref(s);
  return GST_FLOW_OK;
}

GstPadProbeReturn count_frames(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *c = static_cast<Counters *>(data);
  ++c->frames_sent;
  if (!GST_BUFFER_FLAG_IS_SET(GST_PAD_PROBE_INFO_BUFFER(info), GST_BUFFER_FLAG_DELTA_UNIT)) ++c->keys_sent;
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn count_into(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *n = static_cast<std::atomic<guint64> *>(data);
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER_LIST)
    *n += gst_buffer_list_length(GST_PAD_PROBE_INFO_BUFFER_LIST(info));
  else
    ++*n;
  return GST_PAD_PROBE_OK;
}

void probe(GstElement *e, const char *pad, GstPadProbeType type, GstPadProbeCallback cb, gpointer data) {
  if (!e) throw std::runtime_error("element to probe is missing");
  GstPad *p = gst_element_get_static_pad(e, pad);
  if (!p) throw std::runtime_error(std::string("no pad ") + pad);
  gst_pad_add_probe(p, type, cb, data, nullptr);
  gst_object_unref(p);
}

// Errors and warnings of a pipeline's bus, drained by the main loop below.
void drain_bus(GstElement *pipe, Counters &c, const char *side) {
  GstBus *bus = gst_element_get_bus(pipe);
  while (GstMessage *m =
             gst_bus_pop_filtered(bus, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    const bool error = GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR;
    if (error)
      gst_message_parse_error(m, &err, &dbg);
    else
      gst_message_parse_warning(m, &err, &dbg);
    char text[512];
    std::snprintf(text, sizeof text, "%s %s from %s: %s", side, error ? "ERROR" : "warning",
                  GST_OBJECT_NAME(GST_MESSAGE_SRC(m)), err ? err->message : "?");
    std::fprintf(stderr, "soak: %s\n", text);
    {
      std::lock_guard<std::mutex> g(c.lock);
      if (c.error_texts.size() < 20) c.error_texts.push_back(text);
    }
    ++(error ? c.errors : c.warnings);
    if (err) g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
}

void navigate(GstElement *sink, GstEvent *e) {
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_push_event(pad, e);
  gst_object_unref(pad);
}

void drag(GstElement *sink, double dx, double dy) {
  navigate(sink, gst_navigation_event_new_mouse_button_press(1, 20, 20, GST_NAVIGATION_MODIFIER_NONE));
  navigate(sink, gst_navigation_event_new_mouse_move(20 + dx, 20 + dy, GST_NAVIGATION_MODIFIER_BUTTON1_MASK));
  navigate(sink, gst_navigation_event_new_mouse_button_release(1, 20 + dx, 20 + dy, GST_NAVIGATION_MODIFIER_NONE));
}

double mean_between(const std::vector<std::pair<double, long>> &s, double t0, double t1) {
  double sum = 0;
  int n = 0;
  for (const auto &x : s)
    if (x.first >= t0 && x.first <= t1) {
      sum += x.second;
      ++n;
    }
  return n ? sum / n : 0.0;
}

// On stdout for --help (exit 0), else on stderr (exit 2).
int usage(std::FILE *to = stderr) {
  std::fprintf(to,
               "usage: soak [--duration S] [--warmup S] [--sample S] [--stall S] [--loss P] [--size WxH] "
               "[--fps N] [--drag-every S] [--json FILE]\n");
  return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return usage(stdout);
  gst_init(&argc, &argv);
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char * { return i + 1 < argc ? argv[++i] : nullptr; };
    const char *v = nullptr;
    if (a == "--duration" && (v = next()))
      o.duration = std::atof(v);
    else if (a == "--warmup" && (v = next()))
      o.warmup = std::atof(v);
    else if (a == "--sample" && (v = next()))
      o.sample = std::atof(v);
    else if (a == "--stall" && (v = next()))
      o.stall = std::atof(v);
    else if (a == "--loss" && (v = next()))
      o.loss = std::atof(v);
    else if (a == "--fps" && (v = next()))
      o.fps = std::atoi(v);
    else if (a == "--drag-every" && (v = next()))
      o.drag_every = std::atof(v);
    else if (a == "--json" && (v = next()))
      o.json = v;
    else if (a == "--size" && (v = next())) {
      if (std::sscanf(v, "%dx%d", &o.width, &o.height) != 2) return usage();
    } else
      return usage();
  }
  if (!(o.duration > 0) || !(o.sample > 0) || o.warmup < 0 || o.warmup >= o.duration) return usage();
  if (!balance::find_project_plugin("soak")) return 1;

  Counters c;
  const std::string cam = write_camera_path(o.duration);
  int status = 0;
  std::vector<std::pair<double, long>> rss;  // (seconds since start, kB)
  try {
    const guint req_port = free_udp_port(), rtp_port = free_port_triple();
    balance::ReceiverConfig rc;
    // The scripts' port plan: RTP on P, RTCP to the client on P+1, the
    // client's RTCP to the server on P+5.
    rc.rtp_port = static_cast<int>(rtp_port);
    rc.rtp_caps =
        "application/x-rtp,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,"
        "payload=(int)96,rtcp-fb-nack=(boolean)true,rtcp-fb-nack-pli=(boolean)true,"
        "extmap-1=(string)\"http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01\"";
    rc.depayloader = "rtpbalancedepay";
    rc.latency_ms = 200;
    rc.sink = "volraynav name=nav host=127.0.0.1 protocol=udp port=" + std::to_string(req_port) +
              " ! appsink name=sink sync=false max-buffers=4 drop=true";
    balance::ReceiverPipeline receiver(rc);

    balance::SenderConfig sc;
    sc.host = "127.0.0.1";
    sc.port = static_cast<int>(rtp_port);
    sc.loss = o.loss;
    char caps[160];
    std::snprintf(caps, sizeof caps, "video/x-raw,format=RGBA,width=%d,height=%d,framerate=%d/1", o.width, o.height,
                  o.fps);
    sc.source = "volraysrc name=src is-live=true dataset=supernova camera-path=" + cam +
                " request-port=" + std::to_string(req_port) + " request-protocol=udp ! " + caps +
                " ! balanceenc name=enc quality=0 latency=150 bandwidth=2e6 key-int-max=0 slice-size=600"
                " ! rtpbalancepay name=pay pt=96 mtu=1400";
    balance::SenderPipeline sender(sc);

    GstElement *sink = receiver.element("sink");
    GstElement *enc = sender.element("enc"), *pay = sender.element("pay"), *loss = sender.element("loss");
    if (!sink || !enc || !pay) throw std::runtime_error("pipeline without sink, enc or pay");
    GstAppSinkCallbacks cb{};
    cb.new_sample = on_sample;
    gst_app_sink_set_callbacks(GST_APP_SINK(sink), &cb, &c, nullptr);
    probe(enc, "src", GST_PAD_PROBE_TYPE_BUFFER, count_frames, &c);
    probe(pay, "src", static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
          count_into, &c.packets_sent);
    if (loss) {
      probe(loss, "sink", static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
            count_into, &c.loss_in);
      probe(loss, "src", static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_BUFFER_LIST),
            count_into, &c.loss_out);
    }

    const double t0 = now_s();
    if (gst_element_set_state(receiver.pipeline(), GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE ||
        gst_element_set_state(sender.pipeline(), GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE)
      throw std::runtime_error("cannot start the pipelines");
    std::printf("soak: %dx%d at %d fps, loss %.3f, %g s (warm-up %g s), RSS every %g s, stall > %g s\n", o.width,
                o.height, o.fps, o.loss, o.duration, o.warmup, o.sample, o.stall);
    std::fflush(stdout);

    double next_sample = 0, next_drag = o.drag_every, stall_seen = 0;
    int drag_n = 0;
    rss.emplace_back(0.0, rss_kb());
    while (true) {
      g_usleep(50 * 1000);
      const double t = now_s() - t0;
      drain_bus(sender.pipeline(), c, "server");
      drain_bus(receiver.pipeline(), c, "client");
      if (c.errors.load() > 0) break;
      {
        // A stall also counts while it lasts (no frame since last_frame).
        std::lock_guard<std::mutex> g(c.lock);
        const double since = c.last_frame >= 0 ? now_s() - c.last_frame : t;
        stall_seen = std::max(stall_seen, since);
      }
      if (t >= next_drag) {
        drag(sink, (drag_n % 2 ? -1 : 1) * 40.0, (drag_n % 3 - 1) * 15.0);
        ++drag_n;
        next_drag += o.drag_every;
      }
      if (t >= next_sample) {
        next_sample += o.sample;
        const long kb = rss_kb();
        rss.emplace_back(t, kb);
        std::lock_guard<std::mutex> g(c.lock);
        std::printf(
            "t %6.0f s  RSS %7ld kB  sent %6llu frames  shown %6llu (%llu corrupted)  packets %7llu  "
            "dropped %5llu  largest gap %.3f s\n",
            t, kb, static_cast<unsigned long long>(c.frames_sent.load()), static_cast<unsigned long long>(c.shown),
            static_cast<unsigned long long>(c.corrupted), static_cast<unsigned long long>(c.packets_sent.load()),
            static_cast<unsigned long long>(c.loss_in.load() - c.loss_out.load()), c.max_gap);
        std::fflush(stdout);
      }
      if (t >= o.duration) break;
    }
    const double elapsed = now_s() - t0;
    rss.emplace_back(elapsed, rss_kb());
    GstStructure *nav_stats = nullptr;
    if (GstElement *nav = receiver.element("nav")) {
      g_object_get(nav, "stats", &nav_stats, nullptr);
      gst_object_unref(nav);
    }
    const balance::RtxStats rtx = receiver.rtx_stats();
    gst_element_set_state(sender.pipeline(), GST_STATE_NULL);
    receiver.stop();

    // Figures.
    const double window = std::min(60.0, 0.25 * (o.duration - o.warmup));
    const double after_warmup = mean_between(rss, o.warmup, o.warmup + window);
    const double end = mean_between(rss, elapsed - window, elapsed);
    long peak = 0;
    for (const auto &x : rss) peak = std::max(peak, x.second);
    const double growth = after_warmup > 0 ? end / after_warmup - 1.0 : 0.0;
    guint64 answered = 0, sent_req = 0;
    if (nav_stats) {
      gst_structure_get_uint64(nav_stats, "answered", &answered);
      gst_structure_get_uint64(nav_stats, "sent", &sent_req);
      gst_structure_free(nav_stats);
    }
    std::lock_guard<std::mutex> g(c.lock);
    const guint64 dropped = c.loss_in.load() - c.loss_out.load();
    const double max_gap = std::max(c.max_gap, stall_seen);
    std::printf(
        "soak: %.0f s; RSS start %ld kB, after warm-up %.0f kB (mean of %g s from %g s), end %.0f kB (mean of the "
        "last %g s), peak %ld kB: growth %+.2f %%\n"
        "soak: frames sent %llu (%llu key), shown %llu (%llu corrupted, %.1f fps); RTP packets %llu, through the "
        "loss element %llu, dropped %llu (%.2f %%); retransmission: %u requests, %u received; frame requests "
        "%llu sent, %llu answered; largest gap between frames %.3f s (%.0f s in); errors %llu, warnings %llu\n",
        elapsed, rss.front().second, after_warmup, window, o.warmup, end, window, peak, 100 * growth,
        static_cast<unsigned long long>(c.frames_sent.load()), static_cast<unsigned long long>(c.keys_sent.load()),
        static_cast<unsigned long long>(c.shown), static_cast<unsigned long long>(c.corrupted), c.shown / elapsed,
        static_cast<unsigned long long>(c.packets_sent.load()), static_cast<unsigned long long>(c.loss_in.load()),
        static_cast<unsigned long long>(dropped), c.loss_in ? 100.0 * dropped / c.loss_in.load() : 0.0, rtx.requests,
        rtx.packets, static_cast<unsigned long long>(sent_req), static_cast<unsigned long long>(answered), max_gap,
        c.max_gap_at, static_cast<unsigned long long>(c.errors.load()),
        static_cast<unsigned long long>(c.warnings.load()));
    const bool mem_ok = growth < 0.05, stall_ok = max_gap <= o.stall && c.shown > 0, err_ok = c.errors.load() == 0;
    if (!mem_ok) std::printf("soak: FAIL: RSS grew %.2f %% after the warm-up (bound 5 %%)\n", 100 * growth);
    if (!stall_ok) std::printf("soak: FAIL: %.3f s without a frame (bound %g s)\n", max_gap, o.stall);
    if (!err_ok) std::printf("soak: FAIL: %llu error messages\n", static_cast<unsigned long long>(c.errors.load()));
    if (o.loss > 0 && dropped == 0) std::printf("soak: FAIL: the loss element dropped nothing\n");
    status = mem_ok && stall_ok && err_ok && (o.loss == 0 || dropped > 0) ? 0 : 1;
    if (status == 0) std::printf("soak: PASS\n");
    if (!o.json.empty()) {
      FILE *f = std::fopen(o.json.c_str(), "w");
      if (f) {
        std::fprintf(
            f,
            "{\"duration_s\": %.1f, \"warmup_s\": %g, \"size\": \"%dx%d\", \"fps\": %d, \"loss\": %g,\n"
            " \"rss_kb\": {\"start\": %ld, \"after_warmup\": %.0f, \"end\": %.0f, \"peak\": %ld, "
            "\"growth_pct\": %.3f},\n"
            " \"frames_sent\": %llu, \"keys_sent\": %llu, \"frames_shown\": %llu, \"frames_corrupted\": %llu,\n"
            " \"packets_sent\": %llu, \"packets_through_loss\": %llu, \"packets_dropped\": %llu,\n"
            " \"rtx_requests\": %u, \"rtx_packets\": %u, \"requests_sent\": %llu, \"requests_answered\": "
            "%llu,\n"
            " \"max_gap_s\": %.3f, \"errors\": %llu, \"warnings\": %llu, \"pass\": %s,\n \"rss_samples\": [",
            elapsed, o.warmup, o.width, o.height, o.fps, o.loss, rss.front().second, after_warmup, end, peak,
            100 * growth, static_cast<unsigned long long>(c.frames_sent.load()),
            static_cast<unsigned long long>(c.keys_sent.load()), static_cast<unsigned long long>(c.shown),
            static_cast<unsigned long long>(c.corrupted), static_cast<unsigned long long>(c.packets_sent.load()),
            static_cast<unsigned long long>(c.loss_in.load()), static_cast<unsigned long long>(dropped), rtx.requests,
            rtx.packets, static_cast<unsigned long long>(sent_req), static_cast<unsigned long long>(answered), max_gap,
            static_cast<unsigned long long>(c.errors.load()), static_cast<unsigned long long>(c.warnings.load()),
            status == 0 ? "true" : "false");
        for (size_t i = 0; i < rss.size(); ++i)
          std::fprintf(f, "%s[%.1f, %ld]", i ? ", " : "", rss[i].first, rss[i].second);
        std::fprintf(f, "]}\n");
        std::fclose(f);
      }
    }
    for (GstElement *e : {sink, enc, pay, loss})
      if (e) gst_object_unref(e);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "soak: %s\n", e.what());
    status = 1;
  }
  unlink(cam.c_str());
  return status;
}
