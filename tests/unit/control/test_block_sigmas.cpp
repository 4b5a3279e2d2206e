// SPDX-License-Identifier: LGPL-2.1-or-later
// SigmaTracker (the encoder's per-block sigmas) and block_samples (the
// trainer's), which must agree on the conventions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "codec/block_levels.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/quant_tables.h"
#include "control/block_deviation.h"
#include "control/sigma_tracker.h"
#include "control/training_set.h"
#include "../codec/test_images.h"

using namespace balance;

namespace {
// Weighted frequencies of one block at each level: the reference with the
// frequencies a level lacks zeroed, plus an undersampling error that halves
// per level.
std::vector<std::array<float, 64>> block_levels(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 10.0f);
  std::array<float, 64> ref;
  for (auto &f : ref) f = g(rng);
  std::vector<std::array<float, 64>> out(kNumLevels);
  for (int l = 0; l < kNumLevels; ++l) {
    const int n = level_sample_count(l);
    for (int k = 0; k < 64; ++k) {
      out[l][k] = k < n ? ref[k] + (l < kMaxLevel ? g(rng) * std::ldexp(1.0f, -l) : 0.0f) : 0.0f;
    }
  }
  return out;
}
}  // namespace

TEST(SigmaTracker, FollowsTheLevelsOfEachBlock) {
  const auto f = block_levels(3);
  SigmaTracker t;
  t.reset(3);
  BlockView v = t.view();
  ASSERT_EQ(v.count, 3u);
  EXPECT_EQ(v.levels[1], 0);
  EXPECT_EQ(v.sigma_l[1], 0.0f);

  const float zero[64] = {};
  ASSERT_TRUE(t.update(1, 0, f[0].data()));
  v = t.view();
  EXPECT_FLOAT_EQ(v.sigma_l[1], static_cast<float>(block_deviation(f[0].data(), zero)));
  EXPECT_EQ(v.sigma_lm1[1], 0.0f);
  for (int l = 1; l < kNumLevels; ++l) {
    const float before = t.view().sigma_l[1];
    ASSERT_TRUE(t.update(1, l, f[l].data()));
    v = t.view();
    EXPECT_EQ(v.levels[1], l);
    EXPECT_FLOAT_EQ(v.sigma_l[1], static_cast<float>(block_deviation(f[l].data(), f[l - 1].data())));
    EXPECT_EQ(v.sigma_lm1[1], before);
  }
  // Other blocks untouched; bad updates rejected without changes.
  EXPECT_EQ(v.levels[0], 0);
  EXPECT_EQ(v.sigma_l[2], 0.0f);
  const float s = v.sigma_l[1];
  EXPECT_FALSE(t.update(1, 7, f[7].data()));  // not above the current level
  EXPECT_FALSE(t.update(3, 0, f[0].data()));  // no such block
  EXPECT_FALSE(t.update(0, 8, f[0].data()));
  EXPECT_FALSE(t.update(0, -1, f[0].data()));
  EXPECT_FALSE(t.update(0, 0, nullptr));
  EXPECT_EQ(t.view().sigma_l[1], s);
  // Non-finite frequencies count as zero.
  float bad[64];
  for (auto &x : bad) x = std::nanf("");
  ASSERT_TRUE(t.update(2, 0, bad));
  EXPECT_EQ(t.view().sigma_l[2], 0.0f);
  t.reset(0);
  EXPECT_EQ(t.view().count, 0u);
}

