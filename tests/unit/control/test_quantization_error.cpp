// SPDX-License-Identifier: LGPL-2.1-or-later
// The sampled RMS quantization error of an analysed frame (control/quantization_error.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "codec/encoder.h"
#include "control/quantization_error.h"
#include "../codec/test_images.h"

using namespace balance;

namespace {
// The formula of the header over every block, in double.
double full_error(const Encoder &enc, double alpha) {
  double sum = 0.0;
  float w[64];
  for (size_t b = 0; b < enc.block_count(); ++b) {
    enc.weighted_frequencies(b, 0, w);
    for (float v : w) {
      const double x = static_cast<double>(v) / alpha;
      const double e = std::round(x) - x;
      sum += e * e;
    }
  }
  return alpha * std::sqrt(sum / (64.0 * static_cast<double>(enc.block_count())));
}

std::unique_ptr<Encoder> analysed(const std::vector<uint8_t> &img, int w, int h) {
  auto enc = std::make_unique<Encoder>(w, h);
  std::vector<uint8_t> levels(enc->block_count(), 7);
  enc->analyze(img.data(), static_cast<size_t>(w) * 4, levels.data());
  return enc;
}
}  // namespace

TEST(QuantizationError, MatchesTheFormulaOverAllBlocksOfASmallFrame) {
  const int w = 64, h = 48;  // 48 blocks: all of them sampled
  const auto owned = analysed(test::smooth_frame(w, h), w, h);
  const Encoder &enc = *owned;
  for (double alpha : {0.05, 0.3, 1.0, 4.0}) {
    const double e = sampled_quantization_error(enc, alpha);
    EXPECT_GT(e, 0.0) << alpha;
    EXPECT_NEAR(e, full_error(enc, alpha), 1e-4 * alpha) << alpha;
    // A uniform rounding error is at most half a step.
    EXPECT_LE(e, 0.5 * alpha + 1e-9) << alpha;
  }
}

TEST(QuantizationError, SamplesEveryStrideThBlock) {
  const int w = 256, h = 160;  // 640 blocks, stride 2 at 256 samples
  const auto owned = analysed(test::noise_frame(w, h, 3), w, h);
  const Encoder &enc = *owned;
  const double sampled = sampled_quantization_error(enc, 0.5);
  const double all = sampled_quantization_error(enc, 0.5, enc.block_count());
  EXPECT_NEAR(all, full_error(enc, 0.5), 1e-4);
  // Noise: the sample sees about the same error as the whole frame.
  EXPECT_NEAR(sampled, all, 0.05 * all);
  // max_blocks 0 is taken as 1 (every block per stride N): the first block only.
  EXPECT_GE(sampled_quantization_error(enc, 0.5, 0), 0.0);
}

TEST(QuantizationError, DegenerateInputsGiveZero) {
  const int w = 16, h = 16;
  const auto flat_owned = analysed(std::vector<uint8_t>(static_cast<size_t>(w) * h * 4, 0), w, h);
  const Encoder &flat = *flat_owned;
  const auto owned = analysed(test::smooth_frame(w, h), w, h);
  const Encoder &enc = *owned;
  for (double alpha : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    EXPECT_EQ(sampled_quantization_error(enc, alpha), 0.0) << alpha;
  // A flat frame: its DC only.
  EXPECT_NEAR(sampled_quantization_error(flat, 1.0), full_error(flat, 1.0), 1e-6);
}
