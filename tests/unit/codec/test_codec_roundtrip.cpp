// SPDX-License-Identifier: LGPL-2.1-or-later
// Encoder -> decoder round trips: PSNR per level and alpha, exact samples at
// fine quantization, tiny residual frames for a still scene, bit-exact
// determinism, the size probe, and the controller's deviation signal.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "codec/block_levels.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/level_deviation.h"
#include "codec/quant_tables.h"
#include "tests/unit/codec/test_images.h"

using namespace balance;
using balance::test::psnr_rgb;
using balance::test::smooth_frame;

namespace {
constexpr int W = 96, H = 72;  // 12 x 9 blocks

std::vector<uint8_t> roundtrip(Encoder &enc, Decoder &dec, const std::vector<uint8_t> &img, const uint8_t *levels,
                               float alpha, bool key, size_t *bytes = nullptr) {
  std::vector<uint8_t> bits;
  enc.encode(img.data(), W * 4, levels, alpha, key, bits);
  if (bytes) *bytes = bits.size();
  std::vector<uint8_t> out(W * H * 4, 0);
  dec.decode(bits.data(), bits.size(), out.data(), W * 4);
  return out;
}
}  // namespace

// Smooth content: every level keeps the PSNR its sample density allows.
// Thresholds sit 0.5-1 dB under the figures measured when this was written.
TEST(Roundtrip, PsnrPerLevelAndAlpha) {
  const auto img = smooth_frame(W, H);
  struct Case {
    int level;
    float alpha;
    double min_psnr;
  };
  // Measured (this file's smooth_frame, 96x72): l0 22.19, l1 25.39, l2 26.15,
  // l3 27.59, l4 31.55, l5/l7 53.06 dB at alpha 0.02; l7 38.81 / 32.75 / 27.34 /
  // 24.56 dB at alpha 0.2 / 1 / 5 / 10; l3 27.18 at alpha 1; l0 21.28 at alpha 10.
  const Case cases[] = {
      {0, 0.02f, 21.5}, {1, 0.02f, 24.7}, {2, 0.02f, 25.5}, {3, 0.02f, 26.9}, {4, 0.02f, 30.8},
      {5, 0.02f, 52.0}, {7, 0.02f, 52.0}, {7, 0.2f, 38.0},  {7, 1.0f, 32.0},  {7, 5.0f, 26.6},
      {7, 10.0f, 23.8}, {3, 1.0f, 26.5},  {0, 10.0f, 20.5},
  };
  for (const Case &c : cases) {
    Encoder enc(W, H);
    Decoder dec;
    std::vector<uint8_t> levels(enc.block_count(), static_cast<uint8_t>(c.level));
    const auto out = roundtrip(enc, dec, img, levels.data(), c.alpha, true);
    const double p = psnr_rgb(img, out);
    EXPECT_GE(p, c.min_psnr) << "level " << c.level << " alpha " << c.alpha;
    std::printf("level %d alpha %.2f: PSNR %.2f dB\n", c.level, c.alpha, p);
  }
}

TEST(Roundtrip, SparseLevelsReproduceTheirSamples) {
  const auto img = smooth_frame(W, H);
  const auto &order = level_pixel_order();
  for (int l = 0; l < kFirstFullLevel; ++l) {
    Encoder enc(W, H);
    Decoder dec;
    std::vector<uint8_t> levels(enc.block_count(), static_cast<uint8_t>(l));
    const auto out = roundtrip(enc, dec, img, levels.data(), kAlphaMin, true);
    int worst = 0;
    for (int by = 0; by < H / 8; ++by)
      for (int bx = 0; bx < W / 8; ++bx)
        for (int i = 0; i < level_sample_count(l); ++i) {
          const size_t px = (static_cast<size_t>(by * 8 + order[i] / 8) * W + bx * 8 + order[i] % 8) * 4;
          for (int ch = 0; ch < 3; ++ch) worst = std::max(worst, std::abs(img[px + ch] - out[px + ch]));
        }
    EXPECT_LE(worst, 3) << "level " << l;
  }
}

