// SPDX-License-Identifier: LGPL-2.1-or-later
// One frame's control loop (paper, Alg. 1): after every refinement iteration
// the encoder hands the controller the blocks' levels and measured sigmas,
// the iteration's cost, the link estimate and the time; the controller
// answers with the next iteration's plan (blocks to advance, ray budget) or
// with "done" and the alpha to send the frame with.
//
//   FrameController ctl(model, config);
//   ctl.begin_frame(request_time);           // when the request arrived
//   for (;;) {
//     ... the renderer delivers iteration i, the encoder computes sigmas ...
//     Decision d = ctl.iterate(input, [&](double a) { return encoded_size(a); });
//     if (d.done) { send the probe output at d.alpha; ctl.report_sent(bytes); break; }
//     steer the renderer: advance d.blocks, cast at most d.ray_budget rays
//   }
//
// The size probe (compressed bytes of the current frame at a given alpha) is
// called twice every probe_interval-th iteration (0, 3, 6, ...), at most
// twice more before a stop for lack of time, and once or twice in the final
// iteration (step 5 below); compression_control.h inter/extrapolates in
// between.  With a fixed alpha (the quality baselines) it probes around that
// alpha, for the time-up stop.  Without a probe (an empty std::function) the
// adaptive alpha stays at the last fit, or 1 before any.  Time is whatever
// clock the caller passes in `now_s` (a virtual clock in tests); the
// controller never reads a clock itself.  Not thread-safe: one controller
// per stream, called from the streaming thread.
//
// Per iteration:
//   1. throughput <- the iteration's rays / render seconds (sampling_control.h);
//      the wall-time overhead per iteration beyond rendering (encode, DCT,
//      transfers between elements) is the median of the last 7 differences
//      of successive `now_s` less the render time (quantile.h);
//   2. the sampling plan for the next iteration: budget = throughput x
//      iteration_time, blocks ranked by the configured criterion;
//   3. probe sizes if due; byte budgets for now and after the next iteration
//      (its expected duration = plan rays / throughput + overhead, planned
//      with a margin for how far the previous iterations' wall times missed
//      their prediction: duration x max(1, mean + 3 deviations) of the ratio
//      measured / predicted, exponentially averaged over iterations and
//      frames.  Without it the controller plans to finish rendering with the
//      link time of an alpha-10 frame to spare -- tens of microseconds on a
//      fast link -- and one late iteration leaves no budget at all, so the
//      frame goes out at alpha 10);
//      alpha, alpha-> from the size model, or the fixed alpha;
//   4. E_now, E_next (interrupt_control.h; frame_error.h: per block the
//      model's prediction, or a level-7 block's measured quantization
//      floor) and the decision; where the
//      one-step rule would stop on an error crossing, the refinement
//      outlook (refinement_outlook.h) says whether any later state the time
//      left can reach is predicted to be better; where it is not, and
//      shorter_iterations is set, the plan is halved up to 6 times and the
//      frame goes on with the halving of lowest E_next if the one-step rule
//      continues with it (near the deadline a full iteration would leave
//      only a much larger alpha; a shorter one may still pay).  A stop for
//      lack of time rests on the size at alpha 10: unless the last probe
//      pair reached alpha 10, the controller probes once more (near alpha
//      10) and decides again.
//   5. When done, the real size at the chosen alpha is probed (the final
//      encode) and alpha corrected once along the measured slope if the
//      frame is too big for the budget or leaves more than 20 % of it
//      unused (then only if one more encode still fits in time).  The
//      returned alpha is always the alpha of one of the last two probe calls,
//      so an encoder that keeps its last two probe outputs sends the frame
//      without encoding it again.
//
// The delivery margin (the latency loop closed end to end).  The plan counts
// what the controller can see: the time since the request reached the
// renderer, the encode, the link's bytes / bandwidth and latency.  What it
// cannot see -- the request's own trip to the renderer, the client's decode,
// a queue it does not model -- only the client measures.  The caller reports,
// per answered frame, the client's measured latency against the arrival this
// controller planned for it (observe_delivery); every frame then plans for
//   T' = T - m,   m = clamp(q95 of the last kDeliverySamples misses, -T / 4, T / 4)
// once kMinDeliverySamples arrived.  The quantile (not the mean) because T is
// a deadline: a frame that fills its budget lands at T' + miss, and 95 % of
// them then land by T.  Signed: where the plan over-counts the path (frames
// land early by a steady amount), m < 0 gives the time back.  A miss does
// not depend on m (it is measured against the plan, not against T), so the
// margin does not feed back on itself.  Each miss is planned again with the
// link estimate of now: its plan counted bytes / B_plan for the transfer, a
// plan made now would count bytes / B_now, so
//   miss' = miss - (bytes / B_now - bytes / B_plan),
// what the frame would have missed a plan of today's link model by (exact:
// the measured latency is a fact, the transfer term the only part of the
// plan that depends on the estimate).  Over an application-limited link
// (loopback RTSP, 8 sessions at 1024x600) the TWCC estimate swings between 4
// and 140 MB/s; dropping every miss of a plan more than
// kDeliveryBandwidthRatio from today's estimate instead left most frames with fewer
// than kMinDeliverySamples and no margin at all (42 % of the iterations; 71 %
// of the answers within T against 86 % when every miss counted).  A plan
// whose estimate was more than kDeliveryBandwidthRatio above today's sent
// more than today's link model carries, and its lateness measures the queue
// that built (a start at 4x queued the warm-up frames behind the link, and
// their misses held m at its cap, T / 4, for the next 30 frames over netns
// while every frame after the warm-up landed within -2.3 .. +1.1 ms of its
// plan): such a miss counts at most 0, a frame that landed no later than
// planned.
// A frame that stops for lack of time may spend the margin down to the
// median miss on its alpha (released_margin; frame_controller.cpp); one that
// cannot land by T' at any alpha, up to kLateGrace x T more (late_grace).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "control/compression_control.h"
#include "control/delivery_tracker.h"
#include "control/error_model.h"
#include "control/interrupt_control.h"
#include "control/quantile.h"
#include "control/refinement_outlook.h"
#include "control/sampling_control.h"

