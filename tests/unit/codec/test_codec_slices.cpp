// SPDX-License-Identifier: LGPL-2.1-or-later
// Slices (bitstream version 3): the encoder's slicing, and partial decoding of
// frames whose slices are marked missing (as rtpbalancedepay writes them):
// the other slices decode exactly as in the complete frame, the missing one
// keeps the previous pixels, residuals on lost blocks stay invalid until an
// intra block (key frame, alpha or level change) restores them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "codec/codec_error.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "tests/unit/codec/test_images.h"

using namespace balance;
using balance::test::smooth_frame;

namespace {
constexpr int W = 96, H = 72;     // 12 x 9 blocks
constexpr int kRowsPerSlice = 3;  // 3 slices

// The frame with slice `index` marked missing: table entry zeroed, bytes cut.
std::vector<uint8_t> drop_slice(const std::vector<uint8_t> &frame, size_t index) {
  FrameHeader h = parse_header(frame.data(), frame.size());
  size_t at = h.header_size();
  for (size_t i = 0; i < index; ++i) at += h.slices[i].packed_size;
  std::vector<uint8_t> out(frame.begin(), frame.begin() + static_cast<long>(h.header_size()));
  out.insert(out.end(), frame.begin() + static_cast<long>(h.header_size()), frame.begin() + static_cast<long>(at));
  out.insert(out.end(), frame.begin() + static_cast<long>(at + h.slices[index].packed_size), frame.end());
  h.slices[index].raw_size = 0;
  h.slices[index].packed_size = 0;
  write_header(h, out.data());
  return out;
}

// Pixel rows [y0, y1) of two RGBA frames equal?
bool rows_equal(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b, int y0, int y1) {
  const size_t row = static_cast<size_t>(W) * 4;
  return std::memcmp(a.data() + y0 * row, b.data() + y0 * row, (y1 - y0) * row) == 0;
}

struct Chain {
  Encoder enc{W, H};
  std::vector<std::vector<uint8_t>> frames;
  explicit Chain(int rows = kRowsPerSlice) { enc.set_slice_rows(rows); }
  const std::vector<uint8_t> &add(int phase, float alpha, bool key, const uint8_t *levels = nullptr) {
    const auto img = smooth_frame(W, H, phase);
    frames.emplace_back();
    enc.encode(img.data(), W * 4, levels, alpha, key, frames.back());
    return frames.back();
  }
};

std::vector<uint8_t> decode(Decoder &dec, const std::vector<uint8_t> &frame) {
  std::vector<uint8_t> out(static_cast<size_t>(W) * H * 4, 0);
  dec.decode(frame.data(), frame.size(), out.data(), W * 4);
  return out;
}
}  // namespace

TEST(Slices, TableTilesTheRows) {
  Chain c;
  const auto &f = c.add(0, 0.5f, true);
  const FrameHeader h = parse_header(f.data(), f.size());
  ASSERT_EQ(h.slices.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(h.slices[i].first_row, i * kRowsPerSlice);
    EXPECT_EQ(h.slices[i].rows, kRowsPerSlice);
    EXPECT_GE(h.slices[i].raw_size, static_cast<uint32_t>(kRowsPerSlice * 12));
  }
  Chain odd(4);  // 4 + 4 + 1 rows
  const auto &g = odd.add(0, 0.5f, true);
  const FrameHeader hg = parse_header(g.data(), g.size());
  ASSERT_EQ(hg.slices.size(), 3u);
  EXPECT_EQ(hg.slices[2].first_row, 8);
  EXPECT_EQ(hg.slices[2].rows, 1);
}

TEST(Slices, AutomaticRowsFollowTheByteTarget) {
  const int w = 320, h = 240;  // 30 block rows
  Encoder enc(w, h);
  const auto img = smooth_frame(w, h);
  std::vector<uint8_t> bits;
  for (int i = 0; i < 3; ++i) enc.encode(img.data(), w * 4, nullptr, 0.1f, true, bits);  // estimates settle
  const FrameHeader hk = parse_header(bits.data(), bits.size());
  size_t largest = 0;
  for (const SliceEntry &s : hk.slices) largest = std::max<size_t>(largest, s.packed_size);
  std::printf("key frame %zu B in %zu slices, largest %zu B\n", bits.size(), hk.slices.size(), largest);
  EXPECT_GT(hk.slices.size(), 2u);
  EXPECT_LT(largest, 2 * Encoder::kDefaultSliceBytes);
  // A still delta frame is tiny: one slice.
  enc.encode(img.data(), w * 4, nullptr, 0.1f, false, bits);
  enc.encode(img.data(), w * 4, nullptr, 0.1f, false, bits);
  EXPECT_EQ(parse_header(bits.data(), bits.size()).slices.size(), 1u);
  // No target: one slice per frame.
  enc.set_slice_bytes(0);
  enc.encode(img.data(), w * 4, nullptr, 0.1f, true, bits);
  EXPECT_EQ(parse_header(bits.data(), bits.size()).slices.size(), 1u);
}