TEST(Roundtrip, MixedLevelsAndOddSize) {
  const int w = 37, h = 21;  // partial blocks on both edges
  const auto img = smooth_frame(w, h);
  Encoder enc(w, h);
  Decoder dec;
  std::vector<uint8_t> levels(enc.block_count());
  for (size_t b = 0; b < levels.size(); ++b) levels[b] = static_cast<uint8_t>(b % 8);
  std::vector<uint8_t> bits, out(w * h * 4);
  enc.encode(img.data(), w * 4, levels.data(), 0.1f, true, bits);
  const FrameHeader hdr = dec.decode(bits.data(), bits.size(), out.data(), w * 4);
  EXPECT_EQ(hdr.width, w);
  EXPECT_EQ(hdr.height, h);
  EXPECT_EQ(dec.levels(), levels);
  EXPECT_GE(psnr_rgb(img, out), 18.5);  // measured 19.09: a third of the blocks at levels 0..2
  for (size_t i = 3; i < out.size(); i += 4) ASSERT_EQ(out[i], 255);
}

// A 0/255 checkerboard ((x + y) odd = 255, or the opposite phase) at the
// smallest alpha.  Levels 0 and 4 sample only pixels with x + y even (level 0:
// (5,5); level 4: the checkerboard itself), so every sample is one extreme and
// the block must decode flat at that extreme: an overflow in the colour
// conversion, the IDCT or the final clamp would wrap 255 to 0 or 0 to 255.
// Level 7 codes the full pattern (the highest frequencies at full contrast).
TEST(Roundtrip, ExtremeValuesDoNotWrap) {
  for (int phase : {0, 1}) {
    std::vector<uint8_t> img(W * H * 4);
    for (size_t i = 0; i < img.size(); ++i)
      img[i] = i % 4 == 3 ? 255 : (((i / 4) % W + i / (4 * W) + phase) % 2 ? 255 : 0);
    const int sampled = phase ? 255 : 0;  // the value at every pixel with x + y even
    for (int l : {0, 4, 7}) {
      Encoder enc(W, H);
      Decoder dec;
      std::vector<uint8_t> levels(enc.block_count(), static_cast<uint8_t>(l));
      const auto out = roundtrip(enc, dec, img, levels.data(), kAlphaMin, true);
      if (l == 7) {
        // Measured: identical (psnr_rgb's 99 dB); bound: identical.
        EXPECT_EQ(out, img) << "phase " << phase;
        continue;
      }
      // Measured: every pixel exactly the sampled extreme; bound 2.
      int worst = 0;
      for (size_t i = 0; i < out.size(); ++i)
        if (i % 4 != 3) worst = std::max(worst, std::abs(int(out[i]) - sampled));
      std::printf("phase %d level %d: largest distance from %d: %d\n", phase, l, sampled, worst);
      EXPECT_LE(worst, 2) << "level " << l << " phase " << phase;
    }
  }
}

TEST(Residual, StillSceneGivesTinyDeltaFrames) {
  const auto img = smooth_frame(W, H);
  Encoder enc(W, H);
  Decoder dec;
  size_t key_bytes = 0, delta_bytes = 0;
  const auto first = roundtrip(enc, dec, img, nullptr, 0.5f, true, &key_bytes);
  for (int i = 0; i < 3; ++i) {
    const auto out = roundtrip(enc, dec, img, nullptr, 0.5f, false, &delta_bytes);
    EXPECT_EQ(out, first);
  }
  EXPECT_GT(key_bytes, 1000u);
  EXPECT_LT(delta_bytes, 80u);  // header + a few LZ4 sequences of zeros
  RecordProperty("key_bytes", std::to_string(key_bytes));
  RecordProperty("delta_bytes", std::to_string(delta_bytes));
}

TEST(Residual, MovingSceneDeltaDecodesLikeKey) {
  Encoder enc(W, H), enc_key(W, H);
  Decoder dec, dec_key;
  std::vector<uint8_t> levels(enc.block_count(), 7);
  for (int i = 0; i < 6; ++i) {
    const auto img = smooth_frame(W, H, i);
    // A block changing level between frames is coded intra; the rest as residual.
    levels[i] = static_cast<uint8_t>(i % 5);
    const auto a = roundtrip(enc, dec, img, levels.data(), 0.3f, i == 0);
    const auto b = roundtrip(enc_key, dec_key, img, levels.data(), 0.3f, true);
    EXPECT_EQ(a, b) << "frame " << i;  // residual coding is lossless on the quantized values
  }
}

