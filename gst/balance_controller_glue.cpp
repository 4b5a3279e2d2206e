// balanceenc's controller glue (see the header and docs/balanceenc-control.md).
//
// Clocks: the controller runs on g_get_monotonic_time() in seconds ("now"), as
// the link estimate does (gst/balance_link_feedback.h).  A steered frame's
// request time is the arrival of its iteration 0 minus that iteration's render
// time (when volraysrc began it).
#include "gst/balance_controller_glue.h"

#include "control/frame_request.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "codec/encoder.h"
#include "control/frame_controller.h"
#include "control/sigma_tracker.h"
#include "gst/gstvolraymeta.h"
#include "gst/steering.h"

GST_DEBUG_CATEGORY_STATIC(balance_glue_debug);
#define GST_CAT_DEFAULT balance_glue_debug

namespace balance {
namespace {

double monotonic_s() { return static_cast<double>(g_get_monotonic_time()) / 1e6; }

double ns_to_s(GstClockTime t) { return GST_CLOCK_TIME_IS_VALID(t) ? static_cast<double>(t) / 1e9 : 0.0; }

constexpr int kProbeSliceStep = 4;  // estimated_size() codes 1 slice in 4 (with >= 8 slices)

// RMS over blocks of the luma quantization error alpha round(W / alpha) - W in
// table-weighted units (the error model's quantizer, docs/control.md section 1).
// RMS of the luma quantization error in weighted frequencies,
// sqrt(1/64N sum (alpha round(W/alpha) - W)^2), estimated over about
// kQerrBlocks evenly spaced blocks (a diagnostic in the frame message: a full
// pass over a 1024x600 frame costs as much as a third of the encode).
constexpr size_t kQerrBlocks = 256;
double quantization_error(const Encoder &enc, double alpha) {
  const size_t n = enc.block_count();
  if (n == 0) return 0.0;
  const size_t stride = std::max<size_t>(1, n / kQerrBlocks);
  double sum = 0.0;
  size_t used = 0;
  const float inv = static_cast<float>(1.0 / alpha);
  float w[64];
  for (size_t b = 0; b < n; b += stride, ++used) {
    enc.weighted_frequencies(b, 0, w);
    for (float v : w) {
      const float x = v * inv;
      const float e = static_cast<float>(static_cast<int32_t>(x + (x >= 0.0f ? 0.5f : -0.5f))) - x;
      sum += static_cast<double>(e) * e;
    }
  }
  const double r = alpha * std::sqrt(sum / (64.0 * static_cast<double>(used)));
  return std::isfinite(r) ? r : 0.0;
}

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
  // the controller): what happens after it -- the decision's own work (the
  // outlook, shorter plans, the final size checks' encodes) and the emit --
  // is time the plan did not see, so it belongs to the encode cost.
  double decided_at = 0.0;
  bool pending_repeat = false;  // the frame being pushed repeats a finished one
  double emit_s = 0.0;          // the final emit of the frame being pushed
  double encode_s = 0.005;      // decision to hand-off (transfer excluded): median of the last sent frames
  static constexpr size_t kEncodeCosts = 5;
  double encode_costs[kEncodeCosts] = {};
  size_t encode_cost_next = 0;
  size_t pending_bytes = 0;

  // The link estimate (balanceenc's LinkFeedback).
  LinkSource link_source;

  // The delivery loop (frame_controller.h, the delivery margin): the arrival
  // planned for the last frames that answered a remote request, by request
  // tag, and the newest client report already taken.
  struct PlannedArrival {
    guint64 tag = 0;
    double arrival_s = 0.0;  // after the request reached the renderer
  };
  static constexpr size_t kPlannedArrivals = 16;
  PlannedArrival planned[kPlannedArrivals];
  size_t planned_next = 0;
  guint64 last_report = 0;
  double last_miss = NAN;  // the newest miss taken, for the frame message

  Impl(GstElement *o, LinkSource l) : owner(o), link_source(std::move(l)) {}

