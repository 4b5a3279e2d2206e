// SPDX-License-Identifier: LGPL-2.1-or-later
// End to end on loopback RTP with TWCC: volraysrc ! balanceenc ! rtpgstpay (TWCC
// header extension) ! rtpbin (AVPF) ! udpsink 127.0.0.1 -> udpsrc ! rtpbin !
// rtpgstdepay ! balancedec ! fakesink, RTCP both ways.  The receiver's TWCC
// feedback comes back to the sender's rtpbin, which sends RTPTWCCPackets
// upstream to balanceenc: its frame messages must name "twcc" as the source of
// the bandwidth estimate.  The same through the project's payloader
// (rtpbalancepay / rtpbalancedepay) with balanceenc's `rtpbin` property set and
// a tee the fallback walk cannot pass, and on a balanceshaper link wider than
// the stream, at a fixed and at the adaptive quality.  Sockets are bound by the
// test (port 0), so parallel runs cannot collide.
#include <gio/gio.h>
#include <gst/check/gstcheck.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tests/check/steer/rtp_loopback_util.h"
#include "tests/check/steer/steer_util.h"

using namespace steer_test;

static GstPadProbeReturn count_buffers(GstPad *, GstPadProbeInfo *, gpointer data) {
  g_atomic_int_inc(static_cast<gint *>(data));
  return GST_PAD_PROBE_OK;
}

struct LoopbackResult {
  std::vector<FrameMsg> msgs;
  std::vector<double> at;  // per message: seconds since PLAYING
  int twcc_frames = 0, received = 0;
};

// A busy receiver, deterministically: after every `every`-th packet it read,
// the receiving udpsrc's thread is away for `ms` milliseconds (a thread off
// the CPU), so the packets that arrive meanwhile are read, and stamped for
// TWCC, late and at once.  The pattern counts packets, not time.
struct ReceiverStall {
  int every = 0;  // 0: an idle receiver
  int ms = 0;
  gint count = 0;
};

static GstPadProbeReturn stall_receiver(GstPad *, GstPadProbeInfo *, gpointer data) {
  ReceiverStall *st = static_cast<ReceiverStall *>(data);
  if (g_atomic_int_add(&st->count, 1) % st->every == st->every - 1) g_usleep(st->ms * 1000);
  return GST_PAD_PROBE_OK;
}

// The sending side of a loopback run.
struct Sender {
  // Source up to the encoder's caps; empty: volraysrc 64x48, steered by balanceenc.
  std::string source;
  std::string encoder_props;
  bool balance_payloader = false;  // rtpbalancepay / rtpbalancedepay instead of rtpgstpay
  bool tee = false;                // a tee with a second branch between encoder and payloader
  bool set_rtpbin = false;         // balanceenc's `rtpbin` property instead of the walk
  std::string pay_props;           // more rtpbalancepay properties
  ReceiverStall *stall = nullptr;  // a busy receiver
  double seconds = 40.0;           // the longest run
  // RTCP as the session tools send it (tools/common/rtp_session.h): at least
  // every `rtcp_ms` within an RTCP budget of 5 % of `session_bandwidth`.
  guint rtcp_ms = 100;
  double session_bandwidth = 0;  // 0: rtpsession's own
};

