// SPDX-License-Identifier: LGPL-2.1-or-later
// The speed kernels: the AVX2 path against the baseline path (bit-identical
// coefficients, bitstreams and pixels; skipped where the CPU has no AVX2), the
// block coder against a plain reference coder written from the format in
// coefficient_coding.h, the DCT block kernels against the reference transforms,
// and the Exp-Golomb reader's limits.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "codec/bit_io.h"
#include "codec/block_levels.h"
#include "codec/coefficient_coding.h"
#include "codec/color.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/fast_dct.h"
#include "codec/quant_tables.h"
#include "codec/simd_dispatch.h"
#include "tests/unit/codec/test_images.h"

using namespace balance;

namespace {

int transposed(int natural) { return (natural % 8) * 8 + natural / 8; }

// Restores the default kernel choice when a test ends.
struct BaselineScope {
  BaselineScope() { simd_allow_avx2(false); }
  ~BaselineScope() { simd_allow_avx2(true); }
};

bool cpu_has_avx2() {
  simd_allow_avx2(true);
  return simd_avx2();
}

struct StreamOutput {
  std::vector<std::vector<uint8_t>> frames, pixels;
  std::vector<std::vector<float>> coefficients;
};

// A stream over mixed levels, key and delta frames, noise and smooth content.
StreamOutput run_stream(int w, int h) {
  StreamOutput out;
  Encoder enc(w, h);
  Decoder dec;
  std::mt19937 rng(static_cast<unsigned>(w * 31 + h));
  std::vector<uint8_t> levels(enc.block_count());
  for (int f = 0; f < 6; ++f) {
    const auto img = f == 2 ? test::noise_frame(w, h, 9) : test::smooth_frame(w, h, f == 4 ? 0 : 3 * f);
    for (auto &l : levels) l = f == 0 ? 7 : static_cast<uint8_t>(rng() % 8);
    if (f == 4) levels.assign(levels.size(), 6);  // same levels, same alpha as f = 5: residual blocks
    if (f == 5) levels.assign(levels.size(), 6);
    enc.analyze(img.data(), static_cast<size_t>(w) * 4, levels.data());
    std::vector<float> F;
    for (size_t b = 0; b < enc.block_count(); ++b)
      for (int c = 0; c < 3; ++c) F.insert(F.end(), enc.frequencies(b, c), enc.frequencies(b, c) + 64);
    out.coefficients.push_back(F);
    std::vector<uint8_t> bits;
    enc.emit(alpha_from_quality(f == 2 ? 97 : 60), f == 0 || f == 3, bits);
    std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4);
    dec.decode(bits.data(), bits.size(), px.data(), static_cast<size_t>(w) * 4);
    out.frames.push_back(bits);
    out.pixels.push_back(px);
  }
  return out;
}

}  // namespace

TEST(Avx2Path, StreamsAndPixelsEqualBaseline) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  for (auto [w, h] : {std::pair{64, 48}, {37, 21}, {8, 8}, {203, 17}}) {
    const StreamOutput avx2 = run_stream(w, h);
    StreamOutput base;
    {
      BaselineScope scope;
      ASSERT_FALSE(simd_avx2());
      base = run_stream(w, h);
    }
    for (size_t f = 0; f < avx2.frames.size(); ++f) {
      EXPECT_EQ(avx2.coefficients[f], base.coefficients[f]) << w << "x" << h << " frame " << f;
      EXPECT_EQ(avx2.frames[f], base.frames[f]) << w << "x" << h << " frame " << f;
      EXPECT_EQ(avx2.pixels[f], base.pixels[f]) << w << "x" << h << " frame " << f;
    }
  }
}

TEST(Avx2Path, KernelsEqualBaselineOnExtremes) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> pix(-128.0f, 127.0f);
  std::uniform_int_distribution<int> coef(-32767, 32767);
  const auto &mult = aan_scale();
  for (int trial = 0; trial < 50; ++trial) {
    float strip[8 * 24], fa[64], fb[64], da[8 * 24], db[8 * 24];
    for (float &x : strip) x = pix(rng);
    int16_t Q[64];
    for (int16_t &q : Q) q = static_cast<int16_t>(trial % 5 == 0 ? 0 : coef(rng) >> (trial % 12));
    if (trial % 7 == 0) Q[0] = 32767;
    forward_dct_8x8(strip + 8, 24, fa);
    inverse_dct_8x8(Q, mult.data(), da + 8, 24);
    {
      BaselineScope scope;
      forward_dct_8x8(strip + 8, 24, fb);
      inverse_dct_8x8(Q, mult.data(), db + 8, 24);
    }
    EXPECT_EQ(0, std::memcmp(fa, fb, sizeof fa)) << trial;
    for (int y = 0; y < 8; ++y) EXPECT_EQ(0, std::memcmp(da + y * 24 + 8, db + y * 24 + 8, 8 * sizeof(float))) << trial;
  }
  // Colour both ways on an odd width, with out-of-range YCbCr.
  const int w = 45, h = 5, pw = 48;
  std::vector<uint8_t> rgba(w * h * 4);
  for (auto &b : rgba) b = static_cast<uint8_t>(rng());
  std::vector<float> ya(pw * 24), yb(pw * 24);
  rgba_to_ycbcr_strip(rgba.data(), w * 4, w, h, 0, pw, ya.data(), ya.data() + pw * 8, ya.data() + pw * 16);
  std::vector<uint8_t> oa(w * h * 4), ob(w * h * 4);
  std::uniform_real_distribution<float> wide(-400.0f, 400.0f);
  std::vector<float> planes(pw * 24);
  for (float &f : planes) f = wide(rng);
  ycbcr_strip_to_rgba(planes.data(), planes.data() + pw * 8, planes.data() + pw * 16, pw, w, h, 0, oa.data(), w * 4);
  {
    BaselineScope scope;
    rgba_to_ycbcr_strip(rgba.data(), w * 4, w, h, 0, pw, yb.data(), yb.data() + pw * 8, yb.data() + pw * 16);
    ycbcr_strip_to_rgba(planes.data(), planes.data() + pw * 8, planes.data() + pw * 16, pw, w, h, 0, ob.data(), w * 4);
  }
  for (int r = 0; r < h; ++r)  // rows past the image are not written by the decoder side
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(0, std::memcmp(&ya[c * pw * 8 + r * pw], &yb[c * pw * 8 + r * pw], pw * sizeof(float))) << r;
  EXPECT_EQ(oa, ob);
}

