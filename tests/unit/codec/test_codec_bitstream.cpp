// Malformed and out-of-order input: every failure is a clear exception, the
// decoder never crashes, and it recovers at the next key frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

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

Stream make_stream(int n, float alpha = 0.5f) {
  Encoder enc(W, H);
  Stream s;
  for (int i = 0; i < n; ++i) {
    const auto img = test::smooth_frame(W, H, i);
    std::vector<uint8_t> bits;
    enc.encode(img.data(), W * 4, nullptr, alpha, i == 0, bits);
    s.frames.push_back(bits);
  }
  return s;
}

void put32(std::vector<uint8_t> &f, size_t off, uint32_t v) {
  for (int i = 0; i < 4; ++i) f[off + i] = static_cast<uint8_t>(v >> (8 * i));
}
}  // namespace

TEST(Header, RoundTripAndLayout) {
  FrameHeader h;
  h.width = 640;
  h.height = 480;
  h.frame_number = 0x01020304;
  h.key = true;
  h.alpha = 0.25f;
  h.raw_size = 5000;
  h.payload_size = 100;
  h.request_echo = 0xA1B2C3D4u;
  std::vector<uint8_t> buf(kHeaderSize + 100);
  write_header(h, buf.data());
  EXPECT_EQ(std::memcmp(buf.data(), "BLNC", 4), 0);
  EXPECT_EQ(buf[4], 2);  // version, little endian
  EXPECT_EQ(buf[6], 36);  // header size
  EXPECT_EQ(buf[12], 0x04);
  EXPECT_EQ(buf[32], 0xD4);  // request echo, little endian
  const FrameHeader p = parse_header(buf.data(), buf.size());
  EXPECT_EQ(p.width, 640);
  EXPECT_EQ(p.frame_number, 0x01020304u);
  EXPECT_TRUE(p.key);
  EXPECT_EQ(p.alpha, 0.25f);
  EXPECT_EQ(p.request_echo, 0xA1B2C3D4u);
}

TEST(Header, RejectsBadFields) {
  const auto good = make_stream(1).frames[0];
  auto expect_bad = [&](auto mutate, const char *what) {
    auto f = good;
    mutate(f);
    EXPECT_THROW(parse_header(f.data(), f.size()), BitstreamError) << what;
    Decoder dec;
    std::vector<uint8_t> out(W * H * 4);
    EXPECT_THROW(dec.decode(f.data(), f.size(), out.data(), W * 4), BitstreamError) << what;
  };
  expect_bad([](auto &f) { f[0] = 'X'; }, "magic");
  expect_bad([](auto &f) { f[4] = 1; }, "version 1 (no request echo)");
  expect_bad([](auto &f) { f[4] = 3; }, "version 3");
  expect_bad([](auto &f) { f[4] = 0; }, "version 0");
  expect_bad([](auto &f) { f[6] = 16; }, "header size");
  expect_bad([](auto &f) { f[6] = 32; }, "version 1 header size");
  expect_bad([](auto &f) { f[8] = f[9] = 0; }, "zero width");
  expect_bad([](auto &f) { f[11] = 0x40; }, "huge height");
  expect_bad([](auto &f) { f[16] = 0x3; }, "unknown flag");
  expect_bad([](auto &f) { f[18] = 1; }, "reserved byte");
  expect_bad([](auto &f) { const float a = NAN; uint32_t u; std::memcpy(&u, &a, 4); put32(f, 20, u); }, "alpha NaN");
  expect_bad([](auto &f) { const float a = 11.0f; uint32_t u; std::memcpy(&u, &a, 4); put32(f, 20, u); }, "alpha");
  expect_bad([](auto &f) { put32(f, 24, 0xFFFFFFF0u); }, "raw size huge");
  expect_bad([](auto &f) { put32(f, 24, 3); }, "raw size below the level map");
  expect_bad([](auto &f) { put32(f, 28, 1); }, "payload size mismatch");
  expect_bad([](auto &f) { f.push_back(0); }, "trailing byte");
  expect_bad([](auto &f) { f.resize(10); }, "short header");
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
  const auto s = make_stream(3);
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
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i)
      f[kHeaderSize + rng() % (f.size() - kHeaderSize)] ^= static_cast<uint8_t>(1u << (rng() % 8));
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
  bad.resize(bad.size() - 3);
  put32(bad, 28, static_cast<uint32_t>(bad.size() - kHeaderSize));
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
