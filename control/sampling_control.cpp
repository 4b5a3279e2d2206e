// SPDX-License-Identifier: LGPL-2.1-or-later
// See sampling_control.h for the rules.
#include "control/sampling_control.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codec/block_levels.h"
#include "control/rate_clamp.h"

namespace balance {

namespace {
constexpr double kMinRate = 1e2, kMaxRate = 1e13;
constexpr double kMaxStep = 8.0;
constexpr double kWeight = 0.5;

float finite_or_zero(float v) { return std::isfinite(v) ? v : 0.0f; }
}  // namespace

uint64_t advance_cost_rays(int level) {
  if (level < 0) level = 0;
  if (level >= kMaxLevel) return 0;
  const int next = level + 1;
  if (next <= kFirstFullLevel) return static_cast<uint64_t>(level_sample_count(next) - level_sample_count(level));
  return next == 6 ? 64u : 128u;
}

ThroughputEstimator::ThroughputEstimator(double start)
    : rate_(std::isfinite(start) && start > 0.0 ? clamp_rate(start, kMinRate, kMaxRate) : 2e6) {}

bool ThroughputEstimator::observe(uint64_t rays, double seconds) {
  if (rays < kMinMeasuredRays || !std::isfinite(seconds) || !(seconds > 0.0)) return false;
  double r = static_cast<double>(rays) / seconds;
  if (!std::isfinite(r)) return false;
  r = std::min(std::max(r, rate_ / kMaxStep), rate_ * kMaxStep);
  rate_ = clamp_rate(rate_ + kWeight * (r - rate_), kMinRate, kMaxRate);
  return true;
}

uint64_t ThroughputEstimator::ray_budget(double delta_t) const {
  if (!std::isfinite(delta_t) || delta_t < 0.0) delta_t = 0.0;
  const double rays = rate_ * delta_t;
  // 1e15 rays is beyond any frame; the cap keeps the conversion defined.
  const uint64_t b = rays >= 1e15 ? static_cast<uint64_t>(1e15) : static_cast<uint64_t>(rays);
  return std::max(b, kMinRayBudget);
}

double ThroughputEstimator::seconds_for(uint64_t rays) const { return static_cast<double>(rays) / rate_; }

double block_score(SamplingCriterion criterion, const ErrorModel &model, int level, float sl, float slm1) {
  sl = finite_or_zero(sl);
  slm1 = finite_or_zero(slm1);
  switch (criterion) {
    case SamplingCriterion::PredictedError:
      return model.sigma_r(level, sl, slm1);
    case SamplingCriterion::LevelError:
      return sl;
    case SamplingCriterion::ErrorGradient:
      return static_cast<double>(slm1) - sl;
    case SamplingCriterion::LevelOnly:
      return kMaxLevel - level;
  }
  return 0.0;
}

SamplingPlan plan_sampling(const BlockView &view, const ErrorModel &model, SamplingCriterion criterion, uint64_t budget,
                           const BlockFeatures *features) {
  return PlanRanking(view, model, criterion, features).plan(budget);
}

PlanRanking::PlanRanking(const BlockView &view, const ErrorModel &model, SamplingCriterion criterion,
                         const BlockFeatures *features, const double *scores)
    : view_(view) {
  if (view.count > 0 && (!view.levels || !view.sigma_l || !view.sigma_lm1))
    throw std::invalid_argument("plan_sampling: null block arrays");
  heap_.reserve(view.count);
  for (size_t i = 0; i < view.count; ++i) {
    const int l = std::min<int>(view.levels[i], kMaxLevel);
    frequencies_ += level_sample_count(l);
    if (l >= kMaxLevel) continue;
    ++candidates_[std::max(l, 0)];
    const double score = scores ? scores[i]
                         : features && criterion == SamplingCriterion::PredictedError
                             ? model.predict(features[i], l)
                             : block_score(criterion, model, l, view.sigma_l[i], view.sigma_lm1[i]);
    heap_.push_back({score, static_cast<uint32_t>(i)});
  }
  // A heap: a plan takes the top blocks only, often a small part of the frame.
  std::make_heap(heap_.begin(), heap_.end(), Later());
  order_.reserve(heap_.size());
}

SamplingPlan PlanRanking::plan(uint64_t budget) {
  SamplingPlan plan;
  plan.frequencies_after = frequencies_;
  int unvisited[kMaxLevel];  // candidates per level this walk has not reached yet
  std::copy(candidates_, candidates_ + kMaxLevel, unvisited);
  for (size_t pos = 0;; ++pos) {
    if (pos == order_.size()) {
      if (heap_.empty()) break;
      std::pop_heap(heap_.begin(), heap_.end(), Later());
      order_.push_back(heap_.back().index);
      heap_.pop_back();
    }
    const uint32_t index = order_[pos];
    const int l = std::min<int>(view_.levels[index], kMaxLevel);
    --unvisited[std::max(l, 0)];
    const uint64_t cost = advance_cost_rays(l);
    if (!plan.blocks.empty() && plan.rays + cost > budget) {
      // Walk further only while a block of some level left could still fit:
      // without this a costly block meeting a nearly spent budget ranked the
      // whole frame (at 1024x600 the largest part of planning).
      const uint64_t room = budget > plan.rays ? budget - plan.rays : 0;
      bool any = false;
      for (int k = 0; k < kMaxLevel && !any; ++k) any = unvisited[k] > 0 && advance_cost_rays(k) <= room;
      if (!any) break;
      continue;
    }
    plan.blocks.push_back(index);
    plan.rays += cost;
    plan.frequencies_after += level_sample_count(l + 1) - level_sample_count(l);
  }
  return plan;
}

}  // namespace balance
