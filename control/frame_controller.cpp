// SPDX-License-Identifier: LGPL-2.1-or-later
// See frame_controller.h for the loop.
#include "control/frame_controller.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "control/frame_error.h"
#include "control/rate_clamp.h"

namespace balance {

namespace {

double sane_time(double v, double fallback) { return std::isfinite(v) && v >= 0.0 ? v : fallback; }

ControllerConfig sanitize(ControllerConfig c) {
  const ControllerConfig d;
  c.target_latency_s = sane_time(c.target_latency_s, d.target_latency_s);
  c.iteration_time_s = sane_time(c.iteration_time_s, d.iteration_time_s);
  c.encode_time_s = sane_time(c.encode_time_s, d.encode_time_s);
  if (!(c.bandwidth_safety > 0.0 && c.bandwidth_safety <= 1.0)) c.bandwidth_safety = 1.0;
  c.fixed_alpha = std::isfinite(c.fixed_alpha) && c.fixed_alpha > 0.0 ? clamp_alpha(c.fixed_alpha) : 0.0;
  c.probe_interval = std::max(c.probe_interval, 1);
  c.max_iterations = std::max(c.max_iterations, 1);
  return c;
}

// Root mean square of per-block predictions.
template <typename F>
double rms(size_t n, F &&sigma) {
  if (n == 0) return 0.0;
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double v = sigma(i);
    s += v * v;
  }
  return std::sqrt(s / n);
}

// Iteration timing: the ratio measured / predicted wall time is clamped (one
// stall must not freeze the controller for many frames) and averaged with
// this gain (about the last 5 iterations).
constexpr double kMinTimingRatio = 0.2, kMaxTimingRatio = 4.0, kTimingGain = 0.2;
constexpr double kStartTimingDev = 0.25;  // the deviation the margin starts from

}  // namespace

FrameController::FrameController(ErrorModel model, const ControllerConfig &config)
    : model_(std::move(model)), cfg_(sanitize(config)), next_cfg_(cfg_), throughput_(cfg_.start_throughput_rays_per_s) {
  if (cfg_.fixed_alpha > 0.0) alpha_ = probe_centre_ = final_alpha_ = cfg_.fixed_alpha;
}

void FrameController::set_config(const ControllerConfig &config) { next_cfg_ = sanitize(config); }

// One iterate() call: its inputs, the times it plans with, the plan and the
// decision as the passes revise them.
struct FrameController::Iteration {
  Iteration(const IterationInput &input, const SizeProbe &final_probe, const SizeProbe &estimate)
      : in(input), probe(final_probe), pair_probe(estimate ? estimate : final_probe) {}
  const IterationInput &in;
  const SizeProbe &probe;       // the final size check
  const SizeProbe &pair_probe;  // the periodic probe pairs (the estimate where given)
  BlockView ev;                 // the blocks as the errors see them
  bool adaptive = true;         // no fixed alpha
  double elapsed = 0.0, target = 0.0, time_left = 0.0;
  double fn = 0.0;  // the frame's frequency count now
  Decision d;
  // The plan for the next iteration, the ray budget it was made for, its
  // planned duration (margin included) and its blocks as flags.
  std::optional<PlanRanking> ranking;  // one ranking for every budget tried
  uint64_t budget = 0;
  SamplingPlan plan;
  double next_planned_s = 0.0;
  std::vector<uint8_t> advanced;
  ByteBudgets bb;
  // E of the blocks as they are depends on alpha only, and the passes ask it
  // at the same alpha again and again: the last one is kept.
  double memo_alpha = NAN, memo_error = NAN;
};

void FrameController::begin_frame(double request_time_s) {
  // A frame that learned nothing of its iteration times (it stopped before a
  // second measured iteration) counts as one nominal observation: the margin
  // relaxes towards its start value, so a margin raised by a stall cannot keep
  // every later frame from refining (they would never measure an iteration).
  if (!margin_updated_) {
    timing_ratio_ += kTimingGain * (1.0 - timing_ratio_);
    timing_dev_ += kTimingGain * (kStartTimingDev - timing_dev_);
  }
  margin_updated_ = false;
  cfg_ = next_cfg_;
  plan_delivery_margin();
  t0_ = std::isfinite(request_time_s) ? request_time_s : 0.0;
  last_now_ = t0_;
  iteration_ = 0;
  in_frame_ = true;
  blocks_ = 0;
  sizes_.new_frame();
  predicted_wall_s_ = 0.0;  // the first iteration includes the wait for the renderer
}