// Runs the loopback pipeline until `done(result)` holds (or 40 s).  `link` goes
// between the sending rtpbin and its udpsink (e.g. a bottleneck).
template <typename Done>
static LoopbackResult run_loopback(const std::string &link, double start_bandwidth, Done done,
                                   const Sender &sender = {}) {
  guint rtp_port, rtcp_port, back_port;
  GSocket *rtp_sock = bound_socket(&rtp_port), *rtcp_sock = bound_socket(&rtcp_port),
          *back_sock = bound_socket(&back_port);
  const std::string path = camera_path_file();
  const std::string ext = std::string("extmap-1=(string)\"") + kTwccUri + "\"";
  const std::string source = !sender.source.empty() ? sender.source
                                                    : "volraysrc is-live=true dataset-size=16 camera-path=" + path +
                                                          " ! video/x-raw,width=64,height=48,framerate=20/1";
  const bool bal = sender.balance_payloader;
  const std::string pay = bal ? "rtpbalancepay pt=96 mtu=1400 " + sender.pay_props : "rtpgstpay pt=96 mtu=400";
  const std::string depay = bal ? "rtpbalancedepay" : "rtpgstdepay";
  const std::string rtp_caps = bal ? "media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE"
                                   : "media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST";
  const std::string tee = sender.tee ? " ! tee name=t t. ! queue ! fakesink sync=false async=false t." : "";
  const std::string desc =
      // sender
      "rtpbin name=rbs rtp-profile=avpf " + source +
      " ! balanceenc name=enc bandwidth=" + std::to_string(start_bandwidth) + " " + sender.encoder_props + tee + " ! " +
      pay + " ! application/x-rtp," + ext +
      " ! rbs.send_rtp_sink_0 "
      "rbs.send_rtp_src_0 ! " +
      link +
      " udpsink name=rtp_out sync=false async=false "
      "rbs.send_rtcp_src_0 ! udpsink name=rtcp_out sync=false async=false "
      "udpsrc name=back_in caps=application/x-rtcp ! rbs.recv_rtcp_sink_0 "
      // receiver
      "rtpbin name=rbr rtp-profile=avpf "
      "udpsrc name=rtp_in caps=\"application/x-rtp," +
      rtp_caps + ",payload=(int)96," + ext +
      "\" ! rbr.recv_rtp_sink_0 "
      "rbr. ! " +
      depay +
      " ! balancedec ! fakesink name=sink sync=false "
      "udpsrc name=rtcp_in caps=application/x-rtcp ! rbr.recv_rtcp_sink_0 "
      "rbr.send_rtcp_src_0 ! udpsink name=back_out sync=false async=false";
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  fail_unless(p != nullptr && err == nullptr, "%s", err ? err->message : "");
  set_socket(p, "rtp_in", rtp_sock);
  set_socket(p, "rtcp_in", rtcp_sock);
  set_socket(p, "back_in", back_sock);
  set_port(p, "rtp_out", rtp_port);
  set_port(p, "rtcp_out", rtcp_port);
  set_port(p, "back_out", back_port);
  if (sender.set_rtpbin) {
    GstElement *enc = gst_bin_get_by_name(GST_BIN(p), "enc");
    GstElement *rbs = gst_bin_get_by_name(GST_BIN(p), "rbs");
    g_object_set(enc, "rtpbin", rbs, "rtp-session", 0u, nullptr);
    GstElement *back = nullptr;
    g_object_get(enc, "rtpbin", &back, nullptr);
    fail_unless(back == rbs, "the rtpbin property does not read back");
    gst_object_unref(back);
    gst_object_unref(rbs);
    gst_object_unref(enc);
  }
  // RTCP every 100 ms instead of rtpbin's 5 s minimum, so that receiver reports
  // (round trip) arrive within the test.
  for (const char *bin : {"rbs", "rbr"}) {
    GstElement *rb = gst_bin_get_by_name(GST_BIN(p), bin);
    GObject *session = nullptr;
    g_signal_emit_by_name(rb, "get-internal-session", 0u, &session);
    fail_unless(session != nullptr);
    g_object_set(session, "rtcp-min-interval", static_cast<guint64>(sender.rtcp_ms * GST_MSECOND), nullptr);
    if (sender.session_bandwidth > 0) g_object_set(session, "bandwidth", sender.session_bandwidth, nullptr);
    g_object_unref(session);
    gst_object_unref(rb);
  }
  gint received = 0;
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  GstPad *kp = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(kp, GST_PAD_PROBE_TYPE_BUFFER, count_buffers, &received, nullptr);

  if (sender.stall) {
    GstElement *in = gst_bin_get_by_name(GST_BIN(p), "rtp_in");
    GstPad *pad = gst_element_get_static_pad(in, "src");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, stall_receiver, sender.stall, nullptr);
    gst_object_unref(pad);
    gst_object_unref(in);
  }
  GstBus *bus = gst_element_get_bus(p);
  gst_element_set_state(p, GST_STATE_PLAYING);
  const gint64 start = g_get_monotonic_time();
  LoopbackResult res;
  std::vector<FrameMsg> &msgs = res.msgs;
  int &twcc_frames = res.twcc_frames;
  std::string error;
  const gint64 end = start + static_cast<gint64>(sender.seconds * G_USEC_PER_SEC);
  bool finished = false;
  while (!finished && error.empty() && g_get_monotonic_time() < end) {
    GstMessage *m = gst_bus_timed_pop_filtered(bus, 100 * GST_MSECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    if (!m) continue;
    FrameMsg f;
    if (parse_frame_msg(m, &f)) {
      fail_unless(f.finite());
      msgs.push_back(f);
      res.at.push_back(static_cast<double>(g_get_monotonic_time() - start) / G_USEC_PER_SEC);
      if (f.source == "twcc") ++twcc_frames;
      res.received = g_atomic_int_get(&received);
      finished = done(res);  // once per frame message
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      error = e->message;
      g_clear_error(&e);
    }
    gst_message_unref(m);
  }
  gst_element_set_state(p, GST_STATE_NULL);
  fail_unless(error.empty(), "%s", error.c_str());
  res.received = g_atomic_int_get(&received);
  gst_object_unref(kp);
  gst_object_unref(sink);
  gst_object_unref(bus);
  gst_object_unref(p);
  g_object_unref(rtp_sock);
  g_object_unref(rtcp_sock);
  g_object_unref(back_sock);
  unlink(path.c_str());
  return res;
}