  ControllerConfig config() const {
    ControllerConfig c;
    c.target_latency_s = std::max(0.0, settings.latency_s);
    c.iteration_time_s = std::max(0.0, settings.iteration_time_s);
    c.encode_time_s = encode_s;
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
      // encode_s.  Without it the frames planned to arrive at T arrived up to
      // a few ms after it: eval-bench --feedback over netns, 50-83 % within T
      // with a median lateness of 0.25-0.6 ms per late frame
      // (docs/results.md, "Bandwidth from the network").  The configured
      // start value (no round trip measured yet) stands for the whole path.
      if (r.latency_measured) r.latency_s += encode_s;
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
    if (!meta || meta->reported_request == 0 || meta->reported_request == last_report) return;
    last_report = meta->reported_request;
    for (const PlannedArrival &p : planned)
      if (p.tag == meta->reported_request) {
        last_miss = ns_to_s(meta->reported_latency) - p.arrival_s;
        ctl->observe_delivery(last_miss);
        GST_LOG_OBJECT(owner, "request %016" G_GINT64_MODIFIER "x: client measured %.2f ms, planned %.2f ms",
                       meta->reported_request, ns_to_s(meta->reported_latency) * 1e3, p.arrival_s * 1e3);
        return;
      }
  }

  // What the frame about to be sent is planned to take, request to client.
  void plan_arrival(const GstVolrayMeta *meta, double decided_at, size_t bytes) {
    if (!meta || meta->client_request == 0) return;
    const LinkEstimate l = link(decided_at);
    const double bw = std::isfinite(l.bandwidth_Bps) && l.bandwidth_Bps > 0.0 ? l.bandwidth_Bps : 1e13;
    const double latency = std::isfinite(l.latency_s) ? std::max(0.0, l.latency_s) : 0.0;
    planned[planned_next++ % kPlannedArrivals] = {
        meta->client_request, (decided_at - request_time) + encode_s + latency + static_cast<double>(bytes) / bw};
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

  GstStructure *message(const PendingFrame &p, double qerr) {
    const Decision &d = p.d;
    const LinkReport &l = p.link;
    const bool repeat = p.repeat;
    const double alpha = d.alpha;
    const size_t bytes = p.bytes;
    return gst_structure_new(
        "balanceenc-frame", "request-id", G_TYPE_UINT64, p.request_id, "steered", G_TYPE_BOOLEAN,
        p.have_meta && steering, "repeat", G_TYPE_BOOLEAN, repeat, "key", G_TYPE_BOOLEAN, p.key, "iterations",
        G_TYPE_UINT, repeat ? 0u : static_cast<guint>(d.iteration + 1), "stop-reason", G_TYPE_STRING,
        repeat ? "repeat" : stop_reason_name(d.reason), "alpha", G_TYPE_DOUBLE, alpha, "quality", G_TYPE_DOUBLE,
        static_cast<double>(quality_from_alpha(static_cast<float>(alpha))), "alpha-next", G_TYPE_DOUBLE, d.alpha_next,
        "error-predicted", G_TYPE_DOUBLE, d.error_now, "error-next", G_TYPE_DOUBLE, d.error_next, "error-quantization",
        G_TYPE_DOUBLE, qerr, "bytes", G_TYPE_UINT64, static_cast<guint64>(bytes), "budget-bytes", G_TYPE_DOUBLE,
        d.budget_now, "predicted-bytes", G_TYPE_DOUBLE, d.predicted_bytes, "render-time", G_TYPE_DOUBLE,
        ns_to_s(p.total_render_time), "rays", G_TYPE_UINT64, p.total_rays, "bandwidth", G_TYPE_DOUBLE, l.bandwidth_Bps,
        "bandwidth-source", G_TYPE_STRING, l.source, "bandwidth-confidence", G_TYPE_DOUBLE, l.confidence,
        "latency-estimate", G_TYPE_DOUBLE, l.latency_s, "target-latency", G_TYPE_DOUBLE, settings.latency_s,
        "transfer-time", G_TYPE_DOUBLE, static_cast<double>(bytes) / l.bandwidth_Bps + l.latency_s, "request-time",
        G_TYPE_DOUBLE, request_time, "delivery-margin", G_TYPE_DOUBLE, ctl ? ctl->delivery_margin() : 0.0,
        "delivery-miss", G_TYPE_DOUBLE, last_miss, "released-margin", G_TYPE_DOUBLE, repeat ? 0.0 : d.released_margin,
        "late-grace", G_TYPE_DOUBLE, repeat ? 0.0 : d.late_grace, nullptr);
  }

  // Where an iteration's time went on this side (seconds), for post-iterations.
  struct IterationCost {
    double handoff = 0, sigma = 0, probe = 0, decide = 0, plan = 0;
  };

  // One controller decision (post-iterations): what Fig. 1 of the paper plots,
  // and the iteration's cost by part (docs/iteration-cost.md).
  void post_iteration(const GstVolrayMeta *meta, const Decision &d, const IterationCost &c) {
    GstStructure *s = gst_structure_new(
        "balanceenc-iteration", "request-id", G_TYPE_UINT64, meta->request_id, "iteration", G_TYPE_UINT,
        meta->iteration, "decision", G_TYPE_STRING, stop_reason_name(d.reason), "done", G_TYPE_BOOLEAN, d.done,
        "error-predicted", G_TYPE_DOUBLE, d.error_now, "error-next", G_TYPE_DOUBLE, d.error_next, "alpha",
        G_TYPE_DOUBLE, d.alpha, "alpha-next", G_TYPE_DOUBLE, d.alpha_next, "budget-bytes", G_TYPE_DOUBLE, d.budget_now,
        "budget-next", G_TYPE_DOUBLE, d.budget_next, "predicted-bytes", G_TYPE_DOUBLE, d.predicted_bytes,
        "planned-blocks", G_TYPE_UINT, static_cast<guint>(d.blocks.size()), "ray-budget", G_TYPE_UINT64,
        static_cast<guint64>(d.ray_budget), "next-iteration-time", G_TYPE_DOUBLE, d.next_iteration_s, "timing-margin",
        G_TYPE_DOUBLE, d.timing_margin, "render-time", G_TYPE_DOUBLE, ns_to_s(meta->render_time), "rays", G_TYPE_UINT64,
        meta->rays, "samples", G_TYPE_UINT64, meta->samples, "error-far", G_TYPE_DOUBLE, d.error_far, "far-time",
        G_TYPE_DOUBLE, d.far_s, nullptr);
    gst_structure_set(s, "time-resolve", G_TYPE_DOUBLE, ns_to_s(meta->resolve_time), "time-output", G_TYPE_DOUBLE,
                      ns_to_s(meta->output_time), "time-plan-wait", G_TYPE_DOUBLE, ns_to_s(meta->plan_wait_time),
                      "time-handoff", G_TYPE_DOUBLE, c.handoff, "time-sigma", G_TYPE_DOUBLE, c.sigma, "time-probe",
                      G_TYPE_DOUBLE, c.probe, "time-decide", G_TYPE_DOUBLE, c.decide, "time-plan", G_TYPE_DOUBLE,
                      c.plan, nullptr);
    gst_element_post_message(owner, gst_message_new_element(GST_OBJECT(owner), s));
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
  const size_t n = enc.block_count();
  // The error model's RMS factors depend on the frame size (control/error_model.h).
  const double pixels = static_cast<double>(enc.width()) * enc.height();
  if (pixels != m.model_pixels) {
    m.ctl->set_model(m.model.for_frame(pixels));
    m.model_pixels = pixels;
  }
  GstVolrayMeta *meta = in.buffer ? gst_buffer_get_volray_meta(in.buffer) : nullptr;
  if (meta && (meta->levels == nullptr || meta->blocks_x != static_cast<guint>(enc.blocks_x()) ||
               meta->blocks_y != static_cast<guint>(enc.blocks_y()))) {
    GST_WARNING_OBJECT(m.owner, "volray meta has %ux%u blocks, frame %dx%d blocks: ignoring it", meta->blocks_x,
                       meta->blocks_y, enc.blocks_x(), enc.blocks_y());
    meta = nullptr;
  }
  const uint8_t *levels = meta ? meta->levels : nullptr;
  m.take_report(meta);
  bool analysed = false;
  auto analyse = [&]() {
    if (!analysed) enc.analyze(in.rgba, in.stride, levels);
    analysed = true;
    enc.complete_analysis(in.rgba, in.stride);  // the chroma a luma-only analysis left
  };
  const bool key = in.key;
  double now = monotonic_s();
  Impl::IterationCost cost;
  if (meta && meta->pushed_at) cost.handoff = std::max(0.0, now - static_cast<double>(meta->pushed_at) / 1e9);
  SizeProbe probe = [&](double alpha) {
    const double t0 = monotonic_s();
    analyse();
    const double bytes = static_cast<double>(enc.compressed_size(static_cast<float>(alpha), key));
    cost.probe += monotonic_s() - t0;
    return bytes;
  };
  // The periodic probe pairs size an evenly spaced quarter of the slices
  // (codec/encoder.h estimated_size; the final size check stays exact): a probe
  // pair of a 1024x600 frame cost 5 ms of the iteration.
  SizeProbe estimate = [&](double alpha) {
    const double t0 = monotonic_s();
    analyse();
    const double bytes = static_cast<double>(enc.estimated_size(static_cast<float>(alpha), key, kProbeSliceStep));
    cost.probe += monotonic_s() - t0;
    return bytes;
  };

  Decision d;
  bool repeat = false;
  if (meta == nullptr && m.settings.quality > 0) {
    // A finished image at a fixed quality: nothing to decide, so no size probes
    // and no error predictions (this is balanceenc used as a plain encoder).
    m.in_frame = false;
    m.request_time = now;
    d.done = true;
    d.reason = StopReason::SourceFinal;
    d.alpha = d.alpha_next = alpha_from_quality(m.settings.quality);
  } else if (meta == nullptr) {
    // A finished image per buffer: only the alpha for the byte budget.
    m.in_frame = false;
    if (m.full_levels.size() != n) {
      m.full_levels.assign(n, 7);
      m.zeros.assign(n, 0.0f);
    }
    m.ctl->set_config(m.config());
    m.request_time = now;
    m.ctl->begin_frame(now);
    IterationInput it;
    it.now_s = now;
    it.blocks = BlockView{n, m.full_levels.data(), m.zeros.data(), m.zeros.data()};
    it.source_final = true;
    it.link = m.link(now);
    d = m.ctl->iterate(it, probe);
  } else if (meta->final && m.have_sent && meta->request_id == m.last_sent_request &&
             !(m.in_frame && m.request == meta->request_id)) {
    // volraysrc shows the finished frame again: same picture, same alpha.
    repeat = true;
    d.done = true;
    d.alpha = m.last_alpha;
    m.request_time = now;  // answers no request: its latency counts from its arrival
  } else {
    // Without our answer to the steering query a meta buffer is a finished
    // frame at its levels: one decision, like a frame without a meta.
    const bool steered = m.steering;
    if (!steered || !m.in_frame || m.request != meta->request_id || meta->iteration == 0 || m.applied.size() != n)
      m.begin_steered(meta, n, now);
    const double t_sigma = monotonic_s();
    m.analyse_refined(meta, in, enc);
    analysed = true;
    IterationInput it;
    it.now_s = now = monotonic_s();
    cost.sigma = now - t_sigma;
    it.blocks = m.tracker.view();
    it.rays = meta->rays;
    it.render_s = ns_to_s(meta->render_time);
    it.source_final = meta->final || !steered;
    it.link = m.link(now);
    d = m.ctl->iterate(it, probe, estimate);
    cost.decide = std::max(0.0, monotonic_s() - now - cost.probe);
    GST_LOG_OBJECT(m.owner,
                   "request %" G_GUINT64_FORMAT " iteration %u: %s, plan %zu blocks / %" G_GUINT64_FORMAT
                   " rays, E_now %.4g E_next %.4g, alpha %.3g -> %.3g, budget %.0f / %.0f B, next %.1f ms",
                   meta->request_id, meta->iteration, stop_reason_name(d.reason), d.blocks.size(), d.ray_budget,
                   d.error_now, d.error_next, d.alpha, d.alpha_next, d.budget_now, d.budget_next,
                   d.next_iteration_s * 1e3);
    const double t_plan = monotonic_s();
    if (!d.done || (!meta->final && steered)) m.send_plan(sinkpad, meta, d);
    cost.plan = monotonic_s() - t_plan;
    if (m.settings.post_iterations) m.post_iteration(meta, d, cost);
    if (!d.done) return {};
    m.in_frame = false;
  }

  // Send: the analysed frame at the decided alpha.
  analyse();
  m.encode_start = monotonic_s();
  m.decided_at = std::min(now, m.encode_start);
  m.pending_repeat = repeat;
  // Which remote request (back channel) this frame answers, for the client's latency.
  enc.set_request_echo(meta ? balance::request_echo(meta->client_request) : 0u);
  const EncodedFrameInfo info = enc.emit(static_cast<float>(d.alpha), key, out);
  m.emit_s = monotonic_s() - m.encode_start;
  if (!repeat) m.plan_arrival(meta, now, info.size);  // `now`: what the decision counted from
  if (!repeat) m.ctl->report_sent(static_cast<double>(info.size));
  m.last_alpha = d.alpha;
  if (meta) {
    m.have_sent = true;
    m.last_sent_request = meta->request_id;
  }
  Impl::PendingFrame p;
  p.d = std::move(d);
  p.have_meta = meta != nullptr;
  if (meta) {
    p.request_id = meta->request_id;
    p.total_rays = meta->total_rays;
    p.total_render_time = meta->total_render_time;
  }
  p.repeat = repeat;
  p.key = info.key;
  p.bytes = info.size;
  p.link = m.report(now);
  p.enc = &enc;
  m.pending = std::move(p);
  m.pending_bytes = info.size;
  FrameResult r;
  r.send = true;
  r.key = info.key;
  r.bytes = info.size;
  return r;
}

void ControllerGlue::frame_pushed() {
  Impl &m = *impl_;
  const double now = monotonic_s();
  const double handoff = std::max(0.0, now - m.encode_start);
  // The controller's encode time is what the frame costs besides its transfer
  // after the decision's clock: the decision's own work and the final size
  // checks (decided_at), the emit, plus the push beyond the frame's expected
  // time on the link.  A link that blocks the push while it carries the frame
  // (balanceshaper, a full socket buffer) would otherwise count the transfer
  // twice, once in the byte budget and once here, and the larger a frame the
  // earlier the next one would stop refining.  Smoothed, bounded so a stalled
  // sink cannot eat the whole latency budget.  Counted from the emit only,
  // the 10 ms decision and 3.5 ms size check of a 1024x600 frame were in no
  // plan, and repeats of a finished frame (a few hundred bytes, 0.6 ms)
  // outnumbered the real frames in the median: the 20 ms encode of a 250 kB
  // frame planned as 0.6-5 ms, frames 8-27 ms late (eval-bench cpu1024 over
  // netns).  So repeats, which no plan waits for, are not counted.
  const double push = std::max(0.0, handoff - m.emit_s);
  const double bw = m.link(now).bandwidth_Bps;
  const double on_link = bw > 0.0 && std::isfinite(bw) ? static_cast<double>(m.pending_bytes) / bw : 0.0;
  const double cost = std::max(0.0, m.encode_start - m.decided_at) + m.emit_s + std::max(0.0, push - on_link);
  if (!m.pending_repeat) {
    // The median of the last frames' costs: one stalled push must not shrink the
    // next frames' byte budgets for many frames (a mean took a dozen to forget it).
    m.encode_costs[m.encode_cost_next++ % Impl::kEncodeCosts] = cost;
    const size_t n = std::min(m.encode_cost_next, Impl::kEncodeCosts);
    double sorted[Impl::kEncodeCosts];
    std::copy(m.encode_costs, m.encode_costs + n, sorted);
    std::nth_element(sorted, sorted + n / 2, sorted + n);
    m.encode_s = std::clamp(sorted[n / 2], 0.0005, std::max(0.0005, 0.5 * m.settings.latency_s));
  }

  if (m.pending) {
    const double elapsed = now - m.request_time;
    GstStructure *s = m.message(*m.pending, quantization_error(*m.pending->enc, m.pending->d.alpha));
    m.pending.reset();
    double transfer = 0.0;
    gst_structure_get_double(s, "transfer-time", &transfer);
    // The counters as of the push (the frame's own feedback comes later).
    const LinkReport l = m.report(now);
    gst_structure_set(s, "encode-time", G_TYPE_DOUBLE, handoff, "elapsed", G_TYPE_DOUBLE, elapsed, "frame-latency",
                      G_TYPE_DOUBLE, elapsed + transfer, "twcc-reports", G_TYPE_UINT64,
                      static_cast<guint64>(l.twcc_reports), "qos-events", G_TYPE_UINT64,
                      static_cast<guint64>(l.qos_events), "rtcp-reports", G_TYPE_UINT64,
                      static_cast<guint64>(l.rtcp_reports), "tcp-reports", G_TYPE_UINT64,
                      static_cast<guint64>(l.tcp_reports), nullptr);
    gst_element_post_message(m.owner, gst_message_new_element(GST_OBJECT(m.owner), s));
  }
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