void FrameController::plan_delivery_margin() {
  margin_s_ = median_miss_s_ = 0.0;
  if (!cfg_.delivery_margin) return;
  // The misses planned again with the link estimate of now (header).
  double kept[kDeliverySamples];
  size_t n = 0;
  const double now_bw = link_bandwidth_Bps_;
  const bool judge = std::isfinite(now_bw) && now_bw > 0.0;
  for (size_t i = 0; i < misses_.size(); ++i) {
    const DeliveryMiss &m = misses_[i];
    const double planned_bw = m.plan.bandwidth_Bps, bytes = m.plan.bytes;
    double miss = m.miss_s;
    if (judge && std::isfinite(planned_bw) && planned_bw > 0.0) {
      if (std::isfinite(bytes) && bytes > 0.0)
        miss -= transfer_time_s(bytes, now_bw) - transfer_time_s(bytes, planned_bw);
      if (planned_bw > now_bw * kDeliveryBandwidthRatio) miss = std::min(miss, 0.0);
    }
    kept[n++] = miss;
  }
  if (n < kMinDeliverySamples) return;
  // The kDeliveryQuantile-th order statistic, rounded up (with 5 to 19
  // samples: the largest, with 32: the second largest).
  // Signed: frames that land early by a steady amount (the plan counts a
  // link latency the path does not have -- without a measured round trip
  // it is the estimator's 5 ms start value) give that time back, down to
  // their own q95, so 95 % still land by T.  Clamped at 0 instead, the
  // cpu scale over netns kept 3.4-4.9 ms of its 60 ms unused in every
  // frame (eval-bench, misses -2.0 .. -5.0 ms, docs/results/evaluation.md).
  const double cap = kMaxDeliveryShare * cfg_.target_latency_s;
  margin_s_ = std::clamp(upper_quantile(kept, n, kDeliveryQuantile), -cap, cap);
  // The median (upper), for a frame that runs out of time (rebudget_time_up).
  median_miss_s_ = std::clamp(upper_median(kept, n), -cap, margin_s_);
}

Decision FrameController::iterate(const IterationInput &in, const SizeProbe &probe, const SizeProbe &estimate) {
  const BlockView &v = in.blocks;
  if (v.count > 0 && (!v.levels || !v.sigma_l || !v.sigma_lm1))
    throw std::invalid_argument("FrameController::iterate: null block arrays");
  const double now = std::isfinite(in.now_s) ? in.now_s : last_now_;
  if (!in_frame_) begin_frame(now);
  if (iteration_ == 0)
    blocks_ = v.count;
  else if (v.count != blocks_)
    throw std::invalid_argument("FrameController::iterate: block count changed within a frame");

  Iteration it(in, probe, estimate);
  Decision &d = it.d;
  d.iteration = iteration_;
  link_bandwidth_Bps_ = in.link.bandwidth_Bps;  // what the next frame's delivery margin judges misses by

  // 1. Throughput, per-iteration overhead and the time left.
  observe_timing(in, now);
  it.elapsed = std::max(0.0, now - t0_);
  it.target = cfg_.target_latency_s - margin_s_;
  it.time_left = it.target - it.elapsed;
  d.delivery_margin = margin_s_;
  // The blocks as the errors see them: without measured floors when the
  // config says so (the model's level-7 fits instead, for comparison).
  it.ev = v;
  if (!cfg_.measured_floor) it.ev.floor = nullptr;

  // 2. Sampling plan for the next iteration; one set of model inputs per
  // block serves the plan and the predicted errors.
  update_features(v);
  uint64_t freq_now = 0;
  for (size_t i = 0; i < v.count; ++i) freq_now += level_sample_count(std::min<int>(v.levels[i], kMaxLevel));
  d.timing_margin = std::clamp(timing_ratio_ + 3.0 * timing_dev_, 1.0, kMaxTimingRatio);
  it.advanced.assign(v.count, 0);
  it.ranking.emplace(v, model_, cfg_.sampling, features_.data(),
                     cfg_.sampling == SamplingCriterion::PredictedError ? scores_.data() : nullptr);
  make_plan(it, throughput_.ray_budget(cfg_.iteration_time_s));

  // 3. Sizes, budgets, alphas.
  it.adaptive = cfg_.fixed_alpha <= 0.0;
  it.fn = static_cast<double>(freq_now);
  // Where the frame is likely to end: around the larger of the last
  // alpha-> and the previous frame's final alpha, so that the fit
  // interpolates where the decisions are made (early iterations need small
  // alphas only while the frame is small, and those hardly matter).
  // With a fixed alpha the probes still run, around that alpha: the time-up
  // stop needs the frame's size at it.
  if (probe && (iteration_ % cfg_.probe_interval == 0 || !sizes_.valid()))
    run_probe(it, it.adaptive ? probe_centre_ : cfg_.fixed_alpha);
  set_budgets(it);

  // 4. Predicted errors and the decision, and the passes that revise a stop.
  decide(it, true);
  probe_before_time_up(it);
  cut_for_time_up(it);
  try_shorter_iterations(it);
  rebudget_time_up(it);
  // 5. The final size check.
  if (d.done && it.adaptive && probe) final_check(d, probe, it.bb.now, it.fn, in.link);
  finish(it);
  return std::move(it.d);
}