GST_START_TEST(test_twcc_loopback) {
  // Until a few frames were planned with the feedback's estimate, decoded, and
  // planned with a latency estimate from RTCP.
  LoopbackResult r = run_loopback("", 1e9, [](const LoopbackResult &r) {
    return r.twcc_frames >= 5 && r.received >= 5 && r.msgs.back().latency < 0.005;
  });
  const std::vector<FrameMsg> &msgs = r.msgs;
  const int twcc_frames = r.twcc_frames;
  fail_unless(twcc_frames >= 5, "%d of %zu frames planned with a TWCC estimate", twcc_frames, msgs.size());
  const FrameMsg &last = msgs.back();
  fail_unless(last.twcc > 0 && last.source == "twcc");
  // RTCP receiver reports replaced the 5 ms start value of the one-way latency
  // with half the loopback's round trip.
  fail_unless(last.rtcp > 0, "no RTCP receiver report reached balanceenc");
  fail_unless(last.latency < 0.005, "latency estimate %g s", last.latency);
  // The start value was 1 GB/s: the estimate now comes from the loopback's
  // feedback, a finite rate below the start value's clamp.
  fail_unless(last.bandwidth > 0 && std::isfinite(last.bandwidth));
  fail_unless(r.received > 0, "the receiver decoded nothing");
  GST_INFO("%zu frames, %d with the TWCC estimate; last: %.3g B/s, %" G_GUINT64_FORMAT
           " TWCC reports, %" G_GUINT64_FORMAT " RTCP reports, alpha %.3f, %d frames decoded",
           msgs.size(), twcc_frames, last.bandwidth, last.twcc, last.rtcp, last.alpha, r.received);
  g_print("twcc loopback: %zu frames, %d with the TWCC estimate; last estimate %.3g B/s, %" G_GUINT64_FORMAT
          " TWCC reports, %" G_GUINT64_FORMAT " RTCP reports (latency %.2g s), alpha %.3f, %d frames decoded\n",
          msgs.size(), twcc_frames, last.bandwidth, last.twcc, last.rtcp, last.latency, last.alpha, r.received);
}
GST_END_TEST;

// A 200 kB/s bottleneck (a queue in front of balanceshaper, as a router's
// queue: the sender's packets leave in bursts, the link spreads them) with a
// start value of 20 MB/s: the estimate must come down to the link's rate.
GST_START_TEST(test_twcc_bottleneck) {
  const double rate = 2e5;
  const std::string link = "queue max-size-buffers=0 max-size-bytes=0 max-size-time=0 ! balanceshaper rate=" +
                           std::to_string(static_cast<guint64>(rate)) + " delay=5000000 !";
  int in_range = 0;
  LoopbackResult r = run_loopback(link, 2e7, [&](const LoopbackResult &r) {
    if (r.msgs.empty()) return false;
    const FrameMsg &f = r.msgs.back();
    in_range = (f.source == "twcc" && f.bandwidth > 0.3 * rate && f.bandwidth < 1.5 * rate) ? in_range + 1 : 0;
    return in_range >= 5 && r.received >= 5;
  });
  fail_unless(!r.msgs.empty());
  const FrameMsg &last = r.msgs.back();
  fail_unless(in_range >= 5, "estimate %.3g B/s (%s) for a %.3g B/s link after %zu frames", last.bandwidth,
              last.source.c_str(), rate, r.msgs.size());
  for (const FrameMsg &f : r.msgs) fail_unless(f.finite());
  g_print("twcc bottleneck %.3g B/s: estimate %.3g B/s after %zu frames, alpha %.3f, %" G_GUINT64_FORMAT
          " B last frame, %d decoded\n",
          rate, last.bandwidth, r.msgs.size(), last.alpha, last.bytes, r.received);
}
GST_END_TEST;

