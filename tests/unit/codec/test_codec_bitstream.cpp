// SPDX-License-Identifier: LGPL-2.1-or-later
// Malformed and out-of-order input: every failure is a clear exception, the
// decoder never crashes, and it recovers at the next key frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include <lz4.h>

#include "codec/codec_error.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "tests/unit/codec/test_images.h"

using namespace balance;

namespace {
constexpr int W = 40, H = 24;

struct Stream {
  std::vector<std::vector<uint8_t>> frames;  // frame 0 key, then deltas
};

Stream make_stream(int n, float alpha = 0.5f, int slice_rows = 0) {
  Encoder enc(W, H);
  enc.set_slice_rows(slice_rows);
  Stream s;
  for (int i = 0; i < n; ++i) {
    const auto img = test::smooth_frame(W, H, i);
    std::vector<uint8_t> bits;
    enc.encode(img.data(), W * 4, nullptr, alpha, i == 0, bits);
    s.frames.push_back(bits);
  }
  return s;
}

void put16(std::vector<uint8_t> &f, size_t off, uint16_t v) {
  f[off] = static_cast<uint8_t>(v);
  f[off + 1] = static_cast<uint8_t>(v >> 8);
}
void put32(std::vector<uint8_t> &f, size_t off, uint32_t v) {
  for (int i = 0; i < 4; ++i) f[off + i] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t get32(const std::vector<uint8_t> &f, size_t off) {
  return static_cast<uint32_t>(f[off]) | (static_cast<uint32_t>(f[off + 1]) << 8) |
         (static_cast<uint32_t>(f[off + 2]) << 16) | (static_cast<uint32_t>(f[off + 3]) << 24);
}
// Offset of field `field` (0 first row, 2 rows, 4 raw size, 8 packed size) of slice i.
size_t entry(size_t i, size_t field) { return kFixedHeaderSize + kSliceEntrySize * i + field; }
}  // namespace

TEST(Header, RoundTripAndLayout) {
  FrameHeader h;
  h.width = 640;
  h.height = 480;  // 60 block rows
  h.frame_number = 0x01020304;
  h.key = true;
  h.alpha = 0.25f;
  h.request_echo = 0xA1B2C3D4u;
  h.slices = {{0, 20, 5000, 100}, {20, 40, 7000, 0}};
  std::vector<uint8_t> buf(h.header_size() + 100);
  write_header(h, buf.data());
  EXPECT_EQ(std::memcmp(buf.data(), "BLNC", 4), 0);
  EXPECT_EQ(buf[4], 4);            // version, little endian
  EXPECT_EQ(buf[6], 32 + 2 * 12);  // header size
  EXPECT_EQ(buf[12], 0x04);
  EXPECT_EQ(buf[18], 2);     // slice count
  EXPECT_EQ(buf[24], 0xD4);  // request echo, little endian
  EXPECT_EQ(buf[entry(1, 0)], 20);
  // A missing slice has raw size 0 too: the writer writes what it is given,
  // the parser insists.
  EXPECT_THROW(parse_header(buf.data(), buf.size()), BitstreamError);
  h.slices[1].raw_size = 0;
  write_header(h, buf.data());
  const FrameHeader p = parse_header(buf.data(), buf.size());
  EXPECT_EQ(p.width, 640);
  EXPECT_EQ(p.frame_number, 0x01020304u);
  EXPECT_TRUE(p.key);
  EXPECT_EQ(p.alpha, 0.25f);
  EXPECT_EQ(p.request_echo, 0xA1B2C3D4u);
  ASSERT_EQ(p.slices.size(), 2u);
  EXPECT_EQ(p.slices[1].first_row, 20);
  EXPECT_EQ(p.slices[1].rows, 40);
  EXPECT_TRUE(p.slices[1].missing());
  EXPECT_EQ(p.payload_size(), 100u);
  EXPECT_EQ(p.missing_slices(), 1u);
}

TEST(Header, RejectsBadFields) {
  const auto good = make_stream(1, 0.5f, 1).frames[0];  // 3 slices of one block row
  ASSERT_EQ(good[18], 3);
  const uint32_t raw0 = get32(good, entry(0, 4)), packed0 = get32(good, entry(0, 8));
  auto expect_bad = [&](auto mutate, const char *what) {
    auto f = good;
    mutate(f);
    EXPECT_THROW(parse_header(f.data(), f.size()), BitstreamError) << what;
    Decoder dec;
    std::vector<uint8_t> out(W * H * 4);
    EXPECT_THROW(dec.decode(f.data(), f.size(), out.data(), W * 4), BitstreamError) << what;
  };
  expect_bad([](auto &f) { f[0] = 'X'; }, "magic");
  expect_bad([](auto &f) { f[4] = 1; }, "version 1");
  expect_bad([](auto &f) { f[4] = 2; }, "version 2 (one LZ4 block per frame)");
  expect_bad([](auto &f) { f[4] = 5; }, "version 5");
  expect_bad([](auto &f) { f[4] = 0; }, "version 0");
  expect_bad([](auto &f) { f[6] = 36; }, "header size");
  expect_bad([](auto &f) { f[8] = f[9] = 0; }, "zero width");
  expect_bad([](auto &f) { f[11] = 0x40; }, "huge height");
  expect_bad([](auto &f) { f[16] = 0x9; }, "unknown flag");
  expect_bad([](auto &f) { f[16] = 0x3; }, "a lossless key frame");
  expect_bad([](auto &f) { f[16] = 0x4; }, "exact but not lossless");
  expect_bad([](auto &f) { f[17] = 1; }, "reserved byte");
  expect_bad([](auto &f) { f[29] = 1; }, "reserved word");
  expect_bad(
      [](auto &f) {
        const float a = NAN;
        uint32_t u;
        std::memcpy(&u, &a, 4);
        put32(f, 20, u);
      },
      "alpha NaN");
  expect_bad(
      [](auto &f) {
        const float a = 11.0f;
        uint32_t u;
        std::memcpy(&u, &a, 4);
        put32(f, 20, u);
      },
      "alpha");
  // The slice table.
  expect_bad([](auto &f) { put16(f, 18, 0); }, "no slice");
  expect_bad(
      [](auto &f) {
        put16(f, 18, 4);
        put16(f, 6, 32 + 4 * 12);
      },
      "more slices than block rows");
  expect_bad(
      [](auto &f) {
        put16(f, 18, 2);
        put16(f, 6, 32 + 2 * 12);
      },
      "count disagrees with the table");
  expect_bad([](auto &f) { put16(f, entry(0, 0), 1); }, "first slice not at row 0");
  expect_bad([](auto &f) { put16(f, entry(1, 0), 2); }, "gap in the tiling");
  expect_bad([](auto &f) { put16(f, entry(1, 0), 0); }, "overlap in the tiling");
  expect_bad(
      [](auto &f) {
        put16(f, entry(0, 2), 0);
        put16(f, entry(1, 0), 0);
      },
      "slice of no rows");
  expect_bad([](auto &f) { put16(f, entry(2, 2), 2); }, "last slice beyond the frame");
  expect_bad(
      [](auto &f) {
        put16(f, entry(0, 2), 2);
        put16(f, entry(1, 0), 2);
        put16(f, entry(2, 0), 3);
      },
      "tiling past the last row");
  expect_bad([](auto &f) { put32(f, entry(0, 4), 0xFFFFFFF0u); }, "raw size huge");
  expect_bad([](auto &f) { put32(f, entry(0, 4), 3); }, "raw size below the slice's block map");
  expect_bad([&](auto &f) { put32(f, entry(0, 4), 255 * packed0 + 65); }, "raw size beyond LZ4's ratio");
  expect_bad([&](auto &f) { put32(f, entry(0, 8), packed0 + 1); }, "packed sizes exceed the bytes present");
  expect_bad([&](auto &f) { put32(f, entry(0, 8), packed0 - 1); }, "packed sizes short of the bytes present");
  expect_bad(
      [&](auto &f) {
        // Consistent byte count, but the packed size is more than LZ4 makes of the raw size.
        const uint32_t small_raw = 5;  // the slice's 5 blocks
        const uint32_t bound = static_cast<uint32_t>(LZ4_compressBound(static_cast<int>(small_raw)));
        put32(f, entry(0, 4), small_raw);
        if (packed0 <= bound) {
          f.insert(f.begin() + static_cast<long>(entry(3, 0)), bound + 1 - packed0, 0);
          put32(f, entry(0, 8), bound + 1);
        }
      },
      "packed size above LZ4_compressBound");
  expect_bad([&](auto &f) { put32(f, entry(1, 8), 0); }, "missing slice with a raw size");
  expect_bad([](auto &f) { f.push_back(0); }, "trailing byte");
  expect_bad([](auto &f) { f.resize(10); }, "short header");
  expect_bad([](auto &f) { f.resize(entry(2, 6)); }, "cut in the slice table");
  (void)raw0;
}

TEST(Decoder, WrongVersionMessageIsClear) {
  auto f = make_stream(1).frames[0];
  f[4] = 9;
  try {
    parse_header(f.data(), f.size());
    FAIL() << "no exception";
  } catch (const BitstreamError &e) {
    EXPECT_NE(std::string(e.what()).find("version 9"), std::string::npos) << e.what();
  }
}

TEST(Decoder, EveryTruncationFails) {
  const auto s = make_stream(2);
  for (const auto &frame : s.frames)
    for (size_t len = 0; len < frame.size(); ++len) {
      Decoder dec;
      std::vector<uint8_t> out(W * H * 4);
      EXPECT_THROW(dec.decode(frame.data(), len, out.data(), W * 4), std::runtime_error) << len;
    }
}

TEST(Decoder, CorruptPayloadsNeverCrash) {
  const auto s = make_stream(3, 0.5f, 1);  // 3 slices
  std::mt19937 rng(7);
  int rejected = 0, accepted = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Decoder dec;
    std::vector<uint8_t> out(W * H * 4);
    dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4);
    auto f = s.frames[1 + trial % 2];
    if (trial % 2 == 1) {  // frame 2 needs frame 1
      dec.decode(s.frames[1].data(), s.frames[1].size(), out.data(), W * 4);
    }
    const size_t header = f[6] | (f[7] << 8);  // the slices' bytes only
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i) f[header + rng() % (f.size() - header)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    try {
      dec.decode(f.data(), f.size(), out.data(), W * 4);
      ++accepted;  // flips that keep a valid stream decode to some picture
    } catch (const BitstreamError &) {
      ++rejected;
      EXPECT_FALSE(dec.has_reference());
    }
  }
  EXPECT_GT(rejected, 300);
  RecordProperty("corrupt_rejected", rejected);
  RecordProperty("corrupt_accepted", accepted);
}

