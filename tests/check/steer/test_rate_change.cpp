// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc on a link whose rate changes under the session, and from a wrong
// start value: it must find the rate through TWCC, and the frames must fit it.
//
// Loopback RTP with TWCC as in test_twcc_loopback, through rtpbalancepay /
// rtpbalancedepay, balanceenc's `rtpbin` property set to the sending rtpbin;
// the link is a queue and balanceshaper between the sending rtpbin and its
// udpsink (a router's queue in front of a bottleneck), whose `rate` the test
// changes in PLAYING.  No propagation delay: RTCP bypasses the shaper, so the
// round trip that balanceenc measures would not include it.  The test plays the user as eval-bench does: a new camera
// pose (volraysrc's azimuth) when the previous request's frame has arrived, but
// not before one latency target T after the previous request.
//
// Outcomes come from the balanceenc-frame messages (the request time, the
// estimate) and the arrival of each frame at the receiver (rtpbalancedepay's
// output, by the frame number of its header, which a probe at the sender pairs
// with the message: one message per pushed frame, in order).  The latency of a
// request is its frame's arrival less the message's request-time, both on the
// monotonic clock.  The bounds are on frames and shares, not on the machine's
// speed, and T is generous for the 2-core test machine.
#include <gst/check/gstcheck.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "gst/gstvolraymeta.h"
#include "tests/check/steer/rtp_loopback_util.h"
#include "tests/check/steer/steer_util.h"

using namespace steer_test;

