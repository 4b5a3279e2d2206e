// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's controller glue (see the header and docs/design/balanceenc.md).
//
// Clocks: the controller runs on g_get_monotonic_time() in seconds ("now"), as
// the link estimate does (gst/balance_link_feedback.h).  A steered frame's
// request time is the arrival of its iteration 0 minus that iteration's render
// time (when volraysrc began it).
//
// process() picks one of four modes per buffer (the header's list) and one
// short function decides it; the sent frame's emit and bookkeeping are shared
// (send()).  The delivery tracker, the encode cost and the quantization-error
// sample are control/ classes; the messages are built by
// gst/balance_enc_messages.h.
#include "gst/balance_controller_glue.h"

#include "control/frame_request.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "codec/encoder.h"
#include "codec/quant_tables.h"
#include "control/delivery_tracker.h"
#include "control/encode_cost.h"
#include "control/frame_controller.h"
#include "control/quantization_error.h"
#include "control/sigma_tracker.h"
#include "gst/balance_clock.h"
#include "gst/balance_enc_messages.h"
#include "gst/gstvolraymeta.h"
#include "gst/steering.h"

GST_DEBUG_CATEGORY_STATIC(balance_glue_debug);
#define GST_CAT_DEFAULT balance_glue_debug

namespace balance {
namespace {

constexpr int kProbeSliceStep = 4;  // estimated_size() codes 1 slice in 4 (with >= 8 slices)

// How a buffer is handled (the header's list).
enum class Mode {
  kFixed,      // no meta, `quality` 1..100: a plain encoder
  kUnsteered,  // no meta, adaptive: one decision per frame, the alpha only
  kRepeat,     // volraysrc repeating a frame already sent
  kIteration,  // a meta frame: a refinement iteration (or, unsteered, a finished frame)
};

// One buffer's analysis (luma first, chroma when the frame is sized or sent)
// and its size probes, timed for the iteration's cost.
struct FrameWork {
  const FrameInput &in;
  Encoder &enc;
  const uint8_t *levels;  // the meta's, or nullptr: all at full level
  bool analysed = false;
  IterationCost cost;

  void analyse() {
    if (!analysed) enc.analyze(in.rgba, in.stride, levels);
    analysed = true;
    enc.complete_analysis(in.rgba, in.stride);  // the chroma a luma-only analysis left
  }
  // The exact size at alpha.
  double probe(double alpha) {
    const double t0 = monotonic_s();
    analyse();
    const double bytes = static_cast<double>(enc.compressed_size(static_cast<float>(alpha), in.key));
    cost.probe += monotonic_s() - t0;
    return bytes;
  }
  // The periodic probe pairs size an evenly spaced quarter of the slices
  // (codec/encoder.h estimated_size; the final size check stays exact): a probe
  // pair of a 1024x600 frame cost 5 ms of the iteration.
  double estimate(double alpha) {
    const double t0 = monotonic_s();
    analyse();
    const double bytes = static_cast<double>(enc.estimated_size(static_cast<float>(alpha), in.key, kProbeSliceStep));
    cost.probe += monotonic_s() - t0;
    return bytes;
  }
};

}  // namespace

struct ControllerGlue::Impl {
  GstElement *owner;
  ControlSettings settings;
  std::optional<FrameController> ctl;
  ErrorModel model;           // as loaded; the controller gets model.for_frame(pixels)
  double model_pixels = 0.0;  // the frame size the controller's model is for

  // The frame in progress (steered).
  SigmaTracker tracker;
  std::vector<int8_t> applied;        // level the tracker and the encoder's analysis have per block, -1 none
  std::vector<uint8_t> changed;       // per block: its level changed in this iteration
  std::atomic<bool> steering{false};  // we answered volraysrc's steering query (its thread)
  bool in_frame = false;
  guint64 request = 0;
  bool have_sent = false;
  guint64 last_sent_request = 0;
  double last_alpha = 1.0;
  double request_time = 0.0;
  std::vector<uint8_t> full_levels;  // all 7, for frames without a meta
  std::vector<float> zeros;