TEST(Slices, SizeProbeMatchesEmitWithSlices) {
  const int w = 320, h = 240;
  Encoder enc(w, h);
  std::vector<uint8_t> bits;
  for (int i = 0; i < 4; ++i) {
    const auto img = smooth_frame(w, h, 3 * i);
    enc.analyze(img.data(), w * 4, nullptr);
    const size_t probe = enc.compressed_size(0.2f, i == 0);
    EXPECT_EQ(enc.emit(0.2f, i == 0, bits).size, probe);
    EXPECT_EQ(bits.size(), probe);
  }
}

// The brief's case: one slice of a delta frame lost.
TEST(Slices, DroppedSliceKeepsPreviousPixelsOthersExact) {
  Chain c;
  c.add(0, 0.3f, true);
  for (int i = 1; i <= 3; ++i) c.add(2 * i, 0.3f, false);
  Decoder full, part;
  std::vector<std::vector<uint8_t>> ref;
  for (const auto &f : c.frames) ref.push_back(decode(full, f));
  const int y0 = kRowsPerSlice * 8, y1 = 2 * kRowsPerSlice * 8;  // slice 1's pixel rows

  const auto shown0 = decode(part, c.frames[0]);
  EXPECT_EQ(shown0, ref[0]);
  const auto shown1 = decode(part, drop_slice(c.frames[1], 1));
  EXPECT_TRUE(rows_equal(shown1, ref[1], 0, y0));
  EXPECT_TRUE(rows_equal(shown1, ref[1], y1, H));
  EXPECT_TRUE(rows_equal(shown1, ref[0], y0, y1));   // the previous frame there
  EXPECT_FALSE(rows_equal(ref[1], ref[0], y0, y1));  // (which differs from this one)
  EXPECT_EQ(part.invalid_blocks(), static_cast<size_t>(kRowsPerSlice * 12));
  for (size_t b = 0; b < part.levels().size(); ++b) EXPECT_EQ(part.block_valid(b), b / 12 < 3 || b / 12 >= 6) << b;

  // The next delta frame arrives whole: its residuals on slice 1 refer to what
  // was lost and are not applied; the rest is exact.
  const auto shown2 = decode(part, c.frames[2]);
  EXPECT_TRUE(rows_equal(shown2, ref[2], 0, y0));
  EXPECT_TRUE(rows_equal(shown2, ref[2], y1, H));
  EXPECT_TRUE(rows_equal(shown2, ref[0], y0, y1));
  EXPECT_EQ(part.invalid_blocks(), static_cast<size_t>(kRowsPerSlice * 12));
  EXPECT_TRUE(part.has_reference());

  // A key frame restores everything.
  c.add(20, 0.3f, true);
  ref.push_back(decode(full, c.frames.back()));
  EXPECT_EQ(decode(part, c.frames.back()), ref.back());
  EXPECT_EQ(part.invalid_blocks(), 0u);
}

TEST(Slices, IntraBlocksRestoreValidity) {
  Chain c;
  std::vector<uint8_t> levels(12 * 9, 7);
  c.add(0, 0.3f, true, levels.data());
  c.add(1, 0.3f, false, levels.data());
  // Frame 2: the blocks of slice 1's first row change level (intra), the rest residual.
  for (int b = 36; b < 48; ++b) levels[b] = 5;
  c.add(2, 0.3f, false, levels.data());
  // Frame 3: a new alpha, every block intra.
  c.add(3, 0.5f, false, levels.data());
  Decoder full, part;
  std::vector<std::vector<uint8_t>> ref;
  for (const auto &f : c.frames) ref.push_back(decode(full, f));
  decode(part, c.frames[0]);
  decode(part, drop_slice(c.frames[1], 1));
  EXPECT_EQ(part.invalid_blocks(), 36u);
  const auto shown2 = decode(part, c.frames[2]);
  EXPECT_EQ(part.invalid_blocks(), 24u);  // the intra row is back
  EXPECT_TRUE(rows_equal(shown2, ref[2], 0, 32));
  for (int b = 36; b < 48; ++b) EXPECT_TRUE(part.block_valid(b));
  EXPECT_EQ(decode(part, c.frames[3]), ref[3]);
  EXPECT_EQ(part.invalid_blocks(), 0u);
}