namespace {

// 256x150 at the paper's T: a fully refined frame is about 9 kB, so at kHigh
// (5.4 kB in the budget) and kLow (1.35 kB) the link, not the renderer, limits
// the frames.  A drop to a quarter: the frame planned before it takes 4x as
// long on the link as it was planned to.
constexpr double kT = 0.150;
constexpr double kHigh = 60e3, kLow = 15e3;
constexpr int kMtu = 600;  // packets of a frame, so that their dispersion shows the link
// After a drop: the frames shown before the first within 2 T (measured: 1, the
// frame planned at the old rate, whose report then gives the new one), and the
// share within T of the requests made from 1 s after the drop on.
constexpr int kMaxFramesTo2T = 3;
constexpr double kMinShareInT = 0.95;

double now_s() { return static_cast<double>(g_get_monotonic_time()) / 1e6; }

struct Sent {
  FrameMsg msg;
  double request_time = 0;
  guint64 number = 0;  // frame number, from the sender's probe
};

// What the probes and the bus report, under `lock` (probes run on streaming threads).
struct Observed {
  std::mutex lock;
  std::vector<guint64> numbers;        // frame numbers into rtpbalancepay, in order
  std::map<guint64, double> arrivals;  // frame number -> arrival at the receiver (s)
  guint64 last_request = G_MAXUINT64;  // volraysrc's, to drop repeats of a finished frame
};

// volraysrc repeats a finished frame at its caps rate; as in eval-bench those
// repeats are dropped before the encoder, so every frame answers a request.
GstPadProbeReturn drop_repeats(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *o = static_cast<Observed *>(data);
  GstVolrayMeta *m = gst_buffer_get_volray_meta(GST_PAD_PROBE_INFO_BUFFER(info));
  if (!m) return GST_PAD_PROBE_OK;
  std::lock_guard<std::mutex> g(o->lock);
  if (m->rays == 0 && m->request_id == o->last_request) return GST_PAD_PROBE_DROP;
  o->last_request = m->request_id;
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn note_sent(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *o = static_cast<Observed *>(data);
  guint64 n;
  if (balance_frame_number(GST_PAD_PROBE_INFO_BUFFER(info), &n)) {
    std::lock_guard<std::mutex> g(o->lock);
    o->numbers.push_back(n);
  }
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn note_arrival(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *o = static_cast<Observed *>(data);
  guint64 n;
  if (balance_frame_number(GST_PAD_PROBE_INFO_BUFFER(info), &n)) {
    std::lock_guard<std::mutex> g(o->lock);
    o->arrivals.emplace(n, now_s());
  }
  return GST_PAD_PROBE_OK;
}

// One request of the user and what became of it.
struct Outcome {
  double made = 0;            // when the pose was set (s)
  double latency = INFINITY;  // its frame's arrival less the request time; infinity: never arrived
  double bandwidth = NAN;     // the estimate the frame was planned with
  std::string source;
  guint64 bytes = 0;
};

class RateSession {
 public:
  RateSession(double rate, double start_bandwidth) {
    rtp_sock_ = bound_socket(&rtp_port_), rtcp_sock_ = bound_socket(&rtcp_port_),
    back_sock_ = bound_socket(&back_port_);
    const std::string ext = std::string("extmap-1=(string)") + kTwccUri;
    const int T_ms = static_cast<int>(std::lround(kT * 1000));
    const std::string desc =
        // sender
        "rtpbin name=rbs rtp-profile=avpf "
        "volraysrc name=src is-live=true dataset=supernova dataset-size=32 azimuth=-2 elevation=20 distance=2.2 ! "
        "video/x-raw,format=RGBA,width=256,height=150,framerate=" +
        std::to_string(4000 / T_ms) +
        "/1 ! "
        "balanceenc name=enc quality=0 latency=" +
        std::to_string(T_ms) + " iteration-time=" + std::to_string(kT * 1000 / 15) +
        " bandwidth=" + std::to_string(start_bandwidth) +
        " ! "
        "rtpbalancepay name=pay pt=96 mtu=" +
        std::to_string(kMtu) + " ! application/x-rtp," + ext +
        " ! rbs.send_rtp_sink_0 "
        "rbs.send_rtp_src_0 ! queue max-size-buffers=0 max-size-bytes=0 max-size-time=0 ! "
        "balanceshaper name=link rate=" +
        std::to_string(static_cast<guint64>(rate)) +
        " ! "
        "udpsink name=rtp_out sync=false async=false "
        "rbs.send_rtcp_src_0 ! udpsink name=rtcp_out sync=false async=false "
        "udpsrc name=back_in caps=application/x-rtcp ! rbs.recv_rtcp_sink_0 "
        // receiver
        "rtpbin name=rbr rtp-profile=avpf latency=500 "
        "udpsrc name=rtp_in caps=\"application/x-rtp,media=(string)video,clock-rate=(int)90000,"
        "encoding-name=(string)X-BALANCE,payload=(int)96," +
        ext +
        "\" ! rbr.recv_rtp_sink_0 "
        "rbr. ! rtpbalancedepay name=depay ! balancedec ! fakesink sync=false async=false "
        "udpsrc name=rtcp_in caps=application/x-rtcp ! rbr.recv_rtcp_sink_0 "
        "rbr.send_rtcp_src_0 ! udpsink name=back_out sync=false async=false";
    GError *err = nullptr;
    pipe_ = gst_parse_launch(desc.c_str(), &err);
    fail_unless(pipe_ != nullptr && err == nullptr, "%s", err ? err->message : "");
    set_socket(pipe_, "rtp_in", rtp_sock_);
    set_socket(pipe_, "rtcp_in", rtcp_sock_);
    set_socket(pipe_, "back_in", back_sock_);
    set_port(pipe_, "rtp_out", rtp_port_);
    set_port(pipe_, "rtcp_out", rtcp_port_);
    set_port(pipe_, "back_out", back_port_);
    src_ = gst_bin_get_by_name(GST_BIN(pipe_), "src");
    link_ = gst_bin_get_by_name(GST_BIN(pipe_), "link");
    GstElement *enc = gst_bin_get_by_name(GST_BIN(pipe_), "enc");
    GstElement *rbs = gst_bin_get_by_name(GST_BIN(pipe_), "rbs");
    g_object_set(enc, "rtpbin", rbs, "rtp-session", 0u, nullptr);
    gst_object_unref(rbs);
    gst_object_unref(enc);
    // Feedback about once per frame (as eval-bench sets it, tools/eval-bench/
    // netns_roles.cpp): RTCP every T/4 with room in the RTCP budget for it, and
    // no probation for the sender's first packets.
    for (const char *bin : {"rbs", "rbr"}) {
      GstElement *rb = gst_bin_get_by_name(GST_BIN(pipe_), bin);
      GObject *session = nullptr;
      g_signal_emit_by_name(rb, "get-internal-session", 0u, &session);
      fail_unless(session != nullptr);
      g_object_set(session, "rtcp-min-interval", static_cast<guint64>(kT / 4 * GST_SECOND), "rtcp-fraction", 1e5,
                   "probation", 0u, nullptr);
      g_object_unref(session);
      gst_object_unref(rb);
    }
    probe("src", "src", drop_repeats);
    probe("pay", "sink", note_sent);
    probe("depay", "src", note_arrival);
    bus_ = gst_element_get_bus(pipe_);
    gst_element_set_state(pipe_, GST_STATE_PLAYING);
  }

  ~RateSession() {
    gst_element_set_state(pipe_, GST_STATE_NULL);
    gst_object_unref(bus_);
    gst_object_unref(link_);
    gst_object_unref(src_);
    gst_object_unref(pipe_);
    g_object_unref(rtp_sock_);
    g_object_unref(rtcp_sock_);
    g_object_unref(back_sock_);
  }

  void set_rate(double rate) { g_object_set(link_, "rate", static_cast<guint64>(rate), nullptr); }

  // The user: after the warm-up frame, request after request while
  // `more(k, outcomes so far)`; `before_request(k)` runs when request k is due.
  std::vector<Outcome> play(
      const std::function<bool(int, const std::vector<Outcome> &)> &more,
      const std::function<void(int)> &before_request = [](int) {}) {
    std::vector<Outcome> out;
    double shown = 0;
    fail_unless(await_frame(0, now_s() + 10, shown, nullptr), "no warm-up frame: %s", error_.c_str());
    double last_request = -INFINITY;
    for (int k = 0; more(k, out); ++k) {
      const double at = std::max(last_request + kT, shown);
      while (now_s() < at) g_usleep(500);
      before_request(k);
      Outcome o;
      o.made = last_request = now_s();
      g_object_set(src_, "azimuth", 10.0 + 12.0 * k, nullptr);
      const Sent *s = nullptr;
      double arrived = 0;
      if (await_frame(o.made, o.made + 20 * kT + 5, arrived, &s)) {
        o.latency = arrived - s->request_time;
        o.bandwidth = s->msg.bandwidth, o.source = s->msg.source, o.bytes = s->msg.bytes;
        shown = arrived;
      }
      fail_unless(error_.empty(), "%s", error_.c_str());
      out.push_back(o);
    }
    return out;
  }

 private:
  void probe(const char *element, const char *pad, GstPadProbeCallback cb) {
    GstElement *e = gst_bin_get_by_name(GST_BIN(pipe_), element);
    fail_unless(e != nullptr, "%s", element);
    GstPad *p = gst_element_get_static_pad(e, pad);
    gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, cb, &obs_, nullptr);
    gst_object_unref(p);
    gst_object_unref(e);
  }

  // Reads the bus until the frame of a request made at `made` or later (a
  // message that is not a repeat with that request time) has arrived at the
  // receiver; `arrived` its arrival.  False at `deadline` or on an error.
  bool await_frame(double made, double deadline, double &arrived, const Sent **which) {
    while (now_s() < deadline && error_.empty()) {
      if (GstMessage *m = gst_bus_timed_pop_filtered(
              bus_, 2 * GST_MSECOND, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT))) {
        take(m);
        gst_message_unref(m);
      }
      std::lock_guard<std::mutex> g(obs_.lock);
      for (const Sent &s : sent_) {
        if (s.msg.repeat || s.request_time < made - 0.002) continue;
        auto a = obs_.arrivals.find(s.number);
        if (a == obs_.arrivals.end()) continue;
        arrived = a->second;
        if (which) *which = &s;
        return true;
      }
    }
    return false;
  }

  void take(GstMessage *m) {
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      error_ = e ? e->message : "error";
      g_clear_error(&e);
      return;
    }
    Sent s;
    if (!parse_frame_msg(m, &s.msg)) return;
    fail_unless(s.msg.finite());
    fail_unless(gst_structure_get_double(gst_message_get_structure(m), "request-time", &s.request_time));
    std::lock_guard<std::mutex> g(obs_.lock);
    const size_t i = sent_.size();
    fail_unless(i < obs_.numbers.size(), "a frame message without a frame into the payloader");
    s.number = obs_.numbers[i];
    sent_.push_back(s);
  }