  // The sent frame whose message is pending until it was pushed: what it
  // reports, kept as values.  The message (a structure of 35 fields and a
  // quantization-error sample, 90 us at 256x150) is built after the push, off
  // the frame's time.
  struct PendingFrame {
    Decision d;  // a sent frame's: it plans no blocks
    bool have_meta = false;
    guint64 request_id = 0, total_rays = 0;
    GstClockTime total_render_time = 0;
    bool repeat = false, key = false;
    size_t bytes = 0;
    LinkReport link;               // as of the decision
    const Encoder *enc = nullptr;  // its coefficients, for the quantization error
  };
  std::optional<PendingFrame> pending;
  double encode_start = 0.0;
  // The clock the frame's final decision counted from (the `now` it passed
  // the controller): what happens after it belongs to the encode cost
  // (control/encode_cost.h).
  double decided_at = 0.0;
  bool pending_repeat = false;  // the frame being pushed repeats a finished one
  double last_send_s = 0.0;     // when the last frame was sent (the lossless byte budget)
  double emit_s = 0.0;          // the final emit of the frame being pushed
  size_t pending_bytes = 0;
  EncodeCostEstimate encode_cost;  // decision to hand-off, transfer excluded

  // The link estimate (balanceenc's LinkFeedback).
  LinkSource link_source;

  // The delivery loop (frame_controller.h, the delivery margin).
  DeliveryTracker delivery;

  Impl(GstElement *o, LinkSource l) : owner(o), link_source(std::move(l)) {}

  ControllerConfig config() const {
    ControllerConfig c;
    c.target_latency_s = std::max(0.0, settings.latency_s);
    c.iteration_time_s = std::max(0.0, settings.iteration_time_s);
    c.encode_time_s = encode_cost.seconds();
    c.sampling = static_cast<SamplingCriterion>(std::clamp(settings.sampling, 0, 3));
    c.interrupt = static_cast<InterruptRule>(std::clamp(settings.interrupt, 0, 3));
    c.fixed_alpha = settings.quality > 0 ? alpha_from_quality(settings.quality) : 0.0;
    c.shorter_iterations = settings.shorter_iterations;
    c.delivery_margin = settings.latency_feedback;
    c.measured_floor = settings.measured_floor;
    return c;
  }

  LinkReport report(double now) const {
    if (link_source) {
      LinkReport r = link_source(now);
      // The client's receive path.  A measured latency (RTCP's or TCP's round
      // trip, halved) is the network's one-way time between the two
      // transports only; the frame is shown after the client's rtpbin,
      // depayloader and decoder have handled it too, which mirror the
      // sender's rtpbin, payloader and the final encode: planned as one more
      // encode cost.  Without it the frames planned to arrive at T arrived up
      // to a few ms after it: eval-bench --feedback over netns, 50-83 % within
      // T with a median lateness of 0.25-0.6 ms per late frame
      // (docs/results/bandwidth.md).  The configured
      // start value (no round trip measured yet) stands for the whole path.
      if (r.latency_measured) r.latency_s += encode_cost.seconds();
      return r;
    }
    LinkReport r;  // no link at all: balanceenc's defaults
    r.bandwidth_Bps = 2e6;
    r.latency_s = 0.005;
    return r;
  }
  LinkEstimate link(double now) const {
    const LinkReport r = report(now);
    return {r.bandwidth_Bps, r.latency_s};
  }

  // The meta of a buffer, where it fits the frame's block grid.
  GstVolrayMeta *usable_meta(GstBuffer *buffer, const Encoder &enc) const {
    GstVolrayMeta *meta = buffer ? gst_buffer_get_volray_meta(buffer) : nullptr;
    if (meta && (meta->levels == nullptr || meta->blocks_x != static_cast<guint>(enc.blocks_x()) ||
                 meta->blocks_y != static_cast<guint>(enc.blocks_y()))) {
      GST_WARNING_OBJECT(owner, "volray meta has %ux%u blocks, frame %dx%d blocks: ignoring it", meta->blocks_x,
                         meta->blocks_y, enc.blocks_x(), enc.blocks_y());
      return nullptr;
    }
    return meta;
  }

  Mode mode(const GstVolrayMeta *meta) const {
    if (meta == nullptr) return settings.quality > 0 ? Mode::kFixed : Mode::kUnsteered;
    if (meta->final && have_sent && meta->request_id == last_sent_request && !(in_frame && request == meta->request_id))
      return Mode::kRepeat;
    return Mode::kIteration;
  }