TEST(Residual, AlphaChangeFallsBackToIntra) {
  const auto img = smooth_frame(W, H);
  Encoder enc(W, H);
  Decoder dec;
  roundtrip(enc, dec, img, nullptr, 0.5f, true);
  size_t bytes = 0;
  const auto out = roundtrip(enc, dec, img, nullptr, 2.0f, false, &bytes);
  EXPECT_GT(bytes, 200u);  // nothing to predict from: a full intra coding
  EXPECT_GE(psnr_rgb(img, out), 28.0);
}

TEST(Determinism, BitExactAcrossInstances) {
  std::vector<uint8_t> bits[2], pix[2];
  for (int r = 0; r < 2; ++r) {
    Encoder enc(W, H);
    Decoder dec;
    std::vector<uint8_t> levels(enc.block_count());
    for (size_t b = 0; b < levels.size(); ++b) levels[b] = static_cast<uint8_t>((b * 5) % 8);
    for (int i = 0; i < 3; ++i) {
      const auto img = smooth_frame(W, H, i);
      std::vector<uint8_t> b, p(W * H * 4);
      enc.encode(img.data(), W * 4, levels.data(), 0.7f, i == 0, b);
      dec.decode(b.data(), b.size(), p.data(), W * 4);
      bits[r].insert(bits[r].end(), b.begin(), b.end());
      pix[r].insert(pix[r].end(), p.begin(), p.end());
    }
  }
  EXPECT_EQ(bits[0], bits[1]);
  EXPECT_EQ(pix[0], pix[1]);
}

TEST(SizeProbe, MatchesEmitAndChangesNothing) {
  const auto img = smooth_frame(W, H);
  Encoder enc(W, H), twin(W, H);
  std::vector<uint8_t> a, b;
  enc.encode(img.data(), W * 4, nullptr, 1.0f, true, a);
  twin.encode(img.data(), W * 4, nullptr, 1.0f, true, b);
  const auto next = smooth_frame(W, H, 3);
  enc.analyze(next.data(), W * 4, nullptr);
  const size_t s_fine = enc.compressed_size(0.1f, false);
  const size_t s_coarse = enc.compressed_size(5.0f, false);
  const size_t s_same = enc.compressed_size(1.0f, false);
  EXPECT_GT(s_fine, s_coarse);
  const auto info = enc.emit(1.0f, false, a);
  EXPECT_FALSE(info.key);
  EXPECT_EQ(info.size, s_same);
  EXPECT_EQ(a.size(), s_same);
  twin.encode(next.data(), W * 4, nullptr, 1.0f, false, b);
  EXPECT_EQ(a, b);  // the probes left no trace
}

// The frame an exact size check built is what emit() then sends at the same
// alpha and key: byte for byte what a fresh build gives, with the request echo
// set after the check, and a reference that codes the next (delta) frame the
// same.  An analysis, an estimate, another key or alpha after the check build
// anew.
TEST(SizeProbe, KeptFrameIsTheFreshBuild) {
  const auto f0 = smooth_frame(W, H, 1), f1 = smooth_frame(W, H, 2), f2 = smooth_frame(W, H, 4);
  for (int variant = 0; variant < 5; ++variant) {
    Encoder enc(W, H), twin(W, H);
    std::vector<uint8_t> a, b;
    enc.encode(f0.data(), W * 4, nullptr, 0.8f, true, a);
    twin.encode(f0.data(), W * 4, nullptr, 0.8f, true, b);
    enc.analyze(f1.data(), W * 4, nullptr);
    twin.analyze(f1.data(), W * 4, nullptr);
    const size_t checked = enc.compressed_size(variant == 3 ? 0.6f : 0.8f, variant == 4);
    if (variant == 1) enc.analyze(f1.data(), W * 4, nullptr);  // the same pixels, analysed again
    if (variant == 2) (void)enc.estimated_size(0.8f, false, 4);
    enc.set_request_echo(77);
    twin.set_request_echo(77);
    const auto ia = enc.emit(0.8f, false, a);
    const auto ib = twin.emit(0.8f, false, b);
    EXPECT_EQ(a, b) << variant;
    EXPECT_EQ(ia.size, ib.size) << variant;
    if (variant == 0) EXPECT_EQ(ia.size, checked);
    enc.encode(f2.data(), W * 4, nullptr, 0.8f, false, a);  // residual blocks against the reference
    twin.encode(f2.data(), W * 4, nullptr, 0.8f, false, b);
    EXPECT_EQ(a, b) << variant;
  }
}