static const char *kSnow =
    "videotestsrc is-live=true pattern=snow ! video/x-raw,format=RGBA,width=256,height=150,framerate=20/1";

// rtpbalancepay carries the TWCC extension (extmap-1 downstream of it), the
// feedback reaches balanceenc through a tee, and RTCP receiver reports come
// from the rtpbin set in the `rtpbin` property: the walk downstream for an
// rtpbin stops at the tee's two src pads.
GST_START_TEST(test_twcc_rtpbalancepay_explicit_rtpbin) {
  Sender s;
  s.source = kSnow;
  s.encoder_props = "quality=50";
  s.balance_payloader = true;
  s.tee = true;
  s.set_rtpbin = true;
  // Until the reports also gave a round trip: under load the first receiver
  // report can arrive before any sender report, and carries none.
  LoopbackResult r = run_loopback(
      "", 1e9,
      [](const LoopbackResult &r) {
        return r.twcc_frames >= 5 && r.received >= 5 && r.msgs.back().rtcp > 0 && r.msgs.back().latency != 0.005;
      },
      s);
  const FrameMsg &last = r.msgs.back();
  fail_unless(r.twcc_frames >= 5 && last.source == "twcc", "%d frames planned with a TWCC estimate", r.twcc_frames);
  fail_unless(last.rtcp > 0, "no RTCP receiver report reached balanceenc through its rtpbin property");
  // The one-way latency from the receiver reports on loopback: measured
  // 0.3 ms unloaded (docs/design/balanceenc.md), 5.6 ms at load average 11,
  // where the former bound (below the 5 ms start value) failed.  Bound: not
  // the start value any more (the reports set it) and below 50 ms.
  fail_unless(last.latency != 0.005 && last.latency < 0.05, "latency estimate %g s", last.latency);
  fail_unless(std::isfinite(last.bandwidth) && last.bandwidth > 0);
  fail_unless(r.received >= 5);
  g_print(
      "twcc rtpbalancepay, rtpbin property: %zu frames, %d with the TWCC estimate, last %.3g B/s, "
      "%" G_GUINT64_FORMAT " RTCP reports (latency %.2g s), %d decoded\n",
      r.msgs.size(), r.twcc_frames, last.bandwidth, last.rtcp, last.latency, r.received);
}
GST_END_TEST;

// A 1 MB/s balanceshaper link (a queue in front) through rtpbalancepay: once
// with 22 kB frames at 20 fps (about 0.45 MB/s, a link twice as wide as the
// stream: the bursts' dispersion must still read the link) and once with the
// adaptive alpha (latency 50 ms, one frame interval, so that frames do not
// overlap on the link), from a start value 4x too high.  balanceshaper's own rate is below `rate` for back-to-back
// packets (each waits out the shaper thread's wake-up): about 0.85 MB/s of
// payload for 1400-byte packets on the loaded 2-core test machine, so the range
// is 0.6 .. 1.1 of `rate` for 5 frames in a row.
static void shaped_rtpbalancepay(const char *props, double start, const char *what) {
  const double rate = 1e6;
  const std::string link = "queue max-size-buffers=0 max-size-bytes=0 max-size-time=0 ! balanceshaper rate=" +
                           std::to_string(static_cast<guint64>(rate)) + " !";
  Sender s;
  s.source = kSnow;
  s.encoder_props = props;
  s.balance_payloader = true;
  s.set_rtpbin = true;
  int in_range = 0;
  LoopbackResult r = run_loopback(
      link, start,
      [&](const LoopbackResult &r) {
        const FrameMsg &f = r.msgs.back();
        in_range = (f.source == "twcc" && f.bandwidth > 0.6 * rate && f.bandwidth < 1.1 * rate) ? in_range + 1 : 0;
        return in_range >= 5 && r.received >= 5;
      },
      s);
  const FrameMsg &last = r.msgs.back();
  fail_unless(in_range >= 5, "%s: estimate %.3g B/s (%s) for a %.3g B/s link after %zu frames", what, last.bandwidth,
              last.source.c_str(), rate, r.msgs.size());
  for (const FrameMsg &f : r.msgs) fail_unless(f.finite());
  double bytes = 0;
  for (size_t i = r.msgs.size() - 5; i < r.msgs.size(); ++i) bytes += r.msgs[i].bytes;
  g_print(
      "twcc rtpbalancepay %s, %.3g B/s link: estimate %.3g B/s after %zu frames (last 5 frames %.0f B "
      "each), %d decoded\n",
      what, rate, last.bandwidth, r.msgs.size(), bytes / 5, r.received);
}