  GSocket *rtp_sock_, *rtcp_sock_, *back_sock_;
  guint rtp_port_ = 0, rtcp_port_ = 0, back_port_ = 0;
  GstElement *pipe_ = nullptr, *src_ = nullptr, *link_ = nullptr;
  GstBus *bus_ = nullptr;
  Observed obs_;
  std::vector<Sent> sent_;  // frame messages in order, with their frame numbers
  std::string error_;
};

}  // namespace

// A drop to a quarter of the rate after 10 requests: the frame planned at the
// old rate is late (about 3 T), the next ones fit the new rate.
GST_START_TEST(test_rate_drop) {
  RateSession s(kHigh, kHigh);
  const int kBefore = 10;
  double dropped = 0;
  const std::vector<Outcome> out = s.play(
      [&](int k, const std::vector<Outcome> &o) {
        // 20 requests made from 1 s after the drop on.
        int late_phase = 0;
        for (const Outcome &x : o) late_phase += dropped > 0 && x.made >= dropped + 1.0 ? 1 : 0;
        return k < 60 && late_phase < 20;
      },
      [&](int k) {
        if (k == kBefore) s.set_rate(kLow), dropped = now_s();
      });
  int to_2T = -1, in_T = 0, after_1s = 0;
  for (size_t i = kBefore; i < out.size(); ++i) {
    if (to_2T < 0 && out[i].latency <= 2 * kT) to_2T = static_cast<int>(i) - kBefore;
    if (out[i].made >= dropped + 1.0) ++after_1s, in_T += out[i].latency <= kT ? 1 : 0;
  }
  std::string trace;
  for (size_t i = 0; i < out.size(); ++i) {
    char b[96];
    std::snprintf(b, sizeof b, "%s%zu: %.0f ms %" G_GUINT64_FORMAT " B est %.3g (%s)", i ? "; " : "", i,
                  out[i].latency * 1000, out[i].bytes, out[i].bandwidth, out[i].source.c_str());
    trace += b;
  }
  g_print(
      "rate drop %.3g -> %.3g B/s, T %.0f ms: back within 2 T after %d frames; %d of %d requests from 1 s "
      "after the drop within T; last estimate %.3g B/s\n  %s\n",
      kHigh, kLow, kT * 1000, to_2T, in_T, after_1s, out.back().bandwidth, trace.c_str());
  fail_unless(to_2T >= 0 && to_2T <= kMaxFramesTo2T, "back within 2 T after %d frames (at most %d): %s", to_2T,
              kMaxFramesTo2T, trace.c_str());
  fail_unless(after_1s >= 20 && in_T >= kMinShareInT * after_1s, "%d of %d requests within T from 1 s after the drop",
              in_T, after_1s);
  // The frames fit because the estimate found the narrower link.
  const Outcome &last = out.back();
  fail_unless(last.source == "twcc" && last.bandwidth > 0.5 * kLow && last.bandwidth < 1.3 * kLow,
              "estimate %.3g B/s (%s) for a %.3g B/s link", last.bandwidth, last.source.c_str(), kLow);
}
GST_END_TEST;

