// SPDX-License-Identifier: LGPL-2.1-or-later
// The transforms against direct definitions: the AAN DCT pair against the
// orthonormal DCT sum, the sparse DCT's conditioning and interpolation, the
// quality <-> alpha mapping and the quantization steps against libjpeg's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "codec/block_levels.h"
#include "codec/color.h"
#include "codec/fast_dct.h"
#include "codec/quant_tables.h"
#include "codec/sparse_dct.h"

using namespace balance;

namespace {
void direct_dct(const float *f, double *F) {
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u) {
      double s = 0.0;
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) s += f[y * 8 + x] * dct_basis(u, x) * dct_basis(v, y);
      F[v * 8 + u] = s;
    }
}
}  // namespace

TEST(FastDct, ForwardMatchesDefinition) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> d(-128.0f, 127.0f);
  for (int trial = 0; trial < 20; ++trial) {
    float blk[64];
    for (float &x : blk) x = d(rng);
    double F[64];
    direct_dct(blk, F);
    forward_aan(blk);
    for (int k = 0; k < 64; ++k) EXPECT_NEAR(blk[k] / (8.0 * aan_scale()[k]), F[k], 2e-3) << k;
  }
}

TEST(FastDct, InverseUndoesForward) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> d(-128.0f, 127.0f);
  float orig[64], blk[64];
  for (int k = 0; k < 64; ++k) orig[k] = blk[k] = d(rng);
  forward_aan(blk);
  // forward gives 8 s F; inverse wants s F and gives 8 f: divide by 8 twice.
  for (int k = 0; k < 64; ++k) blk[k] /= 8.0f;
  inverse_aan(blk);
  for (int k = 0; k < 64; ++k) EXPECT_NEAR(blk[k] / 8.0f, orig[k], 1e-3) << k;
}

TEST(FastDct, FlatAndZeroBlocks) {
  float blk[64];
  for (float &x : blk) x = 0.0f;
  forward_aan(blk);
  for (float x : blk) EXPECT_EQ(x, 0.0f);
  for (float &x : blk) x = 100.0f;
  forward_aan(blk);
  EXPECT_NEAR(blk[0] / 8.0f, 800.0f, 1e-3);  // F_00 = 8 * mean
  for (int k = 1; k < 64; ++k) EXPECT_NEAR(blk[k], 0.0f, 1e-3);
}

TEST(SparseDct, ConditionNumbersWithinBound) {
  const SparseDct &s = SparseDct::get();
  for (int l = 0; l < kNumLevels; ++l) {
    EXPECT_GE(s.condition_number(l), 1.0 - 1e-9);
    EXPECT_LE(s.condition_number(l), 3.25) << "level " << l;
  }
  for (int l = kFirstFullLevel; l < kNumLevels; ++l) EXPECT_NEAR(s.condition_number(l), 1.0, 1e-9);
}

TEST(SparseDct, ReconstructionPassesThroughSamples) {
  const auto &order = level_pixel_order();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> d(-128.0f, 127.0f);
  for (int l = 0; l < kFirstFullLevel; ++l) {
    const int n = level_sample_count(l);
    float samples[64], coef[64];
    for (int i = 0; i < n; ++i) samples[i] = d(rng);
    SparseDct::get().forward(l, samples, coef);
    for (int i = 0; i < n; ++i) {
      const int p = order[i];
      double f = 0.0;
      for (int k = 0; k < n; ++k) {
        const int q = level_frequencies(l)[k];
        f += coef[k] * dct_basis(q % 8, p % 8) * dct_basis(q / 8, p / 8);
      }
      EXPECT_NEAR(f, samples[i], 1e-3) << "level " << l << " sample " << i;
    }
  }
}

TEST(SparseDct, FlatSamplesGiveOnlyDc) {
  for (int l = 0; l < kFirstFullLevel; ++l) {
    float samples[64], coef[64];
    for (float &x : samples) x = 50.0f;
    SparseDct::get().forward(l, samples, coef);
    EXPECT_NEAR(coef[0], 400.0f, 1e-2) << l;  // same scale as the full DCT
    for (int k = 1; k < level_sample_count(l); ++k) EXPECT_NEAR(coef[k], 0.0f, 1e-3) << l;
  }
}