namespace balance {

struct ControllerConfig {
  double target_latency_s = 0.150;  // t-bar, request to arrival at the client
  double iteration_time_s = 0.010;  // delta-t
  double encode_time_s = 0.005;     // from the final decision to the network: its own work, the encode, the hand-off
  double bandwidth_safety = 0.9;    // share of the estimated bandwidth to plan with
  SamplingCriterion sampling = SamplingCriterion::PredictedError;
  InterruptRule interrupt = InterruptRule::Standard;
  double fixed_alpha = 0.0;  // > 0: the fixed-quality baseline (alpha = fixed_alpha)
  int probe_interval = 3;    // iterations between size probes
  int max_iterations = 512;  // hard cap per frame
  // Consult the refinement outlook where the one-step rule would stop
  // (interrupt_control.h); false: the paper's rule alone.
  bool outlook = true;
  // Near the end of the budget, where the next iteration of delta-t would
  // stop the frame on an error crossing, try shorter ones (frame_controller.cpp).
  bool shorter_iterations = true;
  // Keep refining while the next iteration's frame fits at an alpha no
  // coarser than now's (interrupt_control.h, "At the same alpha"); false:
  // the error rules alone.
  bool same_alpha_refines = true;
  // Plan for T less the delivery margin (see above); false: for T.
  bool delivery_margin = true;
  // A level-7 block's error term is its measured quantization floor where the
  // view carries one (frame_error.h); false: the model's level-7 fits.
  bool measured_floor = true;
  double start_throughput_rays_per_s = 2e6;
};

struct IterationInput {
  double now_s = 0.0;         // controller clock at the end of the iteration
  BlockView blocks;           // state after the iteration
  uint64_t rays = 0;          // pass rays the iteration cast
  double render_s = 0.0;      // and the time it took to render them
  bool source_final = false;  // the renderer will not refine this frame further
  LinkEstimate link;          // current bandwidth / latency estimate
};

// Compressed size in bytes of the current frame at alpha.
using SizeProbe = std::function<double(double alpha)>;

struct Decision {
  bool done = false;
  StopReason reason = StopReason::Continue;
  double alpha = 1.0;                          // to send with now (the final alpha when done)
  double alpha_next = 1.0;                     // alpha-> after the next iteration
  std::vector<uint32_t> blocks;                // to advance in the next iteration (empty when done)
  uint64_t ray_budget = 0;                     // rays for the next iteration (0 when done)
  double error_now = 0.0, error_next = 0.0;    // E_now, E_next
  double error_far = NAN;                      // E_far when the outlook was asked (else NaN)
  double far_s = 0.0;                          // and how much more time its best state takes
  double budget_now = 0.0, budget_next = 0.0;  // bytes
  double predicted_bytes = 0.0;                // at alpha, now, by the size model
  double measured_bytes = 0.0;                 // when done: the probed size at alpha
  double next_iteration_s = 0.0;               // expected duration of the next iteration
  double timing_margin = 1.0;                  // factor on it that the budgets plan with
  double delivery_margin = 0.0;                // seconds of T held back (see above; < 0: given)
  double released_margin = 0.0;                // of it, given to a time-up frame's alpha
  double late_grace = 0.0;                     // transfer time past T' given to a frame late at any alpha
  bool probed = false;                         // the size probe ran this iteration
  int iteration = 0;                           // 0-based, within the frame
};

class FrameController {
 public:
  // The share of T a frame that cannot land by T' at any alpha may add, as
  // transfer time, for its alpha (Decision::late_grace).
  static constexpr double kLateGrace = 0.05;