TEST(BlockSamples, AgreeWithTheTrackerAndTheConventions) {
  const auto f = block_levels(5);
  std::array<const float *, kNumLevels> p;
  for (int l = 0; l < kNumLevels; ++l) p[l] = f[l].data();
  const auto samples = block_samples(p);
  SigmaTracker t;
  t.reset(1);
  for (int l = 0; l < kNumLevels; ++l) {
    t.update(0, l, p[l]);
    const BlockSample &s = samples[l];
    EXPECT_EQ(s.level, l);
    EXPECT_FLOAT_EQ(s.sigma_l, t.view().sigma_l[0]) << l;
    EXPECT_FLOAT_EQ(s.sigma_lm1, t.view().sigma_lm1[0]) << l;
    if (l < kMaxLevel) {
      EXPECT_FLOAT_EQ(s.sigma_r_next(), samples[l + 1].sigma_r()) << l;
      EXPECT_FLOAT_EQ(s.sigma_r_q_at[l + 1][4], samples[l + 1].sigma_r_q_at[l + 1][4]) << l;
    }
    // Every level's targets are the block's own at that level: the same in
    // every sample of the block.
    for (int m = l; m < kNumLevels; ++m) {
      EXPECT_FLOAT_EQ(s.sigma_r_at[m], samples[m].sigma_r()) << l << " " << m;
      EXPECT_FLOAT_EQ(s.sigma_r_q_at[m][7], samples[0].sigma_r_q_at[m][7]) << l << " " << m;
    }
  }
  EXPECT_EQ(samples[kMaxLevel].sigma_r(), 0.0f);
  EXPECT_EQ(samples[kMaxLevel].sigma_r_next(), 0.0f);
  // At level 7 only quantization is left: at most half the codec's largest
  // step on a weighted frequency at alpha 0.02 (1 / 10) up.
  EXPECT_LE(samples[kMaxLevel].sigma_r_q_at[kMaxLevel][0], 0.05f);
  EXPECT_GT(samples[kMaxLevel].sigma_r_q_at[kMaxLevel][kNumAlphas - 1], 1.0f);
  EXPECT_GT(samples[0].sigma_r(), samples[5].sigma_r());
  TrainingSet set;
  for (const auto &s : samples) EXPECT_NO_THROW(set.add(s));
  p[3] = nullptr;
  EXPECT_THROW(block_samples(p), std::invalid_argument);
}

// The measured quantization floor (block_deviation.h, frame_error.h): a
// level-7 block's own quantization error at every grid alpha.  It is the
// quantized sigma_r the trainer records for that block at level 7, exactly.
TEST(SigmaTracker, ALevel7BlockCarriesItsMeasuredFloor) {
  const auto f = block_levels(5);
  SigmaTracker t;
  t.reset(2);
  for (int l = 0; l < kMaxLevel; ++l) ASSERT_TRUE(t.update(0, l, f[l].data()));
  ASSERT_NE(t.view().floor, nullptr);
  for (int k = 0; k < kNumAlphas; ++k) EXPECT_EQ(t.view().floor[k], 0.0f) << "set before level 7";
  ASSERT_TRUE(t.update(0, kMaxLevel, f[kMaxLevel].data()));
  std::array<const float *, kNumLevels> ptr;
  for (int l = 0; l < kNumLevels; ++l) ptr[l] = f[l].data();
  const BlockSample top = block_samples(ptr)[kMaxLevel];
  const BlockView v = t.view();
  for (int k = 0; k < kNumAlphas; ++k) {
    const double a = alpha_grid()[k];
    // (in float, vectorized: within 1e-5 of the double reference)
    const double ref = quantized_block_deviation(f[kMaxLevel].data(), f[kMaxLevel].data(), a);
    EXPECT_NEAR(v.floor[k], ref, 1e-5 * ref + 1e-9) << k;
    EXPECT_NEAR(v.floor[k], top.sigma_r_q_at[kMaxLevel][k], 1e-5 * ref + 1e-9) << k;
    // A uniform quantizer's error is at most half a step per frequency.
    const auto steps = luma_weighted_steps(static_cast<float>(a));
    EXPECT_LE(v.floor[k], 0.5 * *std::max_element(steps.begin(), steps.end()) + 1e-6) << k;
  }
  for (int k = 0; k < kNumAlphas; ++k) EXPECT_EQ(v.floor[kNumAlphas + k], 0.0f) << "block 1 untouched";
  t.reset(2);
  for (int k = 0; k < 2 * kNumAlphas; ++k) EXPECT_EQ(t.view().floor[k], 0.0f) << "reset clears it";
}