void FrameController::observe_timing(const IterationInput &in, double now) {
  if (throughput_.observe(in.rays, in.render_s)) ++throughput_samples_;
  if (iteration_ > 0) {
    const double wall = now - last_now_;
    const double render = std::isfinite(in.render_s) && in.render_s > 0 ? in.render_s : 0.0;
    const double extra = wall - render;
    // The median of the last few: one stall of the machine (hundreds of ms in
    // one iteration) must not become every later iteration's expected cost --
    // with an average it did, and every later frame stopped at its first
    // iteration for lack of time (FrameController.RecoversFromAStall...).
    if (std::isfinite(extra) && extra >= 0.0) {
      overheads_.push(extra);
      overhead_s_ = overheads_.upper_median();
    }
    if (prediction_trusted_ && predicted_wall_s_ > 1e-6 && std::isfinite(wall) && wall >= 0.0) {
      const double r = std::clamp(wall / predicted_wall_s_, kMinTimingRatio, kMaxTimingRatio);
      timing_ratio_ += kTimingGain * (r - timing_ratio_);
      timing_dev_ += kTimingGain * (std::fabs(r - timing_ratio_) - timing_dev_);
      margin_updated_ = true;
    }
  }
  last_now_ = now;
}

void FrameController::update_features(const BlockView &v) {
  features_.resize(v.count);
  scores_.resize(v.count);
  if (feature_inputs_.size() != v.count) feature_inputs_.assign(v.count, FeatureInputs{});
  for (size_t i = 0; i < v.count; ++i) {
    FeatureInputs k;
    k.level = v.levels[i];
    std::memcpy(&k.sl, &v.sigma_l[i], sizeof k.sl);
    std::memcpy(&k.slm1, &v.sigma_lm1[i], sizeof k.slm1);
    FeatureInputs &was = feature_inputs_[i];
    if (k.level == was.level && k.sl == was.sl && k.slm1 == was.slm1) continue;
    features_[i] = model_.features(v.levels[i], v.sigma_l[i], v.sigma_lm1[i]);  // NaN: error_model.h
    scores_[i] = model_.predict(features_[i], features_[i].level);              // as PlanRanking scores it
    was = k;
  }
}

void FrameController::make_plan(Iteration &it, uint64_t rays) const {
  it.budget = rays;
  for (uint32_t b : it.plan.blocks) it.advanced[b] = 0;
  it.plan = it.ranking->plan(it.budget);
  for (uint32_t b : it.plan.blocks) it.advanced[b] = 1;
  it.d.next_iteration_s = throughput_.seconds_for(it.plan.rays) + overhead_s_;
  it.next_planned_s = it.d.next_iteration_s * it.d.timing_margin;
}