// Flips anywhere, the header and slice table included, on key and delta frames
// and on frames with a slice marked missing: an exception of the codec or a
// picture, never a crash (the sanitizer builds and fuzz/ look for the rest);
// the next key frame always decodes.
TEST(Decoder, RandomFlipsAnywhereNeverCrash) {
  const auto s = make_stream(3, 0.5f, 1);
  std::mt19937 rng(11);
  int rejected = 0, accepted = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Decoder dec;
    std::vector<uint8_t> out(W * H * 4);
    dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4);
    auto f = s.frames[trial % 3 == 0 ? 0 : 1];
    if (trial % 5 == 0) {  // slice 1 marked missing, its bytes cut out
      const size_t header = f[6] | (f[7] << 8);
      const uint32_t p0 = get32(f, entry(0, 8)), p1 = get32(f, entry(1, 8));
      f.erase(f.begin() + static_cast<long>(header + p0), f.begin() + static_cast<long>(header + p0 + p1));
      put32(f, entry(1, 4), 0);
      put32(f, entry(1, 8), 0);
    }
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int i = 0; i < flips; ++i) f[rng() % f.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    try {
      const FrameHeader h = parse_header(f.data(), f.size());
      if (h.width != W || h.height != H) throw BitstreamError("size changed");  // as balancedec checks the caps
      dec.decode(f.data(), f.size(), out.data(), W * 4);
      ++accepted;
    } catch (const BitstreamError &) {
      ++rejected;
    } catch (const MissingReference &) {
      ++rejected;
    }
    EXPECT_NO_THROW(dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4));
    EXPECT_EQ(dec.invalid_blocks(), 0u);
  }
  EXPECT_GT(rejected, 500);
  RecordProperty("flips_rejected", rejected);
  RecordProperty("flips_accepted", accepted);
}