  void send_plan(GstPad *sinkpad, const GstVolrayMeta *meta, const Decision &d) {
    GstEvent *ev = volray_plan_event_new(meta->request_id, meta->iteration, d.done ? TRUE : FALSE,
                                         d.blocks.empty() ? nullptr : d.blocks.data(), d.blocks.size(),
                                         d.done ? 0 : std::max<uint64_t>(d.ray_budget, 1));
    if (!gst_pad_push_event(sinkpad, ev))
      GST_DEBUG_OBJECT(owner, "plan for request %" G_GUINT64_FORMAT " iteration %u not handled upstream",
                       meta->request_id, meta->iteration);
  }

  // The blocks whose level changed since the last iteration are analysed again
  // (the rest keep their coefficients: a block's pixels change only with its
  // level), and their luma weighted frequencies -- what tools/train-model fits
  // on -- update the tracker.  The cost follows the refined blocks, not the
  // frame size.
  void analyse_refined(const GstVolrayMeta *meta, const FrameInput &in, Encoder &enc) {
    changed.assign(applied.size(), 0);
    for (size_t b = 0; b < applied.size(); ++b) changed[b] = std::min<int>(meta->levels[b], 7) != applied[b];
    // Luma now (the error signal); chroma when the frame is sized or sent.
    enc.analyze_changed(in.rgba, in.stride, meta->levels, changed.data(), true);
    float f[64];
    for (size_t b = 0; b < applied.size(); ++b) {
      if (!changed[b]) continue;
      const int level = std::min<int>(meta->levels[b], 7);
      enc.weighted_frequencies(b, 0, f);
      if (level > applied[b]) tracker.update(b, level, f);
      applied[b] = static_cast<int8_t>(level);
    }
  }

  // The client's newest latency report (GstVolrayMeta, from its requests):
  // once per report, its miss against the arrival planned for that frame.
  void take_report(const GstVolrayMeta *meta) {
    if (!meta) return;
    const double measured = ns_to_s(meta->reported_latency);
    PlannedLink planned;
    if (const std::optional<double> miss = delivery.take_report(meta->reported_request, measured, &planned)) {
      ctl->observe_delivery(*miss, planned);
      GST_LOG_OBJECT(owner, "request %016" G_GINT64_MODIFIER "x: client measured %.2f ms, planned %.2f ms",
                     meta->reported_request, measured * 1e3, (measured - *miss) * 1e3);
    }
  }

  // What the frame about to be sent is planned to take, request to client.
  void plan_arrival(const GstVolrayMeta *meta, double decided_at, size_t bytes) {
    if (!meta || meta->client_request == 0) return;
    const LinkEstimate l = link(decided_at);
    delivery.plan(meta->client_request,
                  DeliveryTracker::planned_arrival(decided_at - request_time, encode_cost.seconds(), l.latency_s,
                                                   l.bandwidth_Bps, static_cast<double>(bytes)),
                  {l.bandwidth_Bps, static_cast<double>(bytes)});
  }

  void begin_steered(const GstVolrayMeta *meta, size_t blocks, double now) {
    tracker.reset(blocks);
    applied.assign(blocks, -1);
    ctl->set_config(config());
    // The latency budget counts from when the request was made (volraysrc's
    // monotonic timestamp); without one, from when rendering began.
    request_time =
        meta->request_time ? static_cast<double>(meta->request_time) / 1e9 : now - ns_to_s(meta->total_render_time);
    ctl->begin_frame(request_time);
    in_frame = true;
    request = meta->request_id;
  }

  // kFixed: a finished image at a fixed quality: nothing to decide, so no size
  // probes and no error predictions (balanceenc used as a plain encoder).
  Decision decide_fixed(double now) {
    in_frame = false;
    request_time = now;
    Decision d;
    d.done = true;
    d.reason = StopReason::SourceFinal;
    d.alpha = d.alpha_next = alpha_from_quality(settings.quality);
    return d;
  }

  // kUnsteered: a finished image per buffer: only the alpha for the byte budget.
  Decision decide_unsteered(FrameWork &w, double now) {
    const size_t n = w.enc.block_count();
    in_frame = false;
    if (full_levels.size() != n) {
      full_levels.assign(n, 7);
      zeros.assign(n, 0.0f);
    }
    ctl->set_config(config());
    request_time = now;
    ctl->begin_frame(now);
    IterationInput it;
    it.now_s = now;
    it.blocks = BlockView{n, full_levels.data(), zeros.data(), zeros.data()};
    it.source_final = true;
    it.link = link(now);
    return ctl->iterate(it, [&w](double a) { return w.probe(a); });
  }

