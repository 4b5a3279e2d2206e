// SPDX-License-Identifier: LGPL-2.1-or-later
// Lossless frames: the decoded image reaches the encoder's target byte for
// byte, the exact flag only on an exact image, corrupt residuals rejected.
#include <gtest/gtest.h>

#include <vector>

#include "codec/codec_error.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/lossless_residual.h"
#include "test_images.h"

using namespace balance;
using balance::test::noise_frame;
using balance::test::smooth_frame;

namespace {

struct Chain {
  Encoder enc;
  Decoder dec;
  std::vector<uint8_t> bits, shown;
  int w, h;
  Chain(int w_, int h_) : enc(w_, h_), shown(static_cast<size_t>(w_) * h_ * 4), w(w_), h(h_) {}
  FrameHeader lossy(const std::vector<uint8_t> &img, float alpha) {
    enc.encode(img.data(), w * 4, nullptr, alpha, false, bits);
    return dec.decode(bits.data(), bits.size(), shown.data(), w * 4);
  }
  EncodedFrameInfo lossless(const std::vector<uint8_t> &img, size_t budget) {
    const EncodedFrameInfo info = enc.emit_lossless(img.data(), w * 4, budget, bits);
    dec.decode(bits.data(), bits.size(), shown.data(), w * 4);
    return info;
  }
};

}  // namespace

TEST(Lossless, PredictorsRoundTrip) {
  const std::vector<uint8_t> a = noise_frame(13, 5, 3), b = smooth_frame(13, 5);
  std::vector<uint8_t> planes(a.size()), e(a.size()), back(a.size()), out(a.size());
  lossless_residual(a.data(), 13 * 4, b.data(), 13 * 4, 13, 5, planes.data());
  for (uint8_t m = 1; m < kLosslessModeCount; ++m) {
    lossless_predict(static_cast<LosslessMode>(m), planes.data(), 13, 5, e.data());
    lossless_unpredict(static_cast<LosslessMode>(m), e.data(), 13, 5, back.data());
    EXPECT_EQ(back, planes) << int(m);
  }
  lossless_apply(planes.data(), b.data(), 13 * 4, 13, 5, out.data(), 13 * 4);
  EXPECT_EQ(out, a);
}

TEST(Lossless, ReachesTheTargetInOneFrame) {
  Chain c(64, 40);
  const std::vector<uint8_t> img = noise_frame(64, 40, 7);
  c.lossy(img, 2.0f);
  EXPECT_NE(c.shown, img);
  EXPECT_FALSE(c.dec.exact());
  const EncodedFrameInfo info = c.lossless(img, 1 << 20);
  EXPECT_TRUE(info.exact);
  EXPECT_EQ(info.rows_pending, 0u);
  EXPECT_TRUE(c.dec.exact());
  EXPECT_EQ(c.shown, img);
  // Then a repeat: a header and one kept slice, still exact.
  const EncodedFrameInfo again = c.lossless(img, 1 << 20);
  EXPECT_TRUE(again.exact);
  EXPECT_EQ(again.rows_coded, 0u);
  EXPECT_LE(again.size, kFixedHeaderSize + kSliceEntrySize + 4);
  EXPECT_TRUE(c.dec.exact());
  EXPECT_EQ(c.shown, img);
}

TEST(Lossless, SmallBudgetTakesSeveralFramesAndIsExactOnlyAtTheEnd) {
  Chain c(48, 64);  // 8 block rows
  const std::vector<uint8_t> img = noise_frame(48, 64, 11);
  c.lossy(img, 1.0f);
  int frames = 0;
  EncodedFrameInfo info;
  do {
    info = c.lossless(img, 1);  // one row per frame
    ++frames;
    EXPECT_EQ(info.exact, c.dec.exact());
    EXPECT_EQ(c.dec.exact(), c.shown == img);
  } while (!info.exact && frames < 20);
  EXPECT_EQ(frames, 8);
  EXPECT_EQ(c.shown, img);
}

TEST(Lossless, AllZeroResidualIsExactAtOnce) {
  Chain c(16, 16);
  std::vector<uint8_t> img = smooth_frame(16, 16);
  c.lossy(img, 1.0f);
  const std::vector<uint8_t> decoded = c.shown;  // a target equal to the decoder's image
  const EncodedFrameInfo info = c.lossless(decoded, 1 << 20);
  EXPECT_TRUE(info.exact);
  EXPECT_EQ(info.rows_coded, 0u);
  EXPECT_TRUE(c.dec.exact());
}

TEST(Lossless, OneByOneAndOneBlockFrames) {
  for (int s : {1, 3, 8}) {
    Chain c(s, s);
    const std::vector<uint8_t> img = noise_frame(s, s, 5 + s);
    c.lossy(img, 4.0f);
    EXPECT_TRUE(c.lossless(img, 1).exact);
    EXPECT_EQ(c.shown, img) << s;
    EXPECT_TRUE(c.dec.exact());
  }
}