// From a start value `factor` x the rate: within 5 requests the estimate is
// within [0.5, 1.3] of the rate, and it stays there (the last 10 requests),
// whose frames arrive within 2 T.  (Within T is the controller's aim, and on
// this link a frame that fills the budget arrives 0..5 ms either side of it;
// the share within T is reported.)
static void converges_from(double factor) {
  const double rate = kHigh;
  RateSession s(rate, factor * rate);
  const std::vector<Outcome> out = s.play([](int k, const std::vector<Outcome> &) { return k < 20; });
  // The lower bound is the one the estimate is held to from its first second on
  // (0.5 .. 2 of the link, docs/results/bandwidth.md; a request-paced stream
  // reads about 0.5 after an overuse decrease, docs/design/bandwidth-estimation.md 7.9);
  // the upper keeps the frames within the link.  The last 10 requests end
  // about 3 s into the session.
  auto near = [&](const Outcome &o) {
    return o.source == "twcc" && o.bandwidth > 0.5 * rate && o.bandwidth < 1.3 * rate;
  };
  int first = -1, in_T = 0, in_2T = 0;
  bool stays = true;
  for (size_t i = 0; i < out.size(); ++i) {
    if (first < 0 && near(out[i])) first = static_cast<int>(i);
    if (i + 10 < out.size()) continue;
    stays = stays && near(out[i]);
    in_T += out[i].latency <= kT ? 1 : 0, in_2T += out[i].latency <= 2 * kT ? 1 : 0;
  }
  std::string trace;
  for (size_t i = 0; i < out.size(); ++i) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%.3g/%.0fms", i ? " " : "", out[i].bandwidth, out[i].latency * 1000);
    trace += b;
  }
  g_print(
      "start %gx of %.3g B/s: estimate within [0.5, 1.3] of the rate from request %d; last 10: %d within T; "
      "estimate/latency per request: %s\n",
      factor, rate, first, in_T, trace.c_str());
  fail_unless(first >= 0 && first < 5, "start %gx: first estimate near the rate at request %d: %s", factor, first,
              trace.c_str());
  fail_unless(stays, "start %gx: the estimate left [0.5, 1.3] of the rate in the last 10 requests: %s", factor,
              trace.c_str());
  fail_unless(in_2T == 10, "start %gx: %d of the last 10 requests within 2 T: %s", factor, in_2T, trace.c_str());
}

GST_START_TEST(test_start_4x_too_high) { converges_from(4.0); }
GST_END_TEST;

GST_START_TEST(test_start_4x_too_low) { converges_from(0.25); }
GST_END_TEST;

static Suite *rate_change_suite(void) {
  Suite *s = suite_create("rate_change");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_rate_drop);
  tcase_add_test(tc, test_start_4x_too_high);
  tcase_add_test(tc, test_start_4x_too_low);
  return s;
}

GST_CHECK_MAIN(rate_change);