  // kRepeat: volraysrc shows the finished frame again: same picture, same alpha.
  Decision decide_repeat(double now) {
    Decision d;
    d.done = true;
    d.alpha = last_alpha;
    request_time = now;  // answers no request: its latency counts from its arrival
    return d;
  }

  // A repeat of a still view whose image and reference are complete (every
  // block at level 7) goes on losslessly (codec/encoder.h emit_lossless): what
  // the decoder shows converges to volraysrc's level-7 image.  Only repeats:
  // a moving camera makes new requests, never repeats, so never pays for it.
  bool lossless_due(const FrameWork &w, const GstVolrayMeta *meta) const {
    // A fixed quality (the baselines) stays that quality.
    if (settings.quality > 0 || w.in.key || !w.enc.has_reference() || !w.enc.reference_full_level() || !meta)
      return false;
    const size_t n = w.enc.block_count();
    for (size_t b = 0; b < n; ++b)
      if (meta->levels[b] < 7) return false;
    return true;
  }

  // A lossless frame within half the bytes the link carries in the time since
  // the last frame (at most the latency budget): the other half keeps the
  // link's queue short for the frame of the next request.
  FrameResult send_lossless(FrameWork &w, const GstVolrayMeta *meta, double now, std::vector<uint8_t> &out) {
    Encoder &enc = w.enc;
    encode_start = monotonic_s();
    decided_at = std::min(now, encode_start);
    pending_repeat = true;
    const double period = std::clamp(now - last_send_s, 1.0 / 240.0, std::max(settings.latency_s, 1.0 / 240.0));
    const size_t budget = static_cast<size_t>(std::max(1.0, 0.5 * link(now).bandwidth_Bps * period));
    enc.set_request_echo(meta ? balance::request_echo(meta->client_request) : 0u);
    const EncodedFrameInfo info = enc.emit_lossless(w.in.rgba, w.in.stride, budget, out);
    emit_s = monotonic_s() - encode_start;
    last_send_s = now;
    if (info.rows_coded > 0) ctl->report_sent(static_cast<double>(info.size));
    GST_LOG_OBJECT(owner, "lossless frame: %zu rows coded, %zu left, %zu B of %zu, exact %d", info.rows_coded,
                   info.rows_pending, info.size, budget, info.exact);
    PendingFrame p;
    p.d.done = true;
    p.d.alpha = last_alpha;
    p.repeat = true;
    return hold_pending(std::move(p), enc, meta, now, info.size, false);
  }

  // kIteration: one refinement iteration of a steered frame; the plan goes
  // upstream.  Without our answer to the steering query a meta buffer is a
  // finished frame at its levels: one decision, like a frame without a meta.
  // Nothing when the frame refines on; `now` becomes the decision's clock.
  std::optional<Decision> decide_iteration(FrameWork &w, const GstVolrayMeta *meta, GstPad *sinkpad, double &now) {
    const bool steered = steering;
    const size_t n = w.enc.block_count();
    if (!steered || !in_frame || request != meta->request_id || meta->iteration == 0 || applied.size() != n)
      begin_steered(meta, n, now);
    const double t_sigma = monotonic_s();
    analyse_refined(meta, w.in, w.enc);
    w.analysed = true;
    IterationInput it;
    it.now_s = now = monotonic_s();
    w.cost.sigma = now - t_sigma;
    it.blocks = tracker.view();
    it.rays = meta->rays;
    it.render_s = ns_to_s(meta->render_time);
    it.source_final = meta->final || !steered;
    it.link = link(now);
    Decision d = ctl->iterate(
        it, [&w](double a) { return w.probe(a); }, [&w](double a) { return w.estimate(a); });
    w.cost.decide = std::max(0.0, monotonic_s() - now - w.cost.probe);
    GST_LOG_OBJECT(owner,
                   "request %" G_GUINT64_FORMAT " iteration %u: %s, plan %zu blocks / %" G_GUINT64_FORMAT
                   " rays, E_now %.4g E_next %.4g, alpha %.3g -> %.3g, budget %.0f / %.0f B, next %.1f ms, delivery "
                   "margin %.1f ms",
                   meta->request_id, meta->iteration, stop_reason_name(d.reason), d.blocks.size(), d.ray_budget,
                   d.error_now, d.error_next, d.alpha, d.alpha_next, d.budget_now, d.budget_next,
                   d.next_iteration_s * 1e3, d.delivery_margin * 1e3);
    const double t_plan = monotonic_s();
    if (!d.done || (!meta->final && steered)) send_plan(sinkpad, meta, d);
    w.cost.plan = monotonic_s() - t_plan;
    if (settings.post_iterations) gst_element_post_message(owner, iteration_message(owner, *meta, d, w.cost));
    if (!d.done) return std::nullopt;
    in_frame = false;
    return d;
  }