// The column-range conversion (the encoder's incremental analysis) gives each
// value of the whole-strip conversion, for runs ending inside and past an odd
// width, luma alone or all three channels, on both paths; columns outside the
// run stay untouched.
TEST(Colour, ColumnRunsEqualTheWholeStrip) {
  std::mt19937 rng(11);
  const int w = 45, h = 13, pw = 48;
  std::vector<uint8_t> rgba(w * h * 4);
  for (auto &b : rgba) b = static_cast<uint8_t>(rng());
  for (int baseline = 0; baseline < 2; ++baseline) {
    std::unique_ptr<BaselineScope> scope(baseline ? new BaselineScope : nullptr);
    for (int row0 : {0, 8}) {
      std::vector<float> whole(pw * 24);
      rgba_to_ycbcr_strip(rgba.data(), w * 4, w, h, row0, pw, whole.data(), whole.data() + pw * 8,
                          whole.data() + pw * 16);
      for (int b0 = 0; b0 < pw / 8; ++b0)
        for (int b1 = b0 + 1; b1 <= pw / 8; ++b1)
          for (int luma_only = 0; luma_only < 2; ++luma_only) {
            std::vector<float> part(pw * 24, -999.0f);
            float *y = part.data(), *cb = luma_only ? nullptr : y + pw * 8, *cr = luma_only ? nullptr : y + pw * 16;
            rgba_to_ycbcr_columns(rgba.data(), w * 4, w, h, row0, pw, b0 * 8, b1 * 8, y, cb, cr);
            for (int c = 0; c < 3; ++c)
              for (int r = 0; r < 8; ++r)
                for (int x = 0; x < pw; ++x) {
                  const size_t at = static_cast<size_t>(c) * pw * 8 + r * pw + x;
                  const bool inside = x >= b0 * 8 && x < b1 * 8 && (c == 0 || !luma_only);
                  if (inside)
                    ASSERT_EQ(0, std::memcmp(&part[at], &whole[at], sizeof(float)))
                        << baseline << " " << row0 << " " << b0 << ".." << b1 << " c" << c << " r" << r << " x" << x;
                  else
                    ASSERT_EQ(part[at], -999.0f) << "wrote outside the run at c" << c << " x" << x;
                }
          }
    }
  }
}

namespace {
// The format of coefficient_coding.h, written the plain way.
void reference_code(BitWriter &w, const int32_t *v, int n) {
  w.put_se(v[0]);
  int m = 0;
  for (int k = 1; k < n; ++k) m += v[k] != 0;
  w.put_ue(static_cast<uint32_t>(m));
  int last = 0;
  for (int k = 1; k < n; ++k) {
    if (v[k] == 0) continue;
    w.put_ue(static_cast<uint32_t>(k - last - 1));
    last = k;
    w.put_ue(static_cast<uint32_t>(std::abs(v[k])) - 1u);
    w.put(v[k] < 0 ? 1u : 0u, 1);
  }
}
}  // namespace