void FrameController::run_probe(Iteration &it, double centre) {
  double a, b;
  SizeModel::probe_alphas(centre, &a, &b);
  const double sa = it.pair_probe(a), sb = it.pair_probe(b);
  sizes_.observe(a, sa, b, sb, it.fn);
  it.d.probed = true;
  probe_hi_ = b;
}

void FrameController::set_budgets(Iteration &it) const {
  it.bb = byte_budgets(it.time_left, it.next_planned_s, cfg_.encode_time_s, it.in.link, cfg_.bandwidth_safety);
  it.d.budget_now = it.bb.now;
  it.d.budget_next = it.bb.next;
}

// E of sending now at alpha (frame_error.h: a level-7 block's term is its
// measured floor).
double FrameController::error_now_at(Iteration &it, double alpha) const {
  if (alpha == it.memo_alpha) return it.memo_error;
  const AlphaPoint at = alpha_point(alpha);
  const BlockView &v = it.in.blocks;
  it.memo_error =
      rms(v.count, [&](size_t i) { return block_frame_term(model_, it.ev, features_[i], i, v.levels[i], at); });
  it.memo_alpha = alpha;
  return it.memo_error;
}

void FrameController::decide(Iteration &it, bool use_outlook) const {
  Decision &d = it.d;
  const BlockView &v = it.in.blocks;
  const bool adaptive = it.adaptive;
  d.alpha = adaptive ? sizes_.alpha_for(it.bb.now, it.fn) : cfg_.fixed_alpha;
  // The plan may have been cut (below): its frequency count, not the first one's.
  d.alpha_next =
      adaptive ? sizes_.alpha_for(it.bb.next, static_cast<double>(it.plan.frequencies_after)) : cfg_.fixed_alpha;
  d.predicted_bytes = sizes_.valid() ? sizes_.predict(d.alpha, it.fn) : 0.0;
  const double alpha_cap = adaptive ? kAlphaMax : cfg_.fixed_alpha;
  // E = sqrt(mean_b (f pred_b)^2): the expected mean square, not the square
  // of the mean prediction (error_model.h, RMS factors).
  d.error_now = error_now_at(it, d.alpha);
  const AlphaPoint next = alpha_point(d.alpha_next);
  d.error_next = rms(v.count, [&](size_t i) {
    return block_frame_term(model_, it.ev, features_[i], i, v.levels[i] + (it.advanced[i] ? 1 : 0), next);
  });
  InterruptInputs ii;
  ii.error_now = d.error_now;
  ii.error_next = d.error_next;
  ii.elapsed_s = it.elapsed;
  ii.target_s = it.target;
  ii.source_final = it.in.source_final;
  ii.can_advance = !it.plan.blocks.empty();
  // Lower bound of the next frame's size: the current one at the largest
  // alpha (the growth to the next frame at alpha 10 is the least reliable
  // extrapolation of the size model; the error rule covers the rest).
  ii.next_fits = sizes_.valid() ? sizes_.predict(alpha_cap, it.fn) <= it.bb.next : it.bb.next > 0.0;
  ii.iteration_limit = iteration_ + 1 >= cfg_.max_iterations;
  ii.same_alpha = adaptive && cfg_.same_alpha_refines && d.alpha_next <= d.alpha;
  d.reason = interrupt_decision(cfg_.interrupt, ii);
  if (d.reason == StopReason::ErrorCrossing && cfg_.outlook && use_outlook) consult_outlook(it, ii);
  d.done = d.reason != StopReason::Continue;
}

