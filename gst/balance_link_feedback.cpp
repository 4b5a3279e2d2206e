// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's link feedback (see the header and docs/design/balanceenc.md).
//
// Clock: the estimator runs on g_get_monotonic_time() in seconds ("now").  TWCC
// send / receive times and QoS running times only enter as differences within
// their own clock (control/bandwidth_estimator.h), so they need not share it.
#include "gst/balance_link_feedback.h"

#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "control/rate_sample_pool.h"
#include "gst/balance_clock.h"

GST_DEBUG_CATEGORY_STATIC(balance_link_debug);
#define GST_CAT_DEFAULT balance_link_debug

namespace balance {
namespace {

constexpr size_t kSentRecords = 64;
constexpr double kWalkInterval_s = 2.0;
constexpr int kWalkHops = 8;

// A sent frame, remembered for QoS: its running time and size, and when it left.
struct SentRecord {
  GstClockTime pts_rt = GST_CLOCK_TIME_NONE;
  GstClockTime push_rt = GST_CLOCK_TIME_NONE;
  size_t bytes = 0;
};

}  // namespace

// What IPv4 (20 bytes), UDP (8), the RTP header (12) and the TWCC header
// extension (8) add to the payload that TWCC counts per packet: the estimate
// is measured in the bytes a link carries, so that a stream whose packets
// change size (minimal frames of 60-byte packets, half overhead, then 1.4 kB
// ones) does not read as a link whose rate changes.  Links that count more
// (IPv6, an Ethernet header under tc) differ by 14-20 bytes a packet.
namespace {
constexpr double kPacketOverhead = 48.0;

BandwidthConfig link_config() {
  BandwidthConfig c;
  c.packet_overhead_bytes = kPacketOverhead;
  return c;
}
}  // namespace

// Everything the estimate is made of, shared with the RTCP signal handler.
struct LinkFeedback::State {
  mutable std::mutex lock;
  BandwidthEstimator estimator{link_config()};
  double start_bandwidth = -1.0;
  const char *source = "property";
  std::deque<SentRecord> sent;
  uint64_t twcc_reports = 0, qos_events = 0, rtcp_reports = 0, tcp_reports = 0;
  guint last_rb_lsr = 0, last_rb_seq = 0;

  // TCP: the backlogged rate samples of the frame interval so far, and the
  // latest reading.
  RateSamplePool tcp_rates;
  TransportReport tcp_last;