TEST(Decoder, StreamWithoutKeyFrame) {
  const auto s = make_stream(3);
  Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  EXPECT_THROW(dec.decode(s.frames[1].data(), s.frames[1].size(), out.data(), W * 4), MissingReference);
  EXPECT_THROW(dec.decode(s.frames[2].data(), s.frames[2].size(), out.data(), W * 4), MissingReference);
  EXPECT_NO_THROW(dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4));
}

TEST(Decoder, LostFrameNeedsKeyFrame) {
  const auto s = make_stream(4);
  Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4);
  // Frame 1 lost: frame 2 refers to it.
  EXPECT_THROW(dec.decode(s.frames[2].data(), s.frames[2].size(), out.data(), W * 4), MissingReference);
  // The reference is untouched by a refused delta: frame 1 still decodes.
  EXPECT_TRUE(dec.has_reference());
  EXPECT_NO_THROW(dec.decode(s.frames[1].data(), s.frames[1].size(), out.data(), W * 4));
  EXPECT_NO_THROW(dec.decode(s.frames[2].data(), s.frames[2].size(), out.data(), W * 4));
}

TEST(Decoder, CorruptFrameDropsReference) {
  const auto s = make_stream(3);
  Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4);
  auto bad = s.frames[1];
  // The last slice 3 bytes short, the table saying so: an LZ4 error.
  const size_t last = bad[18] - 1u;
  bad.resize(bad.size() - 3);
  put32(bad, entry(last, 8), get32(bad, entry(last, 8)) - 3);
  EXPECT_THROW(dec.decode(bad.data(), bad.size(), out.data(), W * 4), BitstreamError);
  EXPECT_THROW(dec.decode(s.frames[2].data(), s.frames[2].size(), out.data(), W * 4), MissingReference);
}