// Incremental analysis (the progressive frame): re-analysing only the blocks
// whose level and pixels changed gives exactly the coefficients, and so the
// bitstream, of a full analysis of the new frame.
TEST(Encoder, AnalyzeChangedEqualsAFullAnalysis) {
  const std::vector<uint8_t> before = balance::test::noise_frame(W, H, 5);
  std::vector<uint8_t> after = before;
  const size_t n = static_cast<size_t>(W / 8) * (H / 8);
  std::vector<uint8_t> levels(n), levels2(n), changed(n, 0);
  for (size_t b = 0; b < n; ++b) levels[b] = levels2[b] = static_cast<uint8_t>(b % 7);
  // Some blocks rise a level and get new pixels, as a refinement iteration does.
  for (size_t b = 3; b < n; b += 5) {
    levels2[b] = static_cast<uint8_t>(levels[b] + 1);
    changed[b] = 1;
    const int bx = static_cast<int>(b % (W / 8)), by = static_cast<int>(b / (W / 8));
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 32; ++x) after[((by * 8 + y) * W + bx * 8) * 4 + x] ^= 0x5a;
  }
  Encoder incremental(W, H), full(W, H);
  incremental.analyze(before.data(), W * 4, levels.data());
  incremental.analyze_changed(after.data(), W * 4, levels2.data(), changed.data());
  full.analyze(after.data(), W * 4, levels2.data());
  for (size_t b = 0; b < n; ++b) {
    ASSERT_EQ(incremental.block_level(b), full.block_level(b)) << b;
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(std::memcmp(incremental.frequencies(b, c), full.frequencies(b, c), 64 * sizeof(float)), 0) << b;
  }
  std::vector<uint8_t> a, f;
  incremental.emit(0.5f, true, a);
  full.emit(0.5f, true, f);
  EXPECT_EQ(a, f);
  EXPECT_THROW(incremental.analyze_changed(after.data(), W * 4, levels2.data(), nullptr), std::invalid_argument);

  // Luma first, chroma when the frame is sized or sent: the same coefficients
  // in the end, and no size or output before the chroma is there.
  Encoder lazy(W, H);
  lazy.analyze(before.data(), W * 4, levels.data());
  lazy.analyze_changed(after.data(), W * 4, levels2.data(), changed.data(), true);
  EXPECT_FALSE(lazy.analysis_complete());
  for (size_t b = 0; b < n; ++b)
    ASSERT_EQ(std::memcmp(lazy.frequencies(b, 0), full.frequencies(b, 0), 64 * sizeof(float)), 0) << b;
  std::vector<uint8_t> l;
  EXPECT_THROW(lazy.compressed_size(0.5f, true), std::logic_error);
  EXPECT_THROW(lazy.emit(0.5f, true, l), std::logic_error);
  lazy.complete_analysis(after.data(), W * 4);
  EXPECT_TRUE(lazy.analysis_complete());
  lazy.emit(0.5f, true, l);
  EXPECT_EQ(l, f);
}

// The size estimate from a sample of the slices (the controller's periodic
// probes): exact with step 1 or too few slices, close with a sample.
TEST(SizeProbe, SliceSampleEstimate) {
  const int w = 256, h = 240;  // 30 block rows
  const std::vector<uint8_t> img = balance::test::noise_frame(w, h, 9);
  Encoder enc(w, h);
  enc.set_slice_rows(1);
  enc.analyze(img.data(), w * 4, nullptr);
  for (float alpha : {0.05f, 0.5f, 4.0f}) {
    const size_t exact = enc.compressed_size(alpha, true);
    EXPECT_EQ(enc.estimated_size(alpha, true, 1), exact);
    EXPECT_EQ(enc.estimated_size(alpha, true, 16), exact);  // 30 slices < 2 x 16: exact
    const double est = static_cast<double>(enc.estimated_size(alpha, true, 4));
    EXPECT_NEAR(est / exact, 1.0, 0.05) << alpha;
  }
}