TEST(SparseDct, RejectsFullLevels) {
  float s[64] = {}, c[64];
  EXPECT_THROW(SparseDct::get().forward(5, s, c), std::invalid_argument);
  EXPECT_THROW(SparseDct::get().forward(-1, s, c), std::invalid_argument);
}

TEST(Quant, QualityAlphaMapping) {
  EXPECT_FLOAT_EQ(alpha_from_quality(50), 1.0f);
  EXPECT_FLOAT_EQ(alpha_from_quality(99), 0.02f);
  EXPECT_FLOAT_EQ(alpha_from_quality(5), 10.0f);
  EXPECT_FLOAT_EQ(alpha_from_quality(10), 5.0f);
  EXPECT_FLOAT_EQ(alpha_from_quality(20), 2.5f);
  EXPECT_FLOAT_EQ(alpha_from_quality(90), 0.2f);
  EXPECT_FLOAT_EQ(alpha_from_quality(100), 0.02f);  // clamped to the range
  EXPECT_FLOAT_EQ(alpha_from_quality(1), 10.0f);
  for (int q = 5; q <= 99; ++q) EXPECT_EQ(quality_from_alpha(alpha_from_quality(q)), q);
}

TEST(Quant, StepsEqualLibjpeg) {
  for (int q = 5; q <= 99; ++q) {
    const int scale = q < 50 ? 5000 / q : 200 - 2 * q;
    const QuantSteps s = quant_steps(alpha_from_quality(q));
    for (int k = 0; k < 64; ++k) {
      const long lj = std::clamp((kLumaTable[k] * static_cast<long>(scale) + 50) / 100, 1l, 255l);
      const long cj = std::clamp((kChromaTable[k] * static_cast<long>(scale) + 50) / 100, 1l, 255l);
      EXPECT_EQ(static_cast<long>(s.luma[k]), lj) << "q " << q << " k " << k;
      EXPECT_EQ(static_cast<long>(s.chroma[k]), cj) << "q " << q << " k " << k;
    }
  }
}

// The colour conversions (SIMD where available) against the formulas of
// color.h evaluated in the same float order, on an odd width so the scalar
// tail runs too; out-of-range YCbCr must clamp.
TEST(Color, MatchesFormulasBothWays) {
  const int w = 37, h = 8, pw = 40;
  std::mt19937 rng(11);
  std::vector<uint8_t> rgba(w * h * 4);
  for (auto &b : rgba) b = static_cast<uint8_t>(rng());
  std::vector<float> y(pw * 8), cb(pw * 8), cr(pw * 8);
  rgba_to_ycbcr_strip(rgba.data(), w * 4, w, h, 0, pw, y.data(), cb.data(), cr.data());
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < pw; ++x) {
      const uint8_t *p = &rgba[(r * w + std::min(x, w - 1)) * 4];
      const float R = p[0], G = p[1], B = p[2];
      ASSERT_EQ(y[r * pw + x], 0.299f * R + 0.587f * G + 0.114f * B - 128.0f);
      ASSERT_EQ(cb[r * pw + x], -0.168736f * R - 0.331264f * G + 0.5f * B);
      ASSERT_EQ(cr[r * pw + x], 0.5f * R - 0.418688f * G - 0.081312f * B);
    }
  std::uniform_real_distribution<float> d(-300.0f, 300.0f);
  for (auto *v : {&y, &cb, &cr})
    for (float &f : *v) f = d(rng);
  std::vector<uint8_t> out(w * h * 4);
  ycbcr_strip_to_rgba(y.data(), cb.data(), cr.data(), pw, w, h, 0, out.data(), w * 4);
  auto to_byte = [](float v) { return static_cast<int>(std::min(std::max(v + 128.5f, 0.0f), 255.0f)); };
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      const int i = r * pw + x;
      const uint8_t *p = &out[(r * w + x) * 4];
      ASSERT_EQ(p[0], to_byte(y[i] + 1.402f * cr[i]));
      ASSERT_EQ(p[1], to_byte(y[i] - 0.344136f * cb[i] - 0.714136f * cr[i]));
      ASSERT_EQ(p[2], to_byte(y[i] + 1.772f * cb[i]));
      ASSERT_EQ(p[3], 255);
    }
}