GST_START_TEST(test_twcc_rtpbalancepay_wider_link) { shaped_rtpbalancepay("quality=50", 2e6, "below the link"); }
GST_END_TEST;

GST_START_TEST(test_twcc_rtpbalancepay_adaptive) { shaped_rtpbalancepay("quality=0 latency=50", 4e6, "adaptive"); }
GST_END_TEST;

// The estimate's bounds on a shaped link (a queue in front of balanceshaper,
// as a router's queue), from a start value `start` x the link's rate: the
// frames planned from 1 s on within 0.5 .. 2 of the link, and from 4 s on
// within 30 % of it.  The link counts RTP packets (headers and the TWCC
// extension: 20 of 1400 bytes, more of a frame's last, shorter packet), the
// estimate payload bytes, so the ratio of a stream of full packets is 0.986.
// Asserted: 95 % of the frames from 1 s on within 0.5 .. 2, and from 4 s on
// the median error within 30 % and 90 % of the frames within it.  On the
// shared 2-core test machine a frame or two after a stall of the whole
// process (not only the receiver's) still leave the bounds
// (docs/results/bandwidth.md has the per-frame extremes).
struct Bounds {
  double min1 = 1e9, max1 = 0;  // estimate / link from 1 s on
  double in1 = 0;               // share of those within 0.5 .. 2
  double med4 = 0, max4 = 0;    // |estimate / link - 1| from 4 s on: median, largest
  double in4 = 0;               // share of those within 30 %
  size_t frames = 0;
};

static Bounds estimate_bounds(const LoopbackResult &r, double rate, const char *what) {
  Bounds b;
  std::vector<double> err4;
  g_print("%s: estimate / link, median per 0.5 s:", what);
  std::vector<double> bin;
  double bin_end = 0.5;
  size_t in1 = 0;
  for (size_t i = 0; i <= r.msgs.size(); ++i) {
    if (i == r.msgs.size() || r.at[i] >= bin_end) {
      if (!bin.empty()) {
        std::sort(bin.begin(), bin.end());
        g_print(" %.2f", bin[bin.size() / 2]);
      } else {
        g_print(" -");
      }
      bin.clear();
      if (i == r.msgs.size()) break;
      while (r.at[i] >= bin_end) bin_end += 0.5;
    }
    const double x = r.msgs[i].bandwidth / rate;
    bin.push_back(x);
    if (r.at[i] >= 1.0) {
      b.min1 = std::min(b.min1, x);
      b.max1 = std::max(b.max1, x);
      if (x >= 0.5 && x <= 2.0) ++in1;
      ++b.frames;
    }
    if (r.at[i] >= 4.0) err4.push_back(std::fabs(x - 1.0));
  }
  std::sort(err4.begin(), err4.end());
  if (b.frames) b.in1 = static_cast<double>(in1) / b.frames;
  if (!err4.empty()) {
    b.med4 = err4[err4.size() / 2];
    b.max4 = err4.back();
    b.in4 = static_cast<double>(std::upper_bound(err4.begin(), err4.end(), 0.3) - err4.begin()) / err4.size();
  }
  g_print(
      "\n%s: %zu frames from 1 s: min %.2f max %.2f, %.1f %% within 0.5 .. 2; from 4 s: median error %.1f %%, "
      "largest %.1f %%, %.1f %% within 30 %%\n",
      what, b.frames, b.min1, b.max1, 100 * b.in1, 100 * b.med4, 100 * b.max4, 100 * b.in4);
  return b;
}