TEST(Encoder, RejectsBadSizesAndForcesFirstKey) {
  EXPECT_THROW(Encoder(0, 10), std::invalid_argument);
  EXPECT_THROW(Encoder(10, kMaxDimension + 1), std::invalid_argument);
  Encoder enc(8, 8);
  std::vector<uint8_t> img(8 * 8 * 4, 77), out;
  EXPECT_TRUE(enc.encode(img.data(), 32, nullptr, 1.0f, false, out).key);
  EXPECT_FALSE(enc.encode(img.data(), 32, nullptr, 1.0f, false, out).key);
  enc.reset();
  EXPECT_TRUE(enc.encode(img.data(), 32, nullptr, 1.0f, false, out).key);
  EXPECT_THROW(enc.analyze(nullptr, 32, nullptr), std::invalid_argument);
}

TEST(Frequencies, WeightedByTables) {
  std::vector<uint8_t> img(8 * 8 * 4, 0);
  for (size_t i = 0; i < img.size(); i += 4) img[i] = img[i + 1] = img[i + 2] = 228;  // Y - 128 = 100
  Encoder enc(8, 8);
  enc.analyze(img.data(), 32, nullptr);
  EXPECT_NEAR(enc.frequencies(0, 0)[0], 800.0f, 0.05f);
  float w[64];
  enc.weighted_frequencies(0, 0, w);
  EXPECT_NEAR(w[0], 800.0f / kLumaTable[0], 0.01f);
  enc.weighted_frequencies(0, 1, w);
  for (float x : w) EXPECT_NEAR(x, 0.0f, 1e-3f);  // grey: no chroma
  ImageView view{img.data(), 32, 8, 8};
  float w2[192];
  block_weighted_frequencies(view, 0, 0, 7, w2);
  EXPECT_NEAR(w2[0], 800.0f / kLumaTable[0], 0.01f);
}

TEST(LevelDeviation, Definition) {
  const auto img = smooth_frame(W, H);
  const ImageView view{img.data(), W * 4, W, H};
  // Flat block: every level sees the same DC, so sigma_l = 0 for l >= 1.
  std::vector<uint8_t> flat(64 * 4, 90);
  const ImageView fv{flat.data(), 32, 8, 8};
  for (int l = 1; l <= 5; ++l) EXPECT_NEAR(block_level_deviation(fv, 0, 0, l), 0.0, 1e-4) << l;
  // sigma_0 is the RMS of the level-0 weighted frequencies.
  float w[192];
  block_weighted_frequencies(fv, 0, 0, 0, w);
  double s = 0;
  for (float x : w) s += x * x;
  EXPECT_NEAR(block_level_deviation(fv, 0, 0, 0), std::sqrt(s / 192.0), 1e-6);
  // Detailed block: positive, and equal to the definition computed by hand.
  float hi[192], lo[192];
  block_weighted_frequencies(view, 4, 4, 3, hi);
  block_weighted_frequencies(view, 4, 4, 2, lo);
  double sum = 0;
  for (int k = 0; k < 192; ++k) sum += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  EXPECT_NEAR(block_level_deviation(view, 4, 4, 3), std::sqrt(sum / 192.0), 1e-6);
  EXPECT_GT(block_level_deviation(view, 4, 4, 3), 0.0);
  // Levels 6, 7 compare against the image at the level below.
  EXPECT_THROW(block_level_deviation(view, 0, 0, 6), std::invalid_argument);
  EXPECT_NEAR(block_level_deviation(view, 4, 4, 7, &view), 0.0, 1e-6);
  EXPECT_THROW(block_level_deviation(view, W / 8, 0, 3), std::invalid_argument);
}