// Where the one-step rule stops on an error crossing: is any later state the
// time left can reach predicted to be better (refinement_outlook.h)?
void FrameController::consult_outlook(Iteration &it, InterruptInputs &ii) const {
  Decision &d = it.d;
  OutlookInput oi;
  oi.blocks = it.ev;
  oi.features = features_.data();
  oi.model = &model_;
  oi.criterion = cfg_.sampling;
  oi.first_rays = it.plan.rays;
  oi.rays_per_iteration = it.budget;
  oi.rays_per_s = throughput_.rays_per_second();
  oi.overhead_per_iteration_s = overhead_s_;
  oi.timing_margin = d.timing_margin;
  oi.time_left_s = it.time_left;
  oi.encode_s = cfg_.encode_time_s;
  oi.link = it.in.link;
  oi.safety = cfg_.bandwidth_safety;
  oi.sizes = &sizes_;
  oi.fixed_alpha = cfg_.fixed_alpha;
  const Outlook o = refinement_outlook(oi);
  if (o.best >= 0) {
    d.error_far = o.best_error();
    d.far_s = o.points[static_cast<size_t>(o.best)].seconds;
    ii.error_far = d.error_far;
    d.reason = interrupt_decision(cfg_.interrupt, ii);
  }
}

// Running out of time is decided on the size at alpha 10, extrapolated
// unless the last probe pair reached it; before giving up on the frame,
// measure it (one extra probe pair near alpha 10, in the last iteration).
// Also when the next iteration leaves no bytes at all (9 in 10 of these
// pairs at 256x150 with T = 40 ms, 72 us each, most before a shorter
// iteration that goes on): the pair also refreshes the size model near the
// frame's end, which the sent alpha depends on.  Deferring it was tried and
// not kept (docs/results/iteration-cost.md, "Short T, part by part").
void FrameController::probe_before_time_up(Iteration &it) {
  if (it.d.reason == StopReason::TimeUp && it.adaptive && it.probe && probe_hi_ < kAlphaMax) {
    run_probe(it, std::sqrt(it.d.alpha * kAlphaMax));
    decide(it, true);
  }
}

// delta-t is a target, not a quantum: when an iteration of delta-t would leave
// no time to send the frame, a shorter one may still fit before the deadline
// (without this a frame stops one planned iteration, margin included, before
// its deadline: at 256x150 with T = 50 ms about 10 ms, a fifth of T, went
// unused).  The iteration is cut to what fits with the timing margin and the
// frame sent at the largest alpha afterwards; the error rule then judges it
// like any other (at its alpha->), without the outlook: the cut iteration
// spends all the time there is, so no state after it fits and the outlook's
// only point would be this iteration's own E_next (its first point is the
// next plan, a second costs the time twice).  Asked anyway, it cost 1.3-1.8 ms
// of each of the last two or three iterations of a 1024x600 frame (a heap of
// the frame's blocks and a pass over them).
void FrameController::cut_for_time_up(Iteration &it) const {
  if (!(it.d.reason == StopReason::TimeUp && sizes_.valid() && it.plan.rays > kMinRayBudget)) return;
  const double alpha_cap = it.adaptive ? kAlphaMax : cfg_.fixed_alpha;
  const double bw = planning_bandwidth(it.in.link.bandwidth_Bps, kMaxPlanningBandwidth_Bps) * cfg_.bandwidth_safety;
  const double latency = std::isfinite(it.in.link.latency_s) ? std::max(0.0, it.in.link.latency_s) : 0.0;
  const double send_s = sizes_.predict(alpha_cap, it.fn) / bw + cfg_.encode_time_s + latency;
  const double usable = (it.time_left - send_s) / it.d.timing_margin - overhead_s_;
  const uint64_t rays = usable > 0.0 ? throughput_.ray_budget(usable) : 0;
  if (rays >= kMinRayBudget && rays < it.plan.rays) {
    make_plan(it, rays);
    set_budgets(it);
    decide(it, false);
  }
}