// Blocks of every level, intra and residual, sparse and dense, with the largest
// runs and magnitudes: the kernel's bytes equal the reference coder's, and
// decode_block gives the values back (in transposed order).
TEST(BlockCoding, MatchesReferenceCoderAndRoundTrips) {
  std::mt19937 rng(8);
  std::vector<float> inv(64, 1.0f);
  for (int trial = 0; trial < 400; ++trial) {
    const int level = trial % kNumLevels, n = level_sample_count(level);
    const uint8_t *freq = level_frequencies(level);
    const bool residual = trial % 3 == 1;
    const int density = trial % 4;  // 0: DC only ... 3: dense
    const int range = trial % 5 == 4 ? 32767 : 40;
    float F[64] = {};
    int16_t R[64] = {};
    for (int k = 0; k < n; ++k) {
      const int i = freq[k];
      if (k == 0 || static_cast<int>(rng() % 4) < density)
        F[i] = static_cast<float>(static_cast<int>(rng() % (2 * range + 1)) - range);
      if (residual) R[i] = static_cast<int16_t>(static_cast<int>(rng() % (2 * range + 1)) - range);
    }
    if (trial == 7) F[freq[n - 1]] = 5.0f;  // a run to the last value
    int32_t pred_kernel = 17, pred_ref = 17;
    int32_t v[64];
    for (int k = 0; k < n; ++k) v[k] = static_cast<int32_t>(F[freq[k]]) - (residual ? R[freq[k]] : 0);
    if (!residual) {
      v[0] -= pred_ref;
      pred_ref = static_cast<int32_t>(F[0]);
    }
    std::vector<uint8_t> a, b;
    int16_t q[64];
    {
      BitWriter w(a);
      encode_block(w, F, inv.data(), level, residual ? R : nullptr, q, pred_kernel);
      w.flush();
    }
    {
      BitWriter w(b);
      reference_code(w, v, n);
      w.flush();
    }
    ASSERT_EQ(a, b) << "trial " << trial << " level " << level;
    EXPECT_EQ(pred_kernel, pred_ref);
    for (int k = 0; k < 64; ++k) EXPECT_EQ(q[k], static_cast<int16_t>(F[k])) << k;

    int16_t Q[64];
    for (int k = 0; k < 64; ++k) Q[k] = R[transposed(k)];  // the decoder keeps the reference transposed
    if (!residual) std::fill(Q, Q + 64, int16_t{99});      // intra overwrites everything
    int32_t pred_dec = 17;
    BitReader r(a.data(), a.size());
    ASSERT_TRUE(decode_block(r, level, residual, Q, pred_dec)) << trial;
    for (int k = 0; k < 64; ++k) EXPECT_EQ(Q[transposed(k)], static_cast<int16_t>(F[k])) << trial << " " << k;
    if (!residual) {
      EXPECT_EQ(pred_dec, pred_ref);
    }
  }
}

TEST(BlockCoding, RejectsValuesOutOfRange) {
  // A residual of +2 on a reference of 32766 leaves the int16 range.
  float F[64] = {};
  int16_t R[64] = {}, Q[64] = {};
  std::vector<float> inv(64, 1.0f);
  F[1] = 32767.0f;
  R[1] = 32765;
  std::vector<uint8_t> bits;
  int32_t pred = 0;
  {
    BitWriter w(bits);
    encode_block(w, F, inv.data(), 7, R, nullptr, pred);  // codes +2 at natural index 1
    w.flush();
  }
  Q[transposed(1)] = 32766;
  BitReader r(bits.data(), bits.size());
  EXPECT_FALSE(decode_block(r, 7, true, Q, pred));
}

TEST(BitReader, LongestCodesAndTooLongCodes) {
  std::vector<uint8_t> bits;
  {
    BitWriter w(bits);
    w.put_ue((1u << 24) - 2u);  // 24 leading zeros: the longest accepted
    w.put_ue(0);
    w.put(0, 25);  // 25 zeros and a one: rejected
    w.put(1, 1);
    w.flush();
  }
  BitReader r(bits.data(), bits.size());
  EXPECT_EQ(r.get_ue(), (1u << 24) - 2u);
  EXPECT_EQ(r.get_ue(), 0u);
  EXPECT_FALSE(r.failed());
  r.get_ue();
  EXPECT_TRUE(r.failed());
}

// The decoder's block kernel (transposed input) against the reference IDCT, and
// the flat-block shortcut against the transform.
TEST(FastDct, InverseKernelMatchesReference) {
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> d(-60, 60);
  float mult[64];  // transposed: step 1, s_u s_v / 8
  for (int k = 0; k < 64; ++k) mult[transposed(k)] = aan_scale()[k] / 8.0f;
  for (int trial = 0; trial < 20; ++trial) {
    int16_t Q[64] = {};
    float ref[64];
    for (int k = 0; k < 64; ++k) {
      const int value = trial == 0 ? (k == 0 ? 400 : 0) : d(rng);
      Q[transposed(k)] = static_cast<int16_t>(value);
      ref[k] = static_cast<float>(value) * aan_scale()[k] / 8.0f;
    }
    inverse_aan(ref);
    float out[64];
    inverse_dct_8x8(Q, mult, out, 8);
    for (int k = 0; k < 64; ++k) EXPECT_NEAR(out[k], ref[k], 1e-3) << trial << " " << k;
  }
}

TEST(FastDct, ForwardKernelMatchesReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-128.0f, 127.0f);
  float strip[8 * 16], blk[64], F[64];
  for (float &x : strip) x = d(rng);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) blk[y * 8 + x] = strip[y * 16 + 4 + x];
  forward_aan(blk);
  forward_dct_8x8(strip + 4, 16, F);
  for (int k = 0; k < 64; ++k) EXPECT_EQ(F[k], blk[k] * (1.0f / (8.0f * aan_scale()[k]))) << k;
}