  explicit FrameController(ErrorModel model, const ControllerConfig &config = {});

  // Takes effect at the next begin_frame (values are sanitized: negative
  // times become 0, probe_interval and max_iterations at least 1).
  void set_config(const ControllerConfig &config);
  const ControllerConfig &config() const { return next_cfg_; }
  void set_model(ErrorModel model) {
    model_ = std::move(model);
    feature_inputs_.clear();  // the features depend on the model's ranges
  }
  const ErrorModel &model() const { return model_; }

  void begin_frame(double request_time_s);
  // Throws std::invalid_argument if the block count changes within a frame
  // or the arrays are null.  Calling it without begin_frame starts a frame
  // at input.now_s.
  // `estimate`, when given, serves the periodic probe pairs (a cheaper, close
  // size, e.g. from a sample of the frame's slices); the final size check,
  // whose alpha the frame is sent with, always asks `probe`.
  Decision iterate(const IterationInput &input, const SizeProbe &probe, const SizeProbe &estimate = {});

  // After the final encode: the frame's actual compressed size at the chosen
  // alpha.  A free measurement at the frame's largest frequency count; it
  // re-anchors the size model and teaches it the growth exponent (see
  // compression_control.h) for the next frame.  Optional; ignored unless
  // the last iterate() returned done.
  void report_sent(double bytes);

  // A frame's delivery: what the client measured, request sent to frame
  // shown, less the arrival planned for it (seconds after the request
  // reached the renderer: the elapsed time at the final decision, plus the
  // encode time, the link latency and the sent size over the bandwidth the
  // decision used).  Non-finite values are ignored.  Takes effect at the next
  // begin_frame.
  // `planned`: the link bandwidth and the size the plan's transfer term
  // counted (NaN: not known; the miss is then taken as it is).
  void observe_delivery(double miss_s, const PlannedLink &planned = {});
  // The margin the current frame plans with (0 without enough reports).
  double delivery_margin() const { return margin_s_; }

  bool in_frame() const { return in_frame_; }
  double last_alpha() const { return alpha_; }
  const ThroughputEstimator &throughput() const { return throughput_; }
  const SizeModel &size_model() const { return sizes_; }

 private:
  // The state of one iterate() call, which the passes below read and refine
  // (frame_controller.cpp).
  struct Iteration;