TEST(Lossless, LossyFrameDropsTheCorrection) {
  Chain c(32, 32);
  const std::vector<uint8_t> img = noise_frame(32, 32, 2);
  c.lossy(img, 2.0f);
  c.lossless(img, 1 << 20);
  ASSERT_TRUE(c.dec.exact());
  c.lossy(img, 2.0f);  // a new coefficient frame: the correction goes
  EXPECT_FALSE(c.dec.exact());
  EXPECT_NE(c.shown, img);
  EXPECT_TRUE(c.lossless(img, 1 << 20).exact);
  EXPECT_EQ(c.shown, img);
}

TEST(Lossless, MissingSliceIsNeverExact) {
  Chain c(32, 32);
  const std::vector<uint8_t> img = noise_frame(32, 32, 4);
  c.lossy(img, 2.0f);
  c.enc.emit_lossless(img.data(), 32 * 4, 1 << 20, c.bits);
  // Mark the first slice missing, as a depayloader would.
  FrameHeader h = parse_header(c.bits.data(), c.bits.size());
  ASSERT_TRUE(h.exact);
  const uint32_t dropped = h.slices[0].packed_size;
  h.slices[0].packed_size = h.slices[0].raw_size = 0;
  std::vector<uint8_t> lost(h.header_size());
  write_header(h, lost.data());
  lost.insert(lost.end(), c.bits.begin() + h.header_size() + dropped, c.bits.end());
  c.dec.decode(lost.data(), lost.size(), c.shown.data(), 32 * 4);
  EXPECT_FALSE(c.dec.exact());
  EXPECT_GT(c.dec.invalid_blocks(), 0u);
  EXPECT_NE(c.shown, img);
}

TEST(Lossless, CorruptOrTruncatedResidualIsRejected) {
  Chain c(40, 24);
  const std::vector<uint8_t> img = noise_frame(40, 24, 9);
  c.lossy(img, 2.0f);
  c.enc.emit_lossless(img.data(), 40 * 4, 1 << 20, c.bits);
  const std::vector<uint8_t> good = c.bits;
  const FrameHeader h = parse_header(good.data(), good.size());
  // Truncated.
  for (size_t cut : {good.size() - 1, h.header_size() + 1, size_t{20}}) {
    Decoder d;
    std::vector<uint8_t> out(img.size());
    Chain fresh(40, 24);
    fresh.lossy(img, 2.0f);
    std::vector<uint8_t> bad(good.begin(), good.begin() + static_cast<long>(cut));
    EXPECT_THROW(fresh.dec.decode(bad.data(), bad.size(), out.data(), 40 * 4), BitstreamError) << cut;
    EXPECT_FALSE(fresh.dec.exact());
  }
  // A bad mode byte, a flipped payload byte, a key frame marked lossless.
  int rejected = 0;
  for (size_t at = h.header_size(); at < good.size(); at += 7) {
    Chain fresh(40, 24);
    fresh.lossy(img, 2.0f);
    std::vector<uint8_t> bad = good;
    bad[at] ^= 0x5a;
    try {
      fresh.dec.decode(bad.data(), bad.size(), fresh.shown.data(), 40 * 4);
      EXPECT_FALSE(fresh.dec.exact() && fresh.shown != img);  // never a false exact
    } catch (const BitstreamError &) {
      ++rejected;
      EXPECT_FALSE(fresh.dec.exact());
    }
  }
  EXPECT_GT(rejected, 0);
  std::vector<uint8_t> key = good;
  key[16] |= kFlagKey;
  EXPECT_THROW(parse_header(key.data(), key.size()), BitstreamError);
  std::vector<uint8_t> hash_only = good;
  hash_only[16] &= static_cast<uint8_t>(~kFlagExact);
  EXPECT_THROW(parse_header(hash_only.data(), hash_only.size()), BitstreamError);
}

TEST(Lossless, WrongHashIsNotExact) {
  Chain c(24, 24);
  const std::vector<uint8_t> img = noise_frame(24, 24, 6);
  c.lossy(img, 2.0f);
  c.enc.emit_lossless(img.data(), 24 * 4, 1 << 20, c.bits);
  c.bits[28] ^= 1;
  c.dec.decode(c.bits.data(), c.bits.size(), c.shown.data(), 24 * 4);
  EXPECT_EQ(c.shown, img);
  EXPECT_FALSE(c.dec.exact());
}

TEST(Lossless, VersionThreeFramesStillDecode) {
  Encoder enc(16, 16);
  std::vector<uint8_t> bits, out(16 * 16 * 4);
  const std::vector<uint8_t> img = smooth_frame(16, 16);
  enc.encode(img.data(), 64, nullptr, 1.0f, true, bits);
  bits[4] = 3;  // the same layout without the lossless flags
  Decoder dec;
  EXPECT_NO_THROW(dec.decode(bits.data(), bits.size(), out.data(), 64));
  bits[16] |= kFlagLossless;  // not a version-3 flag
  EXPECT_THROW(parse_header(bits.data(), bits.size()), BitstreamError);
  bits[4] = 2;
  EXPECT_THROW(parse_header(bits.data(), bits.size()), BitstreamError);
}