// The same near the end of the budget for an error crossing: when the
// next iteration of delta-t would leave so little of the budget that only
// a much larger alpha fits (E_next jumps above E_now), a shorter one may
// leave the frame a moderate alpha and still lower the error.  Without
// this the frame spends its last milliseconds on quantization alone
// (256x150: stops with 7-9 ms of 40-62 ms left at alpha 0.02, where a
// fixed q90 renders two more iterations: docs/results/evaluation.md).  The plan is
// halved up to kShorterSteps times and the halving with the lowest
// predicted E_next taken if the one-step rule continues with it (the
// outlook has already said of the full plan that nothing further beats
// sending now, so only the one-step comparison is asked).
void FrameController::try_shorter_iterations(Iteration &it) const {
  if (!(it.d.reason == StopReason::ErrorCrossing && it.adaptive && cfg_.shorter_iterations && sizes_.valid() &&
        it.plan.rays > kMinRayBudget))
    return;
  const Decision full_d = it.d;
  const SamplingPlan full_plan = it.plan;
  const uint64_t full_budget = it.budget;
  const double full_planned = it.next_planned_s;
  const ByteBudgets full_bb = it.bb;
  uint64_t best_rays = 0;
  double best_error = it.d.error_now;
  uint64_t rays = it.plan.rays / 2;
  for (int step = 0; step < kShorterSteps && rays >= kMinRayBudget; ++step, rays /= 2) {
    make_plan(it, rays);
    // Judged as if the iteration took twice its planned time (margin
    // included): so close to the deadline an overrun leaves the frame only
    // a coarse alpha (at time-up), a loss far larger than the small gain a
    // short iteration is predicted to bring, so it must still pay then.
    // Without this, 37 % of the frames at the cpu scale's high bandwidth
    // ended at time-up and 1.7 % of them with MS-SSIM below 0.995
    // (eval-bench, 8 repetitions; 0.2 % without shorter iterations).
    it.next_planned_s *= kShorterPessimism;
    set_budgets(it);
    decide(it, false);
    if (!it.d.done && it.d.error_next < best_error) {
      best_error = it.d.error_next;
      best_rays = rays;
    }
  }
  if (best_rays > 0) {
    make_plan(it, best_rays);
    set_budgets(it);
    decide(it, false);
    return;
  }
  for (uint32_t b : it.plan.blocks) it.advanced[b] = 0;
  it.plan = full_plan;
  for (uint32_t b : it.plan.blocks) it.advanced[b] = 1;
  it.budget = full_budget;
  it.next_planned_s = full_planned;
  it.bb = full_bb;
  it.d = full_d;
}

// A frame stopped for lack of time gets no more refinement; only its alpha
// is still open, and the byte budget left for it may be near zero (its
// last iteration overran the plan).  The delivery margin m (q95 of the
// misses) is what every frame's plan leaves so that 95 % of frames land by
// T; this one frame may spend it down to the median miss: it still lands
// by T at least as often as not, where the alpha of the planned budget was
// often 10 (eval-bench, cpu scale over netns, 8 repetitions: 4-6 of 960
// adaptive frames at alpha 10, MS-SSIM 0.94-0.98 where q90's were
// 0.997-1.000; there every miss was negative, so nothing to release).
// At most the few frames that reach time-up (1-2 %) take this risk.
void FrameController::rebudget_time_up(Iteration &it) const {
  Decision &d = it.d;
  if (!(d.done && d.reason == StopReason::TimeUp && it.adaptive)) return;
  const double release = margin_s_ - median_miss_s_;
  bool rebudgeted = false;
  if (release > 0.0) {
    it.bb.now = byte_budgets(it.time_left + release, 0.0, cfg_.encode_time_s, it.in.link, cfg_.bandwidth_safety).now;
    d.released_margin = release;
    rebudgeted = true;
  }
  // A late frame is not crushed.  A frame stopped for lack of time whose
  // budget does not hold it even at alpha 10 cannot land by T' at any alpha:
  // its last iteration overran (a stall, a slow iteration near the deadline).
  // Sent at alpha 10 it is a JPEG-quality-1 image that arrives a fraction of
  // a millisecond sooner than a moderate alpha would (eval-bench, cpu scale
  // over netns at the high bandwidth, 16 repetitions: 1 of 960 adaptive
  // frames at alpha 10, MS-SSIM 0.985; 5, at 0.957-0.983, in a variant that
  // judged shorter iterations at their planned time; every one of them late
  // anyway, by 0.1-12.5 ms).  Such a frame takes up to kLateGrace x T more
  // transfer time for its alpha instead: it lands at most that much later
  // than the fastest send could.  A frame that can still land by T' at some
  // alpha keeps the alpha that does.
  if (sizes_.valid() && it.bb.now < sizes_.predict(kAlphaMax, it.fn)) {
    LinkEstimate transfer = it.in.link;
    transfer.latency_s = 0.0;  // the grace is transfer time only
    d.late_grace = kLateGrace * cfg_.target_latency_s;
    it.bb.now += byte_budgets(d.late_grace, 0.0, 0.0, transfer, cfg_.bandwidth_safety).now;
    rebudgeted = true;
  }
  if (rebudgeted) {
    d.budget_now = it.bb.now;
    if (sizes_.valid()) {
      d.alpha = sizes_.alpha_for(it.bb.now, it.fn);
      d.predicted_bytes = sizes_.predict(d.alpha, it.fn);
      d.error_now = error_now_at(it, d.alpha);
    }
  }
}