static void shaped_bounds(double rate, double start_factor, const char *source, const char *props, ReceiverStall *stall,
                          const char *what) {
  const std::string link = "queue max-size-buffers=0 max-size-bytes=0 max-size-time=0 ! balanceshaper rate=" +
                           std::to_string(static_cast<guint64>(rate)) + " !";
  Sender s;
  if (source) s.source = source;
  s.encoder_props = props;
  s.balance_payloader = true;
  s.set_rtpbin = true;
  s.stall = stall;
  s.seconds = 30.0;
  // As the session tools and eval-bench set it for T = 50 ms: RTCP at least
  // every T / 4 within 100 kB/s (rtpsession's default 5 % of the stream's
  // bandwidth held TWCC feedback back for 0.2 to 0.25 s at 60 kB/s).
  s.rtcp_ms = 12;
  s.session_bandwidth = 2e6;
  if (const char *extra = g_getenv("BOUNDS_PAY_PROPS")) s.pay_props = extra;
  const double run_s = 8.0;
  LoopbackResult r = run_loopback(
      link, start_factor * rate, [&](const LoopbackResult &r) { return r.at.back() >= run_s; }, s);
  fail_unless(!r.msgs.empty() && r.at.back() >= run_s, "%s: the run ended after %zu frames", what, r.msgs.size());
  const Bounds b = estimate_bounds(r, rate, what);
  fail_unless(b.frames >= 10, "%s: %zu frames from 1 s on", what, b.frames);
  // The bounds for every case, the stalling receivers included:
  // 95 % of the frames from 1 s on within 0.5 .. 2 of the link, and from 4 s
  // on the median within 30 % with 90 % of the frames (a burst whose tail a
  // stalled receiver read at once is no sample, control/packet_groups.h).
  const double in1 = 0.95, in4 = 0.9;
  fail_unless(b.in1 >= in1, "%s: %.1f %% of the frames from 1 s on within 0.5 .. 2 of the link (%.2f .. %.2f)", what,
              100 * b.in1, b.min1, b.max1);
  fail_unless(b.med4 <= 0.3 && b.in4 >= in4, "%s: from 4 s on median error %.1f %%, %.1f %% of the frames within 30 %%",
              what, 100 * b.med4, 100 * b.in4);
}

// 60 kB/s, started 4x too high: volraysrc steered by balanceenc renders the
// next frame at once, so without pacing its minimal frames flood the link.
static const double kSlow = 6e4, kWide = 2e6;
static const char *kSlowProps = "quality=0 latency=50";

GST_START_TEST(test_bounds_slow_idle) { shaped_bounds(kSlow, 4, nullptr, kSlowProps, nullptr, "60 kB/s idle"); }
GST_END_TEST;

// The busy receiver: away 20 ms after every 4th packet (at 60 kB/s of 1400-byte
// packets about 11 stalls a second, a quarter of the time).
GST_START_TEST(test_bounds_slow_busy) {
  ReceiverStall st{4, 20};
  shaped_bounds(kSlow, 4, nullptr, kSlowProps, &st, "60 kB/s busy");
}
GST_END_TEST;

// 2 MB/s, wider than the stream (22 kB frames at 20 fps, 0.45 MB/s), from 4x.
GST_START_TEST(test_bounds_wide_idle) { shaped_bounds(kWide, 4, kSnow, "quality=50", nullptr, "2 MB/s idle"); }
GST_END_TEST;

// Away 20 ms after every 37th packet (about 9 stalls a second at 0.45 MB/s of
// 1400-byte packets, in every second or third frame of 16 packets, at a
// different place in it each time).
GST_START_TEST(test_bounds_wide_busy) {
  ReceiverStall st{37, 20};
  shaped_bounds(kWide, 4, kSnow, "quality=50", &st, "2 MB/s busy");
}
GST_END_TEST;

static Suite *twcc_suite(void) {
  Suite *s = suite_create("twcc_loopback");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 90);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_twcc_loopback);
  tcase_add_test(tc, test_twcc_bottleneck);
  tcase_add_test(tc, test_twcc_rtpbalancepay_explicit_rtpbin);
  tcase_add_test(tc, test_twcc_rtpbalancepay_wider_link);
  tcase_add_test(tc, test_twcc_rtpbalancepay_adaptive);
  TCase *bounds = tcase_create("bounds");
  tcase_set_timeout(bounds, 90);
  suite_add_tcase(s, bounds);
  tcase_add_test(bounds, test_bounds_slow_idle);
  tcase_add_test(bounds, test_bounds_slow_busy);
  tcase_add_test(bounds, test_bounds_wide_idle);
  tcase_add_test(bounds, test_bounds_wide_busy);
  return s;
}

GST_CHECK_MAIN(twcc);
