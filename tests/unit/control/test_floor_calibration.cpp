// SPDX-License-Identifier: LGPL-2.1-or-later
// The quantization floor, predicted against measured (control/training_set.h,
// add_floor_sums): an unbiased model reads 1 at every alpha including the
// grid's ends, a biased one its bias, and the degenerate cases -- no samples,
// no error to measure, a constant block, non-finite inputs, a bad level --
// stay finite or read NaN, never divide by zero.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "control/block_deviation.h"
#include "control/error_model.h"
#include "control/training_set.h"

using namespace balance;

namespace {

// The heuristic model's level-7 quantized prediction, for any input.
double heuristic_floor(int k) { return 0.25 * alpha_grid()[k] / std::sqrt(12.0); }

BlockSample floor_sample(int level, double x, double y, double scale) {
  BlockSample s;
  s.level = level;
  s.sigma_l = static_cast<float>(x);
  s.sigma_lm1 = static_cast<float>(y);
  for (int k = 0; k < kNumAlphas; ++k) s.sigma_r_q_at[kMaxLevel][k] = static_cast<float>(scale * heuristic_floor(k));
  return s;
}

}  // namespace

TEST(FloorCalibration, NoSamplesReadNaN) {
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), {}, sums);
  for (int l = 0; l < kNumLevels; ++l)
    for (int k = 0; k < kNumAlphas; ++k) {
      EXPECT_EQ(sums[l][k].blocks, 0u);
      EXPECT_TRUE(std::isnan(sums[l][k].ratio()));
    }
}

TEST(FloorCalibration, AnUnbiasedModelReadsOneAtEveryAlphaIncludingTheBounds) {
  std::vector<BlockSample> ss;
  for (int l = 4; l < kNumLevels; ++l)
    for (double x : {0.0, 0.5, 3.0, 40.0}) ss.push_back(floor_sample(l, x, 0.5 * x, 1.0));
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), ss, sums);
  for (int l = 4; l < kNumLevels; ++l) {
    for (int k = 0; k < kNumAlphas; ++k) {
      EXPECT_EQ(sums[l][k].blocks, 4u);
      EXPECT_NEAR(sums[l][k].ratio(), 1.0, 1e-6) << "level " << l << " alpha " << alpha_grid()[k];
    }
    EXPECT_EQ(alpha_grid()[0], 0.02);  // the bounds the loop covered
    EXPECT_EQ(alpha_grid()[kNumAlphas - 1], 10.0);
  }
  EXPECT_EQ(sums[3][0].blocks, 0u);  // levels without samples stay empty
}

TEST(FloorCalibration, ABiasedModelReadsItsBias) {
  // Blocks that quantize with a fifth of the predicted error: the model reads 5x.
  std::vector<BlockSample> ss{floor_sample(6, 1.0, 2.0, 0.2), floor_sample(6, 4.0, 1.0, 0.2)};
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), ss, sums);
  for (int k = 0; k < kNumAlphas; ++k) EXPECT_NEAR(sums[6][k].ratio(), 5.0, 1e-5);
}

TEST(FloorCalibration, NoMeasuredErrorReadsNaNWithAFinitePrediction) {
  // Blocks that quantize exactly (an empty block): nothing to compare with.
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), {floor_sample(7, 0.0, 0.0, 0.0)}, sums);
  for (int k = 0; k < kNumAlphas; ++k) {
    EXPECT_EQ(sums[7][k].measured2, 0.0);
    EXPECT_GT(sums[7][k].predicted2, 0.0);
    EXPECT_TRUE(std::isfinite(sums[7][k].predicted2));
    EXPECT_TRUE(std::isnan(sums[7][k].ratio()));
  }
}

TEST(FloorCalibration, AConstantBlockMeasuresItsOwnQuantizationError) {
  // The same frequencies at every level (DC only): sigma_l = 0 from level 1 on,
  // and the level-7 target is the DC's own rounding error.
  float f[64] = {};
  f[0] = 3.3f;
  std::array<const float *, kNumLevels> freqs;
  freqs.fill(f);
  const auto samples = block_samples(freqs);
  const std::vector<BlockSample> ss(samples.begin(), samples.end());
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), ss, sums);
  for (int l = 0; l < kNumLevels; ++l) {
    if (l > 0) {
      EXPECT_EQ(samples[l].sigma_l, 0.0f);
    }
    for (int k = 0; k < kNumAlphas; ++k) {
      const double q = quantized_block_deviation(f, f, alpha_grid()[k]);
      EXPECT_NEAR(sums[l][k].measured2, q * q, 1e-6 * q * q + 1e-12);  // stored as float
      EXPECT_TRUE(std::isfinite(sums[l][k].predicted2));
    }
  }
}

TEST(FloorCalibration, NonFiniteInputsAndBadLevels) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<BlockSample> ss{floor_sample(6, nan, nan, 1.0), floor_sample(6, inf, 1.0, 1.0),
                              floor_sample(9, 1.0, 1.0, 1.0), floor_sample(-1, 1.0, 1.0, 1.0)};
  FloorCalibration sums{};
  add_floor_sums(ErrorModel::heuristic(), ss, sums);
  for (int k = 0; k < kNumAlphas; ++k) {
    EXPECT_EQ(sums[6][k].blocks, 2u);  // the two bad levels are skipped
    EXPECT_TRUE(std::isfinite(sums[6][k].predicted2));
    EXPECT_TRUE(std::isfinite(sums[6][k].ratio()));
  }
}