  void on_twcc(const GstStructure *s, double now);
  void close_tcp_frame(double now);
  void on_qos(GstEvent *event, double now);
  void on_report_block(const GstStructure *stats, double now);
};

// A signal connection to an rtpbin: the element (a reference), the handler,
// the session it is for.
struct LinkFeedback::Connection {
  GstElement *rtpbin = nullptr;
  gulong handler = 0;
  guint session = 0;
  bool explicit_ = false;
};

// What the signal handler holds: its own reference to the state (alive while
// the handler runs, even if the LinkFeedback is gone) and its session.
struct LinkFeedback::Handler {
  std::shared_ptr<State> state;
  guint session = 0;
};

void LinkFeedback::State::on_twcc(const GstStructure *s, double now) {
  const GValue *v = gst_structure_get_value(s, "packets");
  if (v == nullptr) return;
  std::vector<const GValue *> items;
  G_GNUC_BEGIN_IGNORE_DEPRECATIONS
  if (G_VALUE_HOLDS(v, g_value_array_get_type())) {
    GValueArray *a = static_cast<GValueArray *>(g_value_get_boxed(v));
    for (guint i = 0; a && i < a->n_values; ++i) items.push_back(g_value_array_get_nth(a, i));
  } else if (GST_VALUE_HOLDS_ARRAY(v)) {
    for (guint i = 0; i < gst_value_array_get_size(v); ++i) items.push_back(gst_value_array_get_value(v, i));
  } else if (GST_VALUE_HOLDS_LIST(v)) {
    for (guint i = 0; i < gst_value_list_get_size(v); ++i) items.push_back(gst_value_list_get_value(v, i));
  }
  G_GNUC_END_IGNORE_DEPRECATIONS
  std::vector<PacketFeedback> fb;
  fb.reserve(items.size());
  for (const GValue *item : items) {
    if (item == nullptr || !GST_VALUE_HOLDS_STRUCTURE(item)) continue;
    const GstStructure *p = gst_value_get_structure(item);
    guint size = 0;
    guint64 local = GST_CLOCK_TIME_NONE, remote = GST_CLOCK_TIME_NONE;
    gboolean lost = FALSE;
    if (!gst_structure_get_uint(p, "size", &size) || !gst_structure_get_uint64(p, "local-ts", &local) ||
        !GST_CLOCK_TIME_IS_VALID(local))
      continue;  // not a packet we sent with a known time
    gst_structure_get_uint64(p, "remote-ts", &remote);
    gst_structure_get_boolean(p, "lost", &lost);
    PacketFeedback f;
    f.bytes = size;
    f.send_s = ns_to_s(local);
    f.lost = lost || !GST_CLOCK_TIME_IS_VALID(remote);
    f.recv_s = f.lost ? 0.0 : ns_to_s(remote);
    fb.push_back(f);
  }
  if (fb.empty()) return;
  std::lock_guard<std::mutex> g(lock);
  const uint64_t before = estimator.samples();
  estimator.on_packets(fb, now);
  ++twcc_reports;
  if (estimator.samples() != before) source = "twcc";
  // The report's packets and what the estimate made of them, for replaying a
  // run offline (GST_DEBUG=balancelink:7).
  if (gst_debug_category_get_threshold(balance_link_debug) >= GST_LEVEL_TRACE)
    for (const PacketFeedback &f : fb)
      GST_TRACE("%p packet %u %.6f %.6f %d", static_cast<void *>(this), f.bytes, f.send_s, f.recv_s, f.lost);
  GST_LOG(
      "%p twcc at %.6f: %zu packets, estimate %.0f B/s, capacity %.0f B/s, queue %.4f s, state %d, %" G_GUINT64_FORMAT
      " overuses",
      static_cast<void *>(this), now, fb.size(), estimator.estimate(now).bandwidth_Bps, estimator.capacity(),
      estimator.queue_delay(now), static_cast<int>(estimator.delay_state()), estimator.overuse_events());
}

void LinkFeedback::State::on_qos(GstEvent *event, double now) {
  GstQOSType type;
  gdouble proportion;
  GstClockTimeDiff diff;
  GstClockTime ts;
  gst_event_parse_qos(event, &type, &proportion, &diff, &ts);
  if (!GST_CLOCK_TIME_IS_VALID(ts)) return;
  std::lock_guard<std::mutex> g(lock);
  for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
    if (it->pts_rt != ts) continue;
    if (!GST_CLOCK_TIME_IS_VALID(it->push_rt)) return;
    const double arrival = ns_to_s(ts) + static_cast<double>(diff) / 1e9;
    const uint64_t before = estimator.samples();
    estimator.on_lateness(static_cast<double>(it->bytes), ns_to_s(it->push_rt), arrival, now);
    ++qos_events;
    if (estimator.samples() != before) source = "qos";
    return;
  }
}

void LinkFeedback::State::on_report_block(const GstStructure *st, double now) {
  gboolean have_rb = FALSE;
  guint rtt = 0, lost = 0, lsr = 0, seq = 0;
  if (!gst_structure_get_boolean(st, "have-rb", &have_rb) || !have_rb ||
      !gst_structure_get_uint(st, "rb-round-trip", &rtt) || !gst_structure_get_uint(st, "rb-fractionlost", &lost) ||
      !gst_structure_get_uint(st, "rb-lsr", &lsr) || !gst_structure_get_uint(st, "rb-exthighestseq", &seq) || rtt == 0)
    return;
  std::lock_guard<std::mutex> g(lock);
  if (lsr == last_rb_lsr && seq == last_rb_seq) return;  // seen
  last_rb_lsr = lsr;
  last_rb_seq = seq;
  estimator.on_rtcp(rtt / 65536.0, lost / 256.0, now);
  ++rtcp_reports;
}

// rtpbin "on-ssrc-active" (rtpbin's RTCP thread): the source sent an SR or RR.
void LinkFeedback::on_ssrc_active(GstElement *rtpbin, guint session, guint ssrc, gpointer data) {
  const Handler *h = static_cast<const Handler *>(data);
  if (session != h->session) return;
  GObject *internal = nullptr;
  g_signal_emit_by_name(rtpbin, "get-internal-session", session, &internal);
  if (internal == nullptr) return;
  GObject *src = nullptr;
  g_signal_emit_by_name(internal, "get-source-by-ssrc", ssrc, &src);
  g_object_unref(internal);
  if (src == nullptr) return;
  GstStructure *st = nullptr;
  g_object_get(src, "stats", &st, nullptr);
  g_object_unref(src);
  if (st == nullptr) return;
  h->state->on_report_block(st, monotonic_s());
  gst_structure_free(st);
}