TEST(Slices, KeyFrameWithMissingSliceAndLoneSlice) {
  Chain c;
  c.add(0, 0.3f, true);
  Decoder full;
  const auto ref = decode(full, c.frames[0]);
  // A fresh decoder that gets only the last slice of the key frame: the DC
  // prediction restarts at the slice, so it decodes exactly; the rest is grey
  // (never decoded) and invalid.
  Decoder lone;
  const auto shown = decode(lone, drop_slice(drop_slice(c.frames[0], 0), 1));
  EXPECT_TRUE(rows_equal(shown, ref, 2 * kRowsPerSlice * 8, H));
  EXPECT_EQ(lone.invalid_blocks(), static_cast<size_t>(2 * kRowsPerSlice * 12));
  const uint8_t *p = shown.data();
  EXPECT_NEAR(p[0], 128, 1);  // Y = Cb = Cr = 0 after the level shift: mid grey
  // Every slice missing is a valid frame too: it keeps the old picture.
  Decoder again;
  decode(again, c.frames[0]);
  c.add(5, 0.3f, false);
  const auto none = decode(again, drop_slice(drop_slice(drop_slice(c.frames[1], 0), 1), 2));
  EXPECT_EQ(none, ref);
  EXPECT_EQ(again.invalid_blocks(), 12u * 9u);
}

TEST(Slices, ResidualFlagInKeyFrameIsCorrupt) {
  // A block map byte with the residual flag, in a key frame: rejected.  Built
  // by hand: one slice of one 8x8 block, raw = map byte + coefficient bits.
  Encoder enc(8, 8);
  const auto img = smooth_frame(8, 8);
  std::vector<uint8_t> key, delta;
  enc.encode(img.data(), 32, nullptr, 0.5f, true, key);
  enc.encode(img.data(), 32, nullptr, 0.5f, false, delta);
  Decoder dec;
  std::vector<uint8_t> out(8 * 8 * 4);
  dec.decode(key.data(), key.size(), out.data(), 32);
  dec.decode(delta.data(), delta.size(), out.data(), 32);
  // The delta frame's slice has the residual flag; marking the frame key makes it corrupt.
  auto bad = delta;
  bad[16] = kFlagKey;
  Decoder dec2;
  EXPECT_THROW(dec2.decode(bad.data(), bad.size(), out.data(), 32), BitstreamError);
}

TEST(Slices, OverheadAgainstOneSlice) {
  // What slicing costs in bytes: the same frames with one slice and with 1, 3
  // block rows per slice (table entries, LZ4 restarts, DC prediction restarts).
  const int w = 320, h = 240;
  size_t one = 0, per_row = 0, per_3 = 0;
  for (int rows : {0, 1, 3}) {
    Encoder enc(w, h);
    if (rows == 0)
      enc.set_slice_bytes(0);
    else
      enc.set_slice_rows(rows);
    std::vector<uint8_t> bits;
    size_t total = 0;
    for (int i = 0; i < 4; ++i) {
      const auto img = smooth_frame(w, h, 2 * i);
      total += enc.encode(img.data(), w * 4, nullptr, 0.3f, i == 0, bits).size;
    }
    (rows == 0 ? one : rows == 1 ? per_row : per_3) = total;
  }
  std::printf("4 frames 320x240: one slice %zu B, 3 rows/slice %zu B (+%.1f %%), 1 row/slice %zu B (+%.1f %%)\n", one,
              per_3, 100.0 * (static_cast<double>(per_3) / one - 1), per_row,
              100.0 * (static_cast<double>(per_row) / one - 1));
  EXPECT_LT(per_3, one + one / 10);
  EXPECT_GT(per_row, one);
}