TEST(Decoder, SizeChangeMidStream) {
  const auto a = make_stream(2);
  Encoder enc(16, 16);
  const auto img = test::smooth_frame(16, 16);
  std::vector<uint8_t> key16, delta16;
  enc.encode(img.data(), 64, nullptr, 0.5f, true, key16);
  enc.encode(img.data(), 64, nullptr, 0.5f, false, delta16);
  Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  dec.decode(a.frames[0].data(), a.frames[0].size(), out.data(), W * 4);
  // A delta of the other size (its frame number happens to follow): refused.
  EXPECT_THROW(dec.decode(delta16.data(), delta16.size(), out.data(), W * 4), MissingReference);
  const FrameHeader h = dec.decode(key16.data(), key16.size(), out.data(), 64);
  EXPECT_EQ(h.width, 16);
  EXPECT_NO_THROW(dec.decode(delta16.data(), delta16.size(), out.data(), 64));
  EXPECT_THROW(dec.decode(a.frames[1].data(), a.frames[1].size(), out.data(), W * 4), MissingReference);
}

TEST(Decoder, OutputBufferChecked) {
  const auto s = make_stream(1);
  Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  EXPECT_THROW(dec.decode(s.frames[0].data(), s.frames[0].size(), out.data(), W * 4 - 1), std::invalid_argument);
  EXPECT_THROW(dec.decode(s.frames[0].data(), s.frames[0].size(), nullptr, W * 4), std::invalid_argument);
}
