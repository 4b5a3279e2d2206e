// SPDX-License-Identifier: LGPL-2.1-or-later
// Measures a still view's way to the exact image (docs/results/still-views.md):
//   volraysrc is-live=true ! balanceenc latency=L bandwidth=B ! balanceshaper rate=B
//     ! balancedec
// on one view, until balancedec marks a frame exact (GstBalanceExact) or the
// time limit; prints the time from the start (the camera never moves) and the
// bytes sent until then, the first frame's time and bytes, the lossless frames,
// and the sizes of the direct level-7 render (frame-time=0) as PNG (pngenc) and
// as lossless WebP (webpenc lossless=true), whose transfer at B is size / B.
// With "remote" the view is a remote client's request: volraysrc starts at
// another view (azimuth 100, elevation 0) and receives requests on a loopback
// UDP port; once the first frame is decoded, volraynav after balancedec asks
// for the still view (its camera set, as a user turning it), times count from
// then, and only the frames that answer it (a request echo) count.
//   usage: measure_still_exact VOLUME WIDTH HEIGHT BANDWIDTH [LATENCY_MS [LIMIT_S [remote]]]
#include <gio/gio.h>
#include <gst/gst.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

namespace {

struct Run {
  bool remote = false;             // count only the frames that answer a remote request
  std::atomic<bool> shown{false};  // a frame was decoded (the server's own view too)
  std::atomic<guint64> bytes{0}, lossless{0}, frames{0};
  std::atomic<gint64> first_at{0}, exact_at{0};
  guint64 first_bytes = 0, exact_bytes = 0;
  gint64 start = 0;
  std::vector<uint8_t> exact_image;
};

GstPadProbeReturn on_coded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *r = static_cast<Run *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  guint8 flags = 0, echo[4] = {0, 0, 0, 0};
  if (r->remote && (gst_buffer_extract(b, 24, echo, 4) != 4 || (echo[0] | echo[1] | echo[2] | echo[3]) == 0))
    return GST_PAD_PROBE_OK;  // the server's own view, before the request
  if (gst_buffer_extract(b, 16, &flags, 1) == 1 && (flags & 0x02)) ++r->lossless;
  r->bytes += gst_buffer_get_size(b);
  if (r->frames++ == 0) r->first_bytes = r->bytes;
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_decoded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *r = static_cast<Run *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  r->shown = true;
  if (r->remote) {
    // balancedec registers the meta with the first echo it attaches.
    GstCustomMeta *cm = gst_meta_get_info("GstVolrayEcho") ? gst_buffer_get_custom_meta(b, "GstVolrayEcho") : nullptr;
    guint echo = 0;
    if (!cm || !gst_structure_get_uint(gst_custom_meta_get_structure(cm), "echo", &echo) || echo == 0)
      return GST_PAD_PROBE_OK;
  }
  if (r->first_at == 0) r->first_at = g_get_monotonic_time();
  if (r->exact_at == 0 && gst_buffer_get_custom_meta(b, "GstBalanceExact")) {
    r->exact_at = g_get_monotonic_time();
    r->exact_bytes = r->bytes;
    GstMapInfo m;
    if (gst_buffer_map(b, &m, GST_MAP_READ)) {
      r->exact_image.assign(m.data, m.data + m.size);
      gst_buffer_unmap(b, &m);
    }
  }
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn grab(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *out = static_cast<std::vector<uint8_t> *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  GstMapInfo m;
  if (gst_buffer_map(b, &m, GST_MAP_READ)) {
    out->assign(m.data, m.data + m.size);
    gst_buffer_unmap(b, &m);
  }
  return GST_PAD_PROBE_OK;
}

// Runs `desc` until EOS, error, `limit_s` or `done`.
// `tick` (if any) runs every 50 ms while it plays.
void play(GstElement *p, double limit_s, const std::atomic<gint64> *done = nullptr,
          const std::function<void()> &tick = nullptr) {
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  const gint64 end = g_get_monotonic_time() + static_cast<gint64>(limit_s * 1e6);
  while (g_get_monotonic_time() < end && !(done && *done != 0)) {
    if (tick) tick();
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 50 * GST_MSECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (m) {
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError *e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        std::fprintf(stderr, "error: %s\n", e->message);
        g_error_free(e);
      }
      gst_message_unref(m);
      break;
    }
  }
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
}

// gst_parse_launch, exiting on an error: a missing element (the plugins not
// built, GST_PLUGIN_PATH unset) leaves a partial pipeline that never ends.
GstElement *launch(const std::string &desc) {
  GError *e = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &e);
  if (e) {
    std::fprintf(stderr, "%s: %s\n", desc.c_str(), e->message);
    std::exit(2);
  }
  return p;
}

std::vector<uint8_t> once(const std::string &desc, const char *at) {
  GstElement *p = launch(desc);
  std::vector<uint8_t> out;
  GstElement *e = gst_bin_get_by_name(GST_BIN(p), at);
  GstPad *pad = gst_element_get_static_pad(e, "src");
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, grab, &out, nullptr);
  play(p, 300);
  gst_object_unref(pad);
  gst_object_unref(e);
  gst_object_unref(p);
  return out;
}