// Delta-frame decoding against an independent reference: every frame of the
// chain encoded again on its own as a key frame (fresh encoder, fresh decoder,
// the same content, levels, alpha and slicing).  Residual coding is lossless on
// the quantized values, so a complete chain decodes to exactly the key-only
// pictures.  With slice 1 of frame 2 dropped, each block shows the key-only
// picture of the last frame that reached it validly, by the rule of decoder.h:
// a missing slice keeps its blocks' pixels and makes them invalid, a residual
// on an invalid block is not applied, an intra block (key frame, level or alpha
// change) makes it valid.  Frames 3 and 4 carry residuals onto the lost blocks
// (and intra blocks among them), frame 5 changes alpha (all intra), frame 6 is
// a residual frame again, frame 7 a key frame.
TEST(Slices, DeltaChainMatchesKeyOnlyEncodeWithDroppedSlice) {
  constexpr int kFrames = 8, kBlocks = 12 * 9;
  const float alphas[kFrames] = {0.3f, 0.3f, 0.3f, 0.3f, 0.3f, 0.45f, 0.45f, 0.45f};
  std::vector<std::vector<uint8_t>> levels(kFrames, std::vector<uint8_t>(kBlocks));
  for (int i = 0; i < kFrames; ++i)
    for (int b = 0; b < kBlocks; ++b)
      levels[i][b] = static_cast<uint8_t>((b * 5 + (b % 9 < i ? b % 9 : 0)) % 8);  // a few change each frame
  std::vector<std::vector<uint8_t>> images, key_only;
  for (int i = 0; i < kFrames; ++i) {
    images.push_back(smooth_frame(W, H, 3 * i));
    Encoder enc(W, H);
    enc.set_slice_rows(kRowsPerSlice);
    Decoder dec;
    std::vector<uint8_t> bits;
    enc.encode(images[i].data(), W * 4, levels[i].data(), alphas[i], true, bits);
    key_only.push_back(decode(dec, bits));
  }
  Chain c;
  for (int i = 0; i < kFrames; ++i) {
    const auto img = images[i];
    c.frames.emplace_back();
    c.enc.encode(img.data(), W * 4, levels[i].data(), alphas[i], i == 0 || i == 7, c.frames.back());
  }
  // Deltas really are deltas: frames 1..4 and 6 hold residual blocks.
  for (int i : {1, 2, 3, 4, 6}) EXPECT_FALSE(parse_header(c.frames[i].data(), c.frames[i].size()).key) << i;

  auto block_equals = [](const std::vector<uint8_t> &a, const std::vector<uint8_t> &b, int block) {
    const int x0 = (block % 12) * 8, y0 = (block / 12) * 8;
    for (int y = y0; y < y0 + 8; ++y)
      if (std::memcmp(&a[(static_cast<size_t>(y) * W + x0) * 4], &b[(static_cast<size_t>(y) * W + x0) * 4], 32))
        return false;
    return true;
  };

  // The complete chain: exactly the key-only pictures.
  Decoder whole;
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(decode(whole, c.frames[i]), key_only[i]) << "frame " << i;
    EXPECT_EQ(whole.invalid_blocks(), 0u);
  }

  // Slice 1 (block rows 3..5) of frame 2 dropped.
  Decoder part;
  std::vector<int> shown_from(kBlocks, -1);
  std::vector<bool> valid(kBlocks, false);
  size_t stale_residual_blocks = 0;
  for (int i = 0; i < kFrames; ++i) {
    const bool drop = i == 2;
    const auto shown = decode(part, drop ? drop_slice(c.frames[i], 1) : c.frames[i]);
    size_t invalid = 0;
    for (int b = 0; b < kBlocks; ++b) {
      const bool key = i == 0 || i == 7;
      const bool intra = key || levels[i][b] != levels[i - 1][b] || alphas[i] != alphas[i - 1];
      if (drop && b / 12 >= 3 && b / 12 < 6) {
        valid[b] = false;
      } else if (intra) {
        valid[b] = true;
        shown_from[b] = i;
      } else if (valid[b]) {
        shown_from[b] = i;
      } else {
        ++stale_residual_blocks;  // a residual onto a lost block: not applied
      }
      invalid += !valid[b];
      ASSERT_TRUE(block_equals(shown, key_only[shown_from[b]], b))
          << "frame " << i << " block " << b << " should show frame " << shown_from[b];
      EXPECT_EQ(part.block_valid(b), valid[b]) << "frame " << i << " block " << b;
    }
    EXPECT_EQ(part.invalid_blocks(), invalid) << "frame " << i;
    if (i == 3) EXPECT_GT(invalid, 20u);  // most of the lost slice still stale
    if (i >= 5) EXPECT_EQ(invalid, 0u);   // the alpha change made every block intra
  }
  EXPECT_GT(stale_residual_blocks, 40u);  // the case is exercised
  // The lost blocks do differ between the frames they show and the frames sent.
  EXPECT_NE(key_only[1], key_only[3]);
}