void FrameController::finish(Iteration &it) {
  Decision &d = it.d;
  alpha_ = d.alpha;
  probe_centre_ = std::max(d.alpha_next, final_alpha_);
  predicted_wall_s_ = d.done ? 0.0 : d.next_iteration_s;
  prediction_trusted_ = throughput_samples_ >= 2;
  if (d.done) {
    probe_centre_ = final_alpha_ = d.alpha;
    final_frequencies_ = it.fn;
    in_frame_ = false;
  } else {
    d.blocks = std::move(it.plan.blocks);
    d.ray_budget = it.plan.rays;
    ++iteration_;
  }
}

// The size model extrapolates; the frame is sent only once, so its alpha is
// checked against its real size: one encode at the chosen alpha (which the
// encoder can keep and send), then at most one correction along the local
// slope b, alpha' = alpha (target / size)^(1 / b): down if the frame is too
// big for the budget (it would be late), or up in quality if it leaves more
// than 20 % of the budget unused and one more encode still fits in time.
void FrameController::final_check(Decision &d, const SizeProbe &probe, double budget, double frequencies,
                                  const LinkEstimate &link) {
  const double size = probe(d.alpha);
  d.probed = true;
  d.measured_bytes = size;
  if (!std::isfinite(size) || size <= 0.0) return;
  sizes_.observe_point(d.alpha, size, frequencies);
  const double b = sizes_.slope();
  if (b == 0.0) return;  // the size does not depend on alpha
  auto along_slope = [&](double target) {
    return clamp_alpha(d.alpha * std::pow(std::max(target, 1.0) / size, 1.0 / b));
  };
  if (size > budget && d.alpha < kAlphaMax) {
    const double a = along_slope(0.95 * budget);
    const double s = probe(a);
    d.alpha = a;
    d.measured_bytes = s;
    if (std::isfinite(s) && s > 0.0) sizes_.observe_point(a, s, frequencies);
  } else if (size < 0.8 * budget && d.alpha > kAlphaMin) {
    // One more encode takes encode_time_s of the time the budget was
    // computed with.
    const double bw = planning_bandwidth(link.bandwidth_Bps, kMaxPlanningBandwidth_Bps);
    const double room = budget - cfg_.bandwidth_safety * bw * cfg_.encode_time_s;
    if (room <= size) return;
    const double a = along_slope(0.95 * room);
    if (!(a < d.alpha)) return;
    const double s = probe(a);
    if (std::isfinite(s) && s > 0.0) sizes_.observe_point(a, s, frequencies);
    if (std::isfinite(s) && s <= room) {
      d.alpha = a;
      d.measured_bytes = s;
    }
  }
}

void FrameController::observe_delivery(double miss_s, const PlannedLink &planned) {
  if (!std::isfinite(miss_s)) return;
  // Bounded: a client that was suspended must not hold the margin at its cap
  // for kDeliverySamples frames (the cap bounds the margin anyway).
  const double bound = std::max(next_cfg_.target_latency_s, 1e-3);
  misses_.push({std::clamp(miss_s, -bound, bound), planned});
}

void FrameController::report_sent(double bytes) {
  if (in_frame_ || !(final_frequencies_ > 0.0) || !std::isfinite(bytes) || bytes <= 0.0) return;
  if (cfg_.fixed_alpha > 0.0) return;
  sizes_.observe_point(alpha_, bytes, final_frequencies_);
  final_frequencies_ = 0.0;
}

}  // namespace balance