TEST(QuantizationFloor, DegenerateBlocks) {
  float out[kNumAlphas];
  const float zero[64] = {};
  quantization_floor(zero, out);
  for (float v : out) EXPECT_EQ(v, 0.0f);
  // Frequencies on the codec's steps at the finest grid alpha quantize
  // without error there.
  float grid[64];
  const auto finest = luma_weighted_steps(kAlphaMin);
  for (int k = 0; k < 64; ++k) grid[k] = finest[k] * static_cast<float>(k - 32);
  quantization_floor(grid, out);
  EXPECT_NEAR(out[0], 0.0, 1e-6);
  // Huge and non-finite frequencies stay finite.
  float big[64];
  for (float &v : big) v = 1e30f;
  big[1] = INFINITY, big[2] = NAN, big[3] = -INFINITY;
  quantization_floor(big, out);
  for (float v : out) EXPECT_TRUE(std::isfinite(v) && v >= 0.0f);
  // Ties: half a step is half a step away whichever way it rounds.
  float tie[64] = {};
  tie[0] = static_cast<float>(0.5 * alpha_grid()[15]);
  tie[1] = -tie[0];
  quantization_floor(tie, out);
  EXPECT_NEAR(out[15], quantized_block_deviation(tie, tie, alpha_grid()[15]), 1e-6);
  // Random blocks: the scalar double reference at every grid alpha.
  std::mt19937 rng(11);
  std::normal_distribution<float> g(0.0f, 3.0f);
  for (int n = 0; n < 50; ++n) {
    float w[64];
    for (float &v : w) v = g(rng);
    quantization_floor(w, out);
    for (int k = 0; k < kNumAlphas; ++k) {
      const double ref = quantized_block_deviation(w, w, alpha_grid()[k]);
      EXPECT_NEAR(out[k], ref, 1e-5 * ref + 1e-7) << n << " " << k;
    }
  }
}

// The floor is the error the decoder shows: the RMS of the blocks' floors of
// a smooth frame coded at the grid's alpha 0.02, 0.521 and 10 (qualities 99,
// 74 and 5) and decoded, against the source, within 25 % (the decoded frame
// is rounded to 8 bits).  With the paper's step alpha in place of the codec's
// integer steps the floor read 0.39 of the decoded error at alpha 0.02 (and
// 1.0 at the other two: the frame has no energy where the steps clamp at 255).
TEST(QuantizationFloor, IsWhatTheDecoderShows) {
  const int w = 128, h = 96;
  const std::vector<uint8_t> src = test::smooth_frame(w, h);
  for (int k : {0, 4, kNumAlphas - 1}) {
    const float alpha = static_cast<float>(alpha_grid()[k]);
    Encoder enc(w, h);
    std::vector<uint8_t> levels(enc.block_count(), kMaxLevel), out, shown(src.size());
    enc.encode(src.data(), static_cast<size_t>(w) * 4, levels.data(), alpha, true, out);
    Decoder dec;
    dec.decode(out.data(), out.size(), shown.data(), static_cast<size_t>(w) * 4);
    Encoder seen(w, h);
    seen.analyze(shown.data(), static_cast<size_t>(w) * 4, nullptr);
    double floor2 = 0.0, decoded2 = 0.0;
    float f[64], g[64], fl[kNumAlphas];
    for (size_t b = 0; b < enc.block_count(); ++b) {
      enc.weighted_frequencies(b, 0, f);
      seen.weighted_frequencies(b, 0, g);
      quantization_floor(f, fl);
      floor2 += static_cast<double>(fl[k]) * fl[k];
      const double d = block_deviation(f, g);
      decoded2 += d * d;
    }
    const double ratio = std::sqrt(floor2 / decoded2);
    std::printf("alpha %.3f: floor / decoded error %.3f\n", alpha, ratio);
    EXPECT_NEAR(ratio, 1.0, 0.25) << alpha;
  }
}
