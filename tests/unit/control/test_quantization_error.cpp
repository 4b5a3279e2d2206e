// SPDX-License-Identifier: LGPL-2.1-or-later
// The sampled RMS quantization error of an analysed frame (control/quantization_error.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/quant_tables.h"
#include "control/block_deviation.h"
#include "control/quantization_error.h"
#include "../codec/test_images.h"

using namespace balance;

namespace {
// The codec's step on a weighted luma frequency, written out from T.81 Annex K
// and libjpeg's scaling (codec/quant_tables.h): Q_k = clamp(floor(alpha T_k +
// 0.5), 1, 255), over T_k.
double codec_step(double alpha, int k) {
  return std::clamp(std::floor(alpha * kLumaTable[k] + 0.5), 1.0, 255.0) / kLumaTable[k];
}

// The formula of the header over every block, in double.
double full_error(const Encoder &enc, double alpha) {
  double sum = 0.0;
  float w[64];
  for (size_t b = 0; b < enc.block_count(); ++b) {
    enc.weighted_frequencies(b, 0, w);
    for (int k = 0; k < 64; ++k) {
      const double s = codec_step(alpha, k);
      const double x = static_cast<double>(w[k]) / s;
      const double e = (std::round(x) - x) * s;
      sum += e * e;
    }
  }
  return std::sqrt(sum / (64.0 * static_cast<double>(enc.block_count())));
}

double largest_step(double alpha) {
  double m = 0.0;
  for (int k = 0; k < 64; ++k) m = std::max(m, codec_step(alpha, k));
  return m;
}

// sigma over the luma weighted frequencies of two frames (the error model's
// unit): what eval-bench measures of a frame shown.
double luma_sigma(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b, int w, int h) {
  Encoder ea(w, h), eb(w, h);
  ea.analyze(a.data(), static_cast<size_t>(w) * 4, nullptr);
  eb.analyze(b.data(), static_cast<size_t>(w) * 4, nullptr);
  double sum = 0.0;
  float fa[64], fb[64];
  for (size_t blk = 0; blk < ea.block_count(); ++blk) {
    ea.weighted_frequencies(blk, 0, fa);
    eb.weighted_frequencies(blk, 0, fb);
    const double d = block_deviation(fa, fb);
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(ea.block_count()));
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
    EXPECT_LE(e, 0.5 * largest_step(alpha) + 1e-9) << alpha;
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

// The error is the one the decoder shows: a smooth frame coded at qualities
// 99, 90 and 50 and decoded, against its source, within 25 % (the decoded
// frame is rounded to 8 bits).  With the paper's step alpha in place of the
// codec's integer steps the error read 0.39 of the decoded one at quality 99.
TEST(QuantizationError, IsWhatTheDecoderShows) {
  const int w = 128, h = 96;
  const std::vector<uint8_t> src = test::smooth_frame(w, h);
  for (double alpha : {0.02, 0.2, 1.0}) {
    Encoder enc(w, h);
    std::vector<uint8_t> levels(enc.block_count(), 7), out, shown(src.size());
    enc.encode(src.data(), static_cast<size_t>(w) * 4, levels.data(), static_cast<float>(alpha), true, out);
    Decoder dec;
    dec.decode(out.data(), out.size(), shown.data(), static_cast<size_t>(w) * 4);
    const double e = sampled_quantization_error(enc, alpha, enc.block_count());
    const double decoded = luma_sigma(shown, src, w, h);
    std::printf("alpha %.2f: predicted %.5f, decoded %.5f\n", alpha, e, decoded);
    EXPECT_NEAR(e / decoded, 1.0, 0.25) << alpha;
  }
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