void LinkFeedback::free_handler(gpointer data, GClosure *) { delete static_cast<Handler *>(data); }

LinkFeedback::LinkFeedback(GstElement *owner) : owner_(owner), state_(std::make_shared<State>()), tcp_(owner) {
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(balance_link_debug, "balancelink", 0, "balanceenc link feedback");
    g_once_init_leave(&once, 1);
  }
}

LinkFeedback::~LinkFeedback() {
  std::lock_guard<std::mutex> g(conn_lock_);
  disconnect();
}

void LinkFeedback::set_start_bandwidth(double b) {
  std::lock_guard<std::mutex> g(state_->lock);
  if (b == state_->start_bandwidth) return;
  state_->estimator.set_start_bandwidth(b);
  state_->start_bandwidth = b;
}

// Under conn_lock_.
void LinkFeedback::disconnect() {
  if (!conn_) return;
  if (conn_->rtpbin) {
    if (conn_->handler) g_signal_handler_disconnect(conn_->rtpbin, conn_->handler);
    gst_object_unref(conn_->rtpbin);
  }
  conn_.reset();
}

// Under conn_lock_.
void LinkFeedback::connect(GstElement *rtpbin, guint session, bool explicit_) {
  disconnect();
  conn_ = std::make_unique<Connection>();
  conn_->explicit_ = explicit_;
  conn_->session = session;
  if (rtpbin == nullptr) return;
  conn_->rtpbin = GST_ELEMENT(gst_object_ref(rtpbin));
  if (g_signal_lookup("on-ssrc-active", G_OBJECT_TYPE(rtpbin)) == 0) {
    GST_WARNING_OBJECT(owner_, "%s has no on-ssrc-active signal: no RTCP receiver reports", GST_OBJECT_NAME(rtpbin));
    return;
  }
  Handler *h = new Handler{state_, session};
  conn_->handler = g_signal_connect_data(rtpbin, "on-ssrc-active", G_CALLBACK(on_ssrc_active), h, free_handler,
                                         static_cast<GConnectFlags>(0));
  GST_INFO_OBJECT(owner_, "RTCP receiver reports from %s session %u (%s)", GST_OBJECT_NAME(rtpbin), session,
                  explicit_ ? "set" : "found downstream");
}

void LinkFeedback::set_rtpbin(GstElement *rtpbin, guint session) {
  std::lock_guard<std::mutex> g(conn_lock_);
  if (rtpbin == nullptr) {
    disconnect();  // the walk takes over
    next_walk_ = 0.0;
    return;
  }
  connect(rtpbin, session, true);
}

GstElement *LinkFeedback::rtpbin() const {
  std::lock_guard<std::mutex> g(conn_lock_);
  if (!conn_ || !conn_->explicit_ || !conn_->rtpbin) return nullptr;
  return GST_ELEMENT(gst_object_ref(conn_->rtpbin));
}

guint LinkFeedback::rtp_session() const {
  std::lock_guard<std::mutex> g(conn_lock_);
  return conn_ && conn_->explicit_ ? conn_->session : 0;
}

void LinkFeedback::set_tcp_sink(GstElement *sink) { tcp_.set_sink(sink); }

GstElement *LinkFeedback::tcp_sink() const { return tcp_.sink(); }

void LinkFeedback::poll_transport(double now) {
  TransportReport r;
  if (!tcp_.read(&r)) return;
  std::lock_guard<std::mutex> g(state_->lock);
  // The backlog and round trip now; the rate samples wait for the frame's end.
  if (r.delivery_rate_Bps > 0.0) {
    ++state_->tcp_reports;
    if (!r.app_limited) state_->tcp_rates.add(r.delivery_rate_Bps, now);
  }
  r.delivery_rate_Bps = 0.0;
  state_->estimator.on_transport(r, now);
  state_->tcp_last = r;
}