  // begin_frame: the delivery margin of the frame (config delivery_margin).
  void plan_delivery_margin();
  // Step 1: throughput, the overhead per iteration, the timing margin.
  void observe_timing(const IterationInput &in, double now);
  // Step 2: the blocks' model inputs (kept for blocks that did not change) and the plan.
  void update_features(const BlockView &v);
  void make_plan(Iteration &it, uint64_t rays) const;
  // Step 3: size probes and byte budgets.
  void run_probe(Iteration &it, double centre);
  void set_budgets(Iteration &it) const;
  // Step 4: predicted errors and the stop rule (config outlook).
  double error_now_at(Iteration &it, double alpha) const;
  void decide(Iteration &it, bool use_outlook) const;
  void consult_outlook(Iteration &it, InterruptInputs &ii) const;
  // The passes that revise a stop: measure the size at alpha 10 before a
  // time-up; cut the iteration to what still fits at a time-up; shorter
  // iterations at an error crossing (config shorter_iterations); a time-up
  // frame's share of the delivery margin and late grace.
  void probe_before_time_up(Iteration &it);
  void cut_for_time_up(Iteration &it) const;
  void try_shorter_iterations(Iteration &it) const;
  void rebudget_time_up(Iteration &it) const;
  // Step 5 and the state the next iteration or frame starts from.
  void final_check(Decision &d, const SizeProbe &probe, double budget, double frequencies, const LinkEstimate &link);
  void finish(Iteration &it);

  ErrorModel model_;
  ControllerConfig cfg_, next_cfg_;
  std::vector<BlockFeatures> features_;  // of the current iteration's blocks
  // What each block's features were computed from (level, sigma_l, sigma_l-1
  // as bits): a block that did not change keeps them (the logs of 600 blocks
  // were a tenth of the decision at 256x150).
  struct FeatureInputs {
    uint32_t level = 0xFFFFFFFFu, sl = 0, slm1 = 0;
  };
  std::vector<FeatureInputs> feature_inputs_;
  std::vector<double> scores_;  // each block's predicted-error score, with its features
  ThroughputEstimator throughput_;
  SizeModel sizes_;
  double alpha_ = 1.0;
  double probe_centre_ = 1.0;       // alpha the next size probe brackets
  double final_alpha_ = 1.0;        // the previous frame's alpha
  double final_frequencies_ = 0.0;  // frequency count of the frame just finished
  double probe_hi_ = 0.0;           // larger alpha of the last probe pair
  double overhead_s_ = 0.0;         // per-iteration time beyond rendering: median of the last samples
  static constexpr size_t kOverheadSamples = 7;
  static constexpr int kShorterSteps = 6;           // halvings of the plan tried before an error-crossing stop
  static constexpr double kShorterPessimism = 2.0;  // a shorter iteration must pay at this multiple of its time
  RecentSamples<kOverheadSamples> overheads_;
  bool margin_updated_ = false;  // the current frame measured an iteration against its prediction
  // Iteration wall time measured / predicted: mean and mean absolute deviation.
  double timing_ratio_ = 1.0, timing_dev_ = 0.25;
  double predicted_wall_s_ = 0.0;  // the previous decision's next_iteration_s
  int throughput_samples_ = 0;     // iterations the throughput estimate has seen
  // The start-up value of the throughput (before two measured iterations) is a
  // guess: misses of predictions made with it teach the margin nothing.
  bool prediction_trusted_ = false;
  // Delivery misses (observe_delivery) and the margin of this frame.
  static constexpr size_t kDeliverySamples = 32, kMinDeliverySamples = 5;
  static constexpr double kDeliveryQuantile = 0.95, kMaxDeliveryShare = 0.25;
  static constexpr double kDeliveryBandwidthRatio = 1.5;
  struct DeliveryMiss {
    double miss_s = 0.0;
    PlannedLink plan;  // its plan's transfer term
  };
  RecentRing<DeliveryMiss, kDeliverySamples> misses_;
  double link_bandwidth_Bps_ = NAN;  // the newest iteration's estimate
  double margin_s_ = 0.0, median_miss_s_ = 0.0;
  bool in_frame_ = false;
  double t0_ = 0.0, last_now_ = 0.0;
  int iteration_ = 0;
  size_t blocks_ = 0;
};

}  // namespace balance