  // The analysed frame at the decided alpha, into `out`; what its message and
  // the encode cost need is kept until it was pushed.  `now`: what the
  // decision counted from.
  FrameResult send(FrameWork &w, const GstVolrayMeta *meta, Decision d, bool repeat, double now,
                   std::vector<uint8_t> &out) {
    Encoder &enc = w.enc;
    w.analyse();
    encode_start = monotonic_s();
    decided_at = std::min(now, encode_start);
    pending_repeat = repeat;
    // Which remote request (back channel) this frame answers, for the client's latency.
    enc.set_request_echo(meta ? balance::request_echo(meta->client_request) : 0u);
    const EncodedFrameInfo info = enc.emit(static_cast<float>(d.alpha), w.in.key, out);
    emit_s = monotonic_s() - encode_start;
    last_send_s = now;
    if (!repeat) plan_arrival(meta, now, info.size);
    if (!repeat) ctl->report_sent(static_cast<double>(info.size));
    last_alpha = d.alpha;
    if (meta) {
      have_sent = true;
      last_sent_request = meta->request_id;
    }
    PendingFrame p;
    p.d = std::move(d);
    p.repeat = repeat;
    return hold_pending(std::move(p), enc, meta, now, info.size, info.key);
  }

  // Keeps the frame just emitted as the pending one (its message is built
  // after the push) and says what to send.
  FrameResult hold_pending(PendingFrame p, const Encoder &enc, const GstVolrayMeta *meta, double now, size_t bytes,
                           bool key) {
    p.have_meta = meta != nullptr;
    if (meta) {
      p.request_id = meta->request_id;
      p.total_rays = meta->total_rays;
      p.total_render_time = meta->total_render_time;
    }
    p.key = key;
    p.bytes = bytes;
    p.link = report(now);
    p.enc = &enc;
    pending = std::move(p);
    pending_bytes = bytes;
    FrameResult r;
    r.send = true;
    r.key = key;
    r.bytes = bytes;
    return r;
  }

  // The pending frame's message, with its times as of the push at `now`.
  void post_frame_message(double now, double handoff) {
    const PendingFrame &p = *pending;
    SentFrameReport r;
    r.decision = &p.d;
    r.steered = p.have_meta && steering;
    r.repeat = p.repeat;
    r.key = p.key;
    r.request_id = p.request_id;
    r.total_rays = p.total_rays;
    r.total_render_time = p.total_render_time;
    r.bytes = p.bytes;
    r.link = p.link;
    r.quantization_error = sampled_quantization_error(*p.enc, p.d.alpha);
    r.target_latency_s = settings.latency_s;
    r.request_time_s = request_time;
    r.delivery_margin_s = ctl ? ctl->delivery_margin() : 0.0;
    r.delivery_miss_s = delivery.last_miss();
    r.encode_time_s = handoff;
    r.elapsed_s = now - request_time;
    r.counters = report(now);
    GstMessage *msg = frame_message(owner, r);
    pending.reset();
    gst_element_post_message(owner, msg);
  }
};

ControllerGlue::ControllerGlue(GstElement *owner, LinkSource link)
    : impl_(std::make_unique<Impl>(owner, std::move(link))) {
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(balance_glue_debug, "balancecontrol", 0, "balanceenc controller");
    g_once_init_leave(&once, 1);
  }
}

ControllerGlue::~ControllerGlue() = default;