// A UDP port that was free a moment ago on 127.0.0.1.
guint free_udp_port() {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_DEFAULT, nullptr);
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *sa = g_inet_socket_address_new(lo, 0);
  guint port = 0;
  if (s && g_socket_bind(s, sa, FALSE, nullptr)) {
    GSocketAddress *local = g_socket_get_local_address(s, nullptr);
    port = g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(local));
    g_object_unref(local);
  }
  g_object_unref(sa);
  g_object_unref(lo);
  if (s) {
    g_socket_close(s, nullptr);
    g_object_unref(s);
  }
  return port;
}

}  // namespace

int main(int argc, char **argv) {
  gst_init(&argc, &argv);
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s VOLUME WIDTH HEIGHT BANDWIDTH [LATENCY_MS [LIMIT_S [remote]]]\n", argv[0]);
    return 2;
  }
  const std::string view = std::string("volraysrc location=") + argv[1] + " azimuth=30 elevation=20";
  const std::string caps = std::string(" ! video/x-raw,width=") + argv[2] + ",height=" + argv[3] + ",framerate=30/1";
  const std::string bw = argv[4], latency = argc > 5 ? argv[5] : "150";
  const double limit = argc > 6 ? std::atof(argv[6]) : 60.0;

  const std::vector<uint8_t> ref = once(view + " name=s frame-time=0 num-buffers=1" + caps + " ! fakesink", "s");
  const size_t png = once(view + " frame-time=0 num-buffers=1" + caps + " ! pngenc name=e ! fakesink", "e").size();
  const size_t webp =
      once(view + " frame-time=0 num-buffers=1" + caps + " ! webpenc name=e lossless=true ! fakesink", "e").size();

  Run r;
  r.remote = argc > 7 && std::string(argv[7]) == "remote";
  std::string server = view + " is-live=true", client = " ! fakesink";
  if (r.remote) {
    const std::string port = std::to_string(free_udp_port());
    server = std::string("volraysrc location=") + argv[1] +
             " azimuth=100 elevation=0 is-live=true request-address=127.0.0.1 request-port=" + port;
    client = " ! volraynav name=nav protocol=udp host=127.0.0.1 port=" + port + " ! fakesink";
  }
  const std::string desc = server + caps + " ! balanceenc name=enc latency=" + latency + " bandwidth=" + bw +
                           " ! balanceshaper rate=" + bw + " ! balancedec name=dec" + client;
  GstElement *p = launch(desc);
  GstElement *enc = gst_bin_get_by_name(GST_BIN(p), "enc"), *dec = gst_bin_get_by_name(GST_BIN(p), "dec");
  GstPad *ep = gst_element_get_static_pad(enc, "src"), *dp = gst_element_get_static_pad(dec, "src");
  gst_pad_add_probe(ep, GST_PAD_PROBE_TYPE_BUFFER, on_coded, &r, nullptr);
  gst_pad_add_probe(dp, GST_PAD_PROBE_TYPE_BUFFER, on_decoded, &r, nullptr);
  r.start = g_get_monotonic_time();
  GstElement *nav = r.remote ? gst_bin_get_by_name(GST_BIN(p), "nav") : nullptr;
  bool asked = false;
  play(p, limit, &r.exact_at, [&] {
    if (!nav || asked || !r.shown) return;
    r.start = g_get_monotonic_time();
    g_object_set(nav, "azimuth", 30.0, "elevation", 20.0, nullptr);
    asked = true;
  });
  if (nav) gst_object_unref(nav);
  const bool equal = !r.exact_image.empty() && r.exact_image == ref;
  std::printf("size %sx%s bandwidth %s latency %s%s: first frame %.3f s %lu B; ", argv[2], argv[3], bw.c_str(),
              latency.c_str(), r.remote ? " remote" : "", r.first_at ? (r.first_at - r.start) / 1e6 : -1.0,
              static_cast<unsigned long>(r.first_bytes));
  if (r.exact_at)
    std::printf("exact at %.3f s after %lu B (%lu lossless frames), equal to frame-time=0: %s; ",
                (r.exact_at - r.start) / 1e6, static_cast<unsigned long>(r.exact_bytes),
                static_cast<unsigned long>(r.lossless.load()), equal ? "yes" : "NO");
  else
    std::printf("not exact within %.0f s (%lu B); ", limit, static_cast<unsigned long>(r.bytes.load()));
  std::printf("png %zu B (%.3f s), webp lossless %zu B (%.3f s)\n", png, png / std::atof(bw.c_str()), webp,
              webp / std::atof(bw.c_str()));
  gst_object_unref(ep);
  gst_object_unref(dp);
  gst_object_unref(enc);
  gst_object_unref(dec);
  gst_object_unref(p);
  return r.exact_at && equal ? 0 : 1;
}
