// SPDX-License-Identifier: LGPL-2.1-or-later
// Sampling control (paper, sec. 3, Alg. 1 lines 2-4): how many rays the
// next iteration of duration delta-t may cast, and which blocks advance one
// level with them.
//
// Ray units.  Every ray volraysrc casts marches one ray pass (step 4h, a
// quarter of the samples of a full level-7 ray; codec/block_levels.h), so
// all costs here are in pass rays.  Advancing a block from level l to l+1
// costs
//   l+1 <= 5:  level_sample_count(l+1) - level_sample_count(l) rays
//              (new image-space samples, pass 0),
//   l+1  = 6:  64 rays (pass 2 for every pixel),
//   l+1  = 7:  128 rays (passes 1 and 3 for every pixel),
// so refining a block 0 -> 7 costs 64 + 64 + 128 = 256 pass rays = 64 full
// rays: the samples of one direct level-7 render.
//
// Throughput.  r_hat (pass rays per second) is an exponential average of
// measured rates r = rays / seconds, r_hat <- r_hat + w (r - r_hat) with
// w = 0.5 (VTK's AutoAdjustSampleDistances averages new and old alike).
// Measurements are ignored when they cannot be trusted (non-finite, <= 0 s,
// fewer than kMinMeasuredRays rays: too small to time), and each accepted
// rate is first clamped to [r_hat / 8, 8 r_hat] so a single absurd timing
// (a preempted thread, a stalled driver) moves the estimate by at most a
// bounded factor; a real change of speed is still followed geometrically
// within a few iterations.  The estimate stays in [1e2, 1e13] rays/s.
//
// Budget: rays = r_hat * delta-t, at least kMinRayBudget so that every
// iteration makes progress even when throughput collapses.
//
// Ranking criteria (paper, sec. 5, Tab. 5a), higher score first:
//   PredictedError  s = sigma_r predicted by the error model (default)
//   LevelError      s = sigma_l
//   ErrorGradient   s = sigma_{l-1} - sigma_l
//   LevelOnly       s = l_max - l
// Ties are broken by the lower block index, so plans are deterministic.
// Blocks at level 7 never advance.  Selection is greedy in rank order: a
// block whose cost no longer fits the remaining budget is skipped and
// cheaper ones further down may still fill the budget; the top-ranked block
// is always taken, so a plan is never empty while a block can advance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/block_levels.h"

#include "control/error_model.h"

namespace balance {

constexpr uint64_t kMinMeasuredRays = 64;
constexpr uint64_t kMinRayBudget = 64;

// Pass rays to advance a block from `level` to level + 1 (0 at level 7).
uint64_t advance_cost_rays(int level);

class ThroughputEstimator {
 public:
  explicit ThroughputEstimator(double start_rays_per_s = 2e6);
  // One iteration's measurement; returns whether it was used.
  bool observe(uint64_t rays, double seconds);
  double rays_per_second() const { return rate_; }
  uint64_t ray_budget(double delta_t_s) const;
  // Seconds the given number of rays is expected to take.
  double seconds_for(uint64_t rays) const;

 private:
  double rate_;
};

enum class SamplingCriterion { PredictedError, LevelError, ErrorGradient, LevelOnly };

// Per-block state as the encoder measures it; arrays of `count` entries.
struct BlockView {
  size_t count = 0;
  const uint8_t *levels = nullptr;   // 0..7
  const float *sigma_l = nullptr;    // sigma_l of each block at its level
  const float *sigma_lm1 = nullptr;  // sigma_{l-1}
  // Optional: kNumAlphas floats per block, a level-7 block's measured
  // quantization error at each grid alpha (block_deviation.h,
  // quantization_floor; entries of blocks below level 7 unused).  Null: the
  // model predicts it (frame_error.h).
  const float *floor = nullptr;
};

struct SamplingPlan {
  std::vector<uint32_t> blocks;    // indices to advance by one level, in rank order
  uint64_t rays = 0;               // their total cost (may exceed the budget by
                                   // the top block's cost when it alone does not fit)
  uint64_t frequencies_after = 0;  // sum of level_sample_count over all blocks after the plan
};

// Throws std::invalid_argument if count > 0 and an array is null.  With
// `features` (model.features() of every block, as the controller has them
// anyway) the predicted-error scores need no input preparation of their own.
SamplingPlan plan_sampling(const BlockView &blocks, const ErrorModel &model, SamplingCriterion criterion,
                           uint64_t ray_budget, const BlockFeatures *features = nullptr);

// The rank order of one iteration's blocks, made once and walked for any
// number of budgets: the controller plans the same blocks at up to 8 budgets
// in one iteration (the full iteration, a cut at time-up, six halvings), and
// building the ranking was the largest part of planning at 256x150.  The
// order is taken from a heap as far as the walks need it.  plan(b) equals
// plan_sampling(blocks, model, criterion, b, features); `blocks` (and
// `features`) must outlive the ranking.
class PlanRanking {
 public:
  // `scores`, when given, are the blocks' scores under `criterion` (a caller
  // that keeps them for unchanged blocks; see FrameController).
  PlanRanking(const BlockView &blocks, const ErrorModel &model, SamplingCriterion criterion,
              const BlockFeatures *features = nullptr, const double *scores = nullptr);
  SamplingPlan plan(uint64_t ray_budget);

 private:
  struct Ranked {
    double score;
    uint32_t index;
  };
  // Rank order as the heap's "less": higher score first, ties by the lower
  // index.  A function object, so that the heap operations inline it (through
  // a function pointer the comparisons were a third of the ranking's time).
  struct Later {
    bool operator()(const Ranked &a, const Ranked &b) const {
      return a.score != b.score ? a.score < b.score : a.index > b.index;
    }
  };
  BlockView view_;
  std::vector<Ranked> heap_;     // blocks not ranked yet
  std::vector<uint32_t> order_;  // ranked so far, best first
  int candidates_[kMaxLevel] = {};
  uint64_t frequencies_ = 0;  // sum of level_sample_count over all blocks as they are
};

// Score of one block under a criterion (exposed for tests and tools).
double block_score(SamplingCriterion criterion, const ErrorModel &model, int level, float sigma_l, float sigma_lm1);

}  // namespace balance
