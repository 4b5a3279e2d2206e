// SPDX-License-Identifier: LGPL-2.1-or-later
// Sampling control: ray costs, throughput smoothing, ranking and selection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "control/sampling_control.h"

using namespace balance;

namespace {
struct Blocks {
  std::vector<uint8_t> levels;
  std::vector<float> sl, slm1;
  BlockView view() const { return {levels.size(), levels.data(), sl.data(), slm1.data()}; }
};
}  // namespace

TEST(SamplingControl, AdvanceCostsAddUpToOneLevel7Render) {
  const uint64_t expected[] = {3, 4, 8, 16, 32, 64, 128, 0};
  uint64_t total = 0;
  for (int l = 0; l < kNumLevels; ++l) {
    EXPECT_EQ(advance_cost_rays(l), expected[l]) << l;
    total += advance_cost_rays(l);
  }
  // 1 initial ray + 255: 64 pixels x 4 passes.
  EXPECT_EQ(total + 1, 256u);
  EXPECT_EQ(advance_cost_rays(-5), 3u);
  EXPECT_EQ(advance_cost_rays(42), 0u);
}

TEST(SamplingControl, ThroughputSmoothedAndRobust) {
  ThroughputEstimator t(1e6);
  EXPECT_TRUE(t.observe(2000000, 1.0));
  EXPECT_DOUBLE_EQ(t.rays_per_second(), 1.5e6);
  // Unusable measurements change nothing.
  EXPECT_FALSE(t.observe(0, 0.1));
  EXPECT_FALSE(t.observe(10, 0.1));  // too few rays to time
  EXPECT_FALSE(t.observe(100000, 0.0));
  EXPECT_FALSE(t.observe(100000, -1.0));
  EXPECT_FALSE(t.observe(100000, std::nan("")));
  EXPECT_FALSE(t.observe(100000, std::numeric_limits<double>::infinity()));
  EXPECT_DOUBLE_EQ(t.rays_per_second(), 1.5e6);
  // One absurd timing moves it by a bounded factor only.
  EXPECT_TRUE(t.observe(1000000, 1e-12));
  EXPECT_LE(t.rays_per_second(), 1.5e6 * 4.5 + 1);
  // A real change is followed.
  for (int i = 0; i < 20; ++i) t.observe(300000, 1.0);
  EXPECT_NEAR(t.rays_per_second(), 3e5, 3e3);
  EXPECT_EQ(t.ray_budget(0.01), 3000u);
  EXPECT_EQ(t.ray_budget(0.0), kMinRayBudget);
  EXPECT_EQ(t.ray_budget(-1.0), kMinRayBudget);
  EXPECT_EQ(t.ray_budget(std::nan("")), kMinRayBudget);
  EXPECT_GT(t.ray_budget(1e300), 0u);
  ThroughputEstimator bad(std::nan(""));
  EXPECT_GT(bad.rays_per_second(), 0.0);
}

TEST(SamplingControl, CriteriaRankAsSpecified) {
  const ErrorModel model = ErrorModel::heuristic();  // sigma_r = sigma_l below level 7
  Blocks b;
  b.levels = {0, 1, 2, 3, 7};
  b.sl = {1.0f, 4.0f, 2.0f, 3.0f, 9.0f};
  b.slm1 = {9.0f, 4.5f, 2.5f, 8.0f, 9.0f};
  auto order = [&](SamplingCriterion c) { return plan_sampling(b.view(), model, c, 1000000).blocks; };
  EXPECT_EQ(order(SamplingCriterion::PredictedError), (std::vector<uint32_t>{1, 3, 2, 0}));
  EXPECT_EQ(order(SamplingCriterion::LevelError), (std::vector<uint32_t>{1, 3, 2, 0}));
  EXPECT_EQ(order(SamplingCriterion::ErrorGradient), (std::vector<uint32_t>{0, 3, 1, 2}));
  EXPECT_EQ(order(SamplingCriterion::LevelOnly), (std::vector<uint32_t>{0, 1, 2, 3}));
}