std::string ControllerGlue::default_model_path() {
  // Uninstalled use (the plugin loaded from the build tree) reads the source
  // tree's model; an installed plugin its data directory.
  bool uninstalled = false;
  if (GstElementFactory *f = gst_element_factory_find("balanceenc")) {
    if (GstPlugin *p = gst_plugin_feature_get_plugin(GST_PLUGIN_FEATURE(f))) {
      const gchar *file = gst_plugin_get_filename(p);
      uninstalled = file && g_str_has_prefix(file, BALANCE_BUILD_ROOT);
      gst_object_unref(p);
    }
    gst_object_unref(f);
  }
  const char *first = uninstalled ? BALANCE_MODEL_SOURCE_PATH : BALANCE_MODEL_INSTALLED_PATH;
  const char *second = uninstalled ? BALANCE_MODEL_INSTALLED_PATH : BALANCE_MODEL_SOURCE_PATH;
  if (g_file_test(first, G_FILE_TEST_EXISTS) || !g_file_test(second, G_FILE_TEST_EXISTS)) return first;
  return second;
}

void ControllerGlue::load_model(const std::string &path) {
  try {
    impl_->model = ErrorModel::load(path);
    impl_->model_pixels = 0.0;
    impl_->ctl.emplace(impl_->model, impl_->config());
    impl_->in_frame = false;
  } catch (const std::exception &e) {
    throw std::runtime_error("error model \"" + path + "\": " + e.what());
  }
}

bool ControllerGlue::has_model() const { return impl_->ctl.has_value(); }

void ControllerGlue::set_settings(const ControlSettings &s) { impl_->settings = s; }

bool ControllerGlue::answer_steering_query(GstQuery *query) {
  if (!volray_steering_query_is(query)) return false;
  volray_steering_query_set_steering(query, TRUE);
  // The encoder's sparse DCT reads a sparse block's samples only (codec/encoder.h).
  volray_steering_query_set_samples_only(query, TRUE);
  impl_->steering = true;  // the source asks once per stream, before its first buffer
  return true;
}

FrameResult ControllerGlue::process(const FrameInput &in, Encoder &enc, std::vector<uint8_t> &out, GstPad *sinkpad) {
  Impl &m = *impl_;
  if (!m.ctl) throw std::runtime_error("no error model loaded");
  // The error model's RMS factors depend on the frame size (control/error_model.h).
  const double pixels = static_cast<double>(enc.width()) * enc.height();
  if (pixels != m.model_pixels) {
    m.ctl->set_model(m.model.for_frame(pixels));
    m.model_pixels = pixels;
  }
  const GstVolrayMeta *meta = m.usable_meta(in.buffer, enc);
  m.take_report(meta);
  FrameWork w{in, enc, meta ? meta->levels : nullptr, false, {}};
  double now = monotonic_s();
  if (meta && meta->pushed_at) w.cost.handoff = std::max(0.0, now - static_cast<double>(meta->pushed_at) / 1e9);
  const Mode mode = m.mode(meta);
  switch (mode) {
    case Mode::kFixed:
      return m.send(w, meta, m.decide_fixed(now), false, now, out);
    case Mode::kUnsteered:
      return m.send(w, meta, m.decide_unsteered(w, now), false, now, out);
    case Mode::kRepeat:
      if (m.lossless_due(w, meta)) return m.send_lossless(w, meta, now, out);
      return m.send(w, meta, m.decide_repeat(now), true, now, out);
    case Mode::kIteration:
      break;
  }
  std::optional<Decision> d = m.decide_iteration(w, meta, sinkpad, now);
  if (!d) return {};  // refining on: an intermediate iteration
  return m.send(w, meta, std::move(*d), false, now, out);
}

void ControllerGlue::frame_pushed() {
  Impl &m = *impl_;
  const double now = monotonic_s();
  const double handoff = std::max(0.0, now - m.encode_start);
  // Read even for a repeat: the link source polls the transport.
  const double bw = m.link(now).bandwidth_Bps;
  if (!m.pending_repeat)
    m.encode_cost.observe(EncodeCostEstimate::frame_cost(m.encode_start - m.decided_at, m.emit_s, handoff - m.emit_s,
                                                         static_cast<double>(m.pending_bytes), bw),
                          m.settings.latency_s);
  if (m.pending) m.post_frame_message(now, handoff);
}

void ControllerGlue::reset() {
  Impl &m = *impl_;
  m.in_frame = false;
  m.have_sent = false;
  m.pending.reset();
}

void ControllerGlue::stop() {
  reset();
  impl_->steering = false;
}

}  // namespace balance