// Under the state's lock.  The kernel's rate samples of a frame interval
// are one sample (control/rate_sample_pool.h says why).
void LinkFeedback::State::close_tcp_frame(double now) {
  const std::optional<double> pooled = tcp_rates.close(now);
  if (!pooled) return;
  TransportReport r = tcp_last;
  r.delivery_rate_Bps = *pooled;
  r.app_limited = false;
  const uint64_t before = estimator.samples();
  estimator.on_transport(r, now);
  if (estimator.samples() != before) source = "tcp";
}

void LinkFeedback::observe_upstream_event(GstEvent *event) {
  const double now = monotonic_s();
  if (GST_EVENT_TYPE(event) == GST_EVENT_QOS) {
    state_->on_qos(event, now);
  } else if (GST_EVENT_TYPE(event) == GST_EVENT_CUSTOM_UPSTREAM) {
    const GstStructure *s = gst_event_get_structure(event);
    if (s && gst_structure_has_name(s, "RTPTWCCPackets")) state_->on_twcc(s, now);
  }
}

// The fallback: an rtpbin send_rtp_sink_N pad downstream of the owner's src
// pad, through elements with exactly one src pad (payloader, queue, ...).
void LinkFeedback::walk_for_rtpbin() {
  GstPad *pad = gst_element_get_static_pad(owner_, "src");
  for (int hop = 0; pad != nullptr && hop < kWalkHops; ++hop) {
    GstPad *peer = gst_pad_get_peer(pad);
    gst_object_unref(pad);
    pad = nullptr;
    if (peer == nullptr) break;
    GstElement *el = gst_pad_get_parent_element(peer);
    gchar *peer_name = gst_pad_get_name(peer);
    gst_object_unref(peer);
    if (el == nullptr) {
      g_free(peer_name);
      break;
    }
    GstElementFactory *f = gst_element_get_factory(el);
    guint id = 0;
    if (f && g_strcmp0(GST_OBJECT_NAME(f), "rtpbin") == 0 && sscanf(peer_name, "send_rtp_sink_%u", &id) == 1) {
      g_free(peer_name);
      connect(el, id, false);
      gst_object_unref(el);
      return;
    }
    g_free(peer_name);
    if (el->numsrcpads == 1) {
      GST_OBJECT_LOCK(el);
      pad = GST_PAD(gst_object_ref(el->srcpads->data));
      GST_OBJECT_UNLOCK(el);
    }
    gst_object_unref(el);
  }
  if (pad) gst_object_unref(pad);
}

void LinkFeedback::frame_sent(GstClockTime pts_rt, size_t bytes) {
  GstClockTime push_rt = GST_CLOCK_TIME_NONE;
  if (GstClock *clock = gst_element_get_clock(owner_)) {
    const GstClockTime base = gst_element_get_base_time(owner_);
    const GstClockTime t = gst_clock_get_time(clock);
    if (GST_CLOCK_TIME_IS_VALID(base) && t >= base) push_rt = t - base;
    gst_object_unref(clock);
  }
  const double now = monotonic_s();
  {
    std::lock_guard<std::mutex> g(state_->lock);
    state_->sent.push_back({pts_rt, push_rt, bytes});
    if (state_->sent.size() > kSentRecords) state_->sent.pop_front();
    state_->close_tcp_frame(now);
  }
  std::lock_guard<std::mutex> g(conn_lock_);
  if (conn_ || now < next_walk_) return;  // connected (or explicitly set), or not yet due
  next_walk_ = now + kWalkInterval_s;
  walk_for_rtpbin();
}

LinkReport LinkFeedback::report(double now) const {
  std::lock_guard<std::mutex> g(state_->lock);
  LinkReport r;
  const LinkEstimate e = state_->estimator.estimate(now);
  r.bandwidth_Bps = e.bandwidth_Bps;
  r.latency_s = e.latency_s;
  r.latency_measured = state_->estimator.latency_measured();
  r.confidence = state_->estimator.confidence(now);
  r.source = state_->source;
  r.twcc_reports = state_->twcc_reports;
  r.qos_events = state_->qos_events;
  r.rtcp_reports = state_->rtcp_reports;
  r.tcp_reports = state_->tcp_reports;
  return r;
}

void LinkFeedback::reset() {
  std::lock_guard<std::mutex> g(conn_lock_);
  if (conn_ && !conn_->explicit_) disconnect();
  next_walk_ = 0.0;
}

}  // namespace balance