TEST(SamplingControl, SelectionFitsTheBudget) {
  const ErrorModel model = ErrorModel::heuristic();
  Blocks b;
  // Block 0 ranks first but costs 128 (6 -> 7); the others cost 3 (0 -> 1).
  b.levels = {6, 0, 0, 0, 0};
  b.sl = {10, 5, 4, 3, 2};
  b.slm1 = {0, 0, 0, 0, 0};
  SamplingPlan p = plan_sampling(b.view(), model, SamplingCriterion::LevelError, 10);
  // The top block is always taken (progress), nothing else fits.
  EXPECT_EQ(p.blocks, (std::vector<uint32_t>{0}));
  EXPECT_EQ(p.rays, 128u);
  p = plan_sampling(b.view(), model, SamplingCriterion::LevelError, 137);
  EXPECT_EQ(p.blocks, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(p.rays, 137u);
  // Skipping the expensive block lets cheaper ones fill the budget.
  b.sl = {1, 5, 4, 3, 2};
  p = plan_sampling(b.view(), model, SamplingCriterion::LevelError, 12);
  EXPECT_EQ(p.blocks, (std::vector<uint32_t>{1, 2, 3, 4}));
  EXPECT_EQ(p.rays, 12u);
  // Frequency count after the plan: 64 + 4 x 4.
  EXPECT_EQ(p.frequencies_after, 80u);
}

TEST(SamplingControl, DegenerateBlocks) {
  const ErrorModel model = ErrorModel::heuristic();
  EXPECT_TRUE(plan_sampling({}, model, SamplingCriterion::PredictedError, 100).blocks.empty());
  Blocks b;
  b.levels = {7, 7};
  b.sl = {1, 1};
  b.slm1 = {1, 1};
  EXPECT_TRUE(plan_sampling(b.view(), model, SamplingCriterion::PredictedError, 100).blocks.empty());
  // All-equal scores: ties by index; NaN and infinite sigmas count as 0.
  b.levels = {3, 3, 3, 3};
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  b.sl = {0, nan, inf, 0};
  b.slm1 = {0, 0, -inf, nan};
  for (auto c : {SamplingCriterion::PredictedError, SamplingCriterion::LevelError, SamplingCriterion::ErrorGradient,
                 SamplingCriterion::LevelOnly})
    EXPECT_EQ(plan_sampling(b.view(), model, c, 1000).blocks, (std::vector<uint32_t>{0, 1, 2, 3}));
  BlockView null_view{3, nullptr, nullptr, nullptr};
  EXPECT_THROW(plan_sampling(null_view, model, SamplingCriterion::LevelOnly, 10), std::invalid_argument);
}

// The plan is the greedy walk down the whole ranking (score, then index): a
// block that does not fit is skipped and cheaper ones below it still taken.
// plan_sampling stops the walk once no block left could fit; the plans must
// be those of the full walk, over mixed levels and budgets from tight to loose,
// and a PlanRanking walked again for other budgets must give the same plans.
TEST(SamplingControl, PlanIsTheGreedyWalkOfTheWholeRanking) {
  const ErrorModel model = ErrorModel::heuristic();
  uint32_t seed = 12345;
  auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
  for (int round = 0; round < 200; ++round) {
    Blocks b;
    const int n = 1 + static_cast<int>(next() % 300);
    for (int i = 0; i < n; ++i) {
      b.levels.push_back(static_cast<uint8_t>(next() % 8));
      b.sl.push_back(static_cast<float>(next() % 1000) / 10.0f);
      b.slm1.push_back(static_cast<float>(next() % 1000) / 10.0f);
    }
    PlanRanking ranking(b.view(), model, SamplingCriterion::PredictedError);  // reused for three budgets
    for (int walk = 0; walk < 3; ++walk) {
      const uint64_t budget = 1 + next() % (round % 2 ? 200 : 20000);
      struct R {
        double score;
        uint32_t i;
      };
      std::vector<R> all;
      for (int i = 0; i < n; ++i)
        if (b.levels[i] < kMaxLevel)
          all.push_back({block_score(SamplingCriterion::PredictedError, model, b.levels[i], b.sl[i], b.slm1[i]),
                         static_cast<uint32_t>(i)});
      std::sort(all.begin(), all.end(),
                [](const R &x, const R &y) { return x.score != y.score ? x.score > y.score : x.i < y.i; });
      std::vector<uint32_t> want;
      uint64_t rays = 0;
      for (const R &r : all) {
        const uint64_t c = advance_cost_rays(b.levels[r.i]);
        if (!want.empty() && rays + c > budget) continue;
        want.push_back(r.i);
        rays += c;
      }
      const SamplingPlan plan = plan_sampling(b.view(), model, SamplingCriterion::PredictedError, budget);
      ASSERT_EQ(plan.blocks, want) << "round " << round;
      ASSERT_EQ(plan.rays, rays);
      const SamplingPlan again = ranking.plan(budget);
      ASSERT_EQ(again.blocks, want) << "round " << round << " walk " << walk;
      ASSERT_EQ(again.frequencies_after, plan.frequencies_after);
    }
  }
}
