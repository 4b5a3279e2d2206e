// SPDX-License-Identifier: LGPL-2.1-or-later
// Frame request messages (control/frame_request.h): round trip, strict
// validation of every field, replay filtering, the echo.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "control/frame_request.h"

using namespace balance;

namespace {

FrameRequest sample() {
  FrameRequest r;
  r.client_id = 0x12345678;
  r.sequence = 7;
  r.flags = kRequestCamera | kRequestTransferFunction | kRequestTimestep;
  r.azimuth = -45.5;
  r.elevation = 12.25;
  r.distance = 3.0;
  r.fov = 40.0;
  r.timestep = 3;
  r.transfer_function = "bone";
  return r;
}

RequestReject reason_of(const uint8_t *data, size_t size) {
  try {
    decode_frame_request(data, size);
  } catch (const RequestError &e) {
    return e.reason();
  }
  ADD_FAILURE() << "message was accepted";
  return RequestReject::Replay;
}

void put_double(uint8_t *p, double d) {
  uint64_t bits;
  std::memcpy(&bits, &d, 8);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(bits >> (8 * i));
}

}  // namespace

TEST(FrameRequest, RoundTripAndLayout) {
  const auto bytes = encode_frame_request(sample());
  EXPECT_EQ(0, std::memcmp(bytes.data(), "BLRQ", 4));
  EXPECT_EQ(3, bytes[4] | (bytes[5] << 8));
  EXPECT_EQ(120u, kFrameRequestSize);
  EXPECT_EQ(kFrameRequestSize, size_t(bytes[6] | (bytes[7] << 8)));
  EXPECT_EQ(0x78, bytes[8]);  // little endian client id
  EXPECT_EQ(7, bytes[12]);
  EXPECT_EQ(4, bytes[56]);
  EXPECT_EQ(0, std::memcmp(bytes.data() + 57, "bone", 4));
  EXPECT_TRUE(frame_request_prefix_ok(bytes.data(), bytes.size()));
  EXPECT_EQ(kFrameRequestSize, frame_request_message_size(bytes.data(), bytes.size()));
  EXPECT_EQ(sample(), decode_frame_request(bytes.data(), bytes.size()));
}

TEST(FrameRequest, LatencyReportRoundTrip) {
  FrameRequest r = sample();
  r.flags |= kRequestLatencyReport;
  r.answered_sequence = 5;
  r.answered_latency_us = 61234;
  const auto bytes = encode_frame_request(r);
  EXPECT_EQ(5, bytes[88]);
  EXPECT_EQ(61234u, uint32_t(bytes[92] | (bytes[93] << 8) | (bytes[94] << 16) | (bytes[95] << 24)));
  EXPECT_EQ(r, decode_frame_request(bytes.data(), bytes.size()));
}

TEST(FrameRequest, RejectsBadLatencyReports) {
  FrameRequest r = sample();
  r.flags |= kRequestLatencyReport;
  r.answered_sequence = 0;  // no request answered
  EXPECT_THROW(encode_frame_request(r), RequestError);
  r.answered_sequence = r.sequence;  // not an earlier one
  EXPECT_THROW(encode_frame_request(r), RequestError);
  r.answered_sequence = 1;
  r.answered_latency_us = kMaxReportedLatencyUs + 1;
  EXPECT_THROW(encode_frame_request(r), RequestError);
  // Fields without the flag, on the wire.
  auto bad = encode_frame_request(sample());
  bad[88] = 3;
  EXPECT_EQ(RequestReject::Flags, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[95] = 1;
  EXPECT_EQ(RequestReject::Flags, reason_of(bad.data(), bad.size()));
}

TEST(FrameRequest, FocalPointRoundTripAndRange) {
  FrameRequest r = sample();
  r.focal = {0.5, -0.25, kMaxFocalPoint};
  const auto bytes = encode_frame_request(r);
  uint8_t half[8];
  put_double(half, 0.5);
  EXPECT_EQ(0, std::memcmp(bytes.data() + 96, half, 8));  // x, little endian
  EXPECT_EQ(r, decode_frame_request(bytes.data(), bytes.size()));
  for (double bad : {kMaxFocalPoint * 1.0001, -kMaxFocalPoint - 1.0, std::nan(""), double(INFINITY)}) {
    FrameRequest b = sample();
    b.focal[1] = bad;
    EXPECT_THROW(encode_frame_request(b), RequestError);
    auto wire = encode_frame_request(sample());
    put_double(wire.data() + 104, bad);
    EXPECT_EQ(RequestReject::Range, reason_of(wire.data(), wire.size()));
  }
}

// A version-2 message (96 bytes, no focal point) still decodes, with the focal
// point at the box centre, latency report and all.
TEST(FrameRequest, DecodesVersionTwo) {
  FrameRequest r = sample();
  r.flags |= kRequestLatencyReport;
  r.answered_sequence = 5;
  r.answered_latency_us = 61234;
  r.focal = {1.0, 2.0, 3.0};
  auto v3 = encode_frame_request(r);
  std::vector<uint8_t> v2(v3.begin(), v3.begin() + kFrameRequestV2Size);
  v2[4] = 2;
  v2[6] = static_cast<uint8_t>(kFrameRequestV2Size);
  EXPECT_EQ(kFrameRequestV2Size, frame_request_message_size(v2.data(), v2.size()));
  FrameRequest expected = r;
  expected.focal = {0.0, 0.0, 0.0};
  EXPECT_EQ(expected, decode_frame_request(v2.data(), v2.size()));
  auto lying = v2;
  lying[6] = static_cast<uint8_t>(kFrameRequestSize);  // says 120, is 96
  EXPECT_EQ(RequestReject::Size, reason_of(lying.data(), lying.size()));
  // 120 bytes that call themselves version 2.
  auto long_v2 = v3;
  long_v2[4] = 2;
  EXPECT_EQ(RequestReject::Size, reason_of(long_v2.data(), long_v2.size()));
  EXPECT_FALSE(frame_request_prefix_ok(long_v2.data(), long_v2.size()));
}

// A version-1 message (88 bytes, no report) from an older client still decodes;
// a version-1 prefix with the report flag or a mismatched size does not.
TEST(FrameRequest, DecodesVersionOne) {
  auto full = encode_frame_request(sample());
  std::vector<uint8_t> v1(full.begin(), full.begin() + kFrameRequestV1Size);
  v1[4] = 1;
  v1[6] = static_cast<uint8_t>(kFrameRequestV1Size);
  EXPECT_EQ(kFrameRequestV1Size, frame_request_message_size(v1.data(), v1.size()));
  EXPECT_EQ(sample(), decode_frame_request(v1.data(), v1.size()));
  auto flagged = v1;
  flagged[52] |= kRequestLatencyReport;
  EXPECT_EQ(RequestReject::Flags, reason_of(flagged.data(), flagged.size()));
  auto lying = v1;
  lying[6] = static_cast<uint8_t>(kFrameRequestV2Size);  // says 96, is 88
  EXPECT_EQ(RequestReject::Size, reason_of(lying.data(), lying.size()));
  EXPECT_EQ(0u, frame_request_message_size(lying.data(), 3));
  // 120 bytes that call themselves version 1.
  auto long_v1 = full;
  long_v1[4] = 1;
  EXPECT_EQ(RequestReject::Size, reason_of(long_v1.data(), long_v1.size()));
  EXPECT_FALSE(frame_request_prefix_ok(long_v1.data(), long_v1.size()));
}

TEST(FrameRequest, EmptyNameAndNoFlags) {
  FrameRequest r = sample();
  r.flags = kRequestCamera;
  r.transfer_function.clear();
  const auto bytes = encode_frame_request(r);
  EXPECT_EQ(r, decode_frame_request(bytes.data(), bytes.size()));
  // Longest allowed name.
  r.flags |= kRequestTransferFunction;
  r.transfer_function = std::string(kMaxPresetName, 'a');
  const auto longest = encode_frame_request(r);
  EXPECT_EQ(r, decode_frame_request(longest.data(), longest.size()));
}

TEST(FrameRequest, RejectsWrongSizes) {
  const auto bytes = encode_frame_request(sample());
  EXPECT_EQ(RequestReject::Size, reason_of(bytes.data(), 0));
  EXPECT_EQ(RequestReject::Size, reason_of(nullptr, kFrameRequestSize));
  EXPECT_EQ(RequestReject::Size, reason_of(bytes.data(), kFrameRequestSize - 1));
  std::vector<uint8_t> big(bytes.begin(), bytes.end());
  big.resize(4096, 0);
  EXPECT_EQ(RequestReject::Size, reason_of(big.data(), big.size()));
  auto bad = bytes;
  bad[6] = 89;  // size field lies
  EXPECT_EQ(RequestReject::Size, reason_of(bad.data(), bad.size()));
  EXPECT_FALSE(frame_request_prefix_ok(bad.data(), bad.size()));
  EXPECT_FALSE(frame_request_prefix_ok(bytes.data(), 7));
}

TEST(FrameRequest, RejectsMagicVersionFlags) {
  auto bad = encode_frame_request(sample());
  bad[0] = 'X';
  EXPECT_EQ(RequestReject::Magic, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[4] = 4;  // a version after this one
  EXPECT_EQ(RequestReject::Version, reason_of(bad.data(), bad.size()));
  EXPECT_FALSE(frame_request_prefix_ok(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[52] |= 0x10;
  EXPECT_EQ(RequestReject::Flags, reason_of(bad.data(), bad.size()));
}

TEST(FrameRequest, RejectsNonFiniteAndOutOfRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    size_t offset;
    double value;
  } cases[] = {{16, nan}, {16, inf}, {16, 2e6},  {24, 90.5}, {24, -91}, {24, nan},
               {32, 0.0}, {32, 101}, {32, -inf}, {40, 0.5},  {40, 171}, {40, nan}};
  for (const Case &c : cases) {
    auto bad = encode_frame_request(sample());
    put_double(bad.data() + c.offset, c.value);
    EXPECT_EQ(RequestReject::Range, reason_of(bad.data(), bad.size())) << c.offset << " " << c.value;
  }
  // Edges are accepted.
  FrameRequest r = sample();
  r.elevation = 90.0;
  r.distance = 0.01;
  r.fov = 170.0;
  r.azimuth = -kMaxAzimuth;
  EXPECT_NO_THROW(encode_frame_request(r));
  auto bad = encode_frame_request(sample());
  bad[48] = bad[49] = bad[50] = bad[51] = 0xff;  // time step -1
  EXPECT_EQ(RequestReject::Range, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[8] = bad[9] = bad[10] = bad[11] = 0;  // client 0
  EXPECT_EQ(RequestReject::Range, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[12] = 0;  // sequence 0
  EXPECT_EQ(RequestReject::Range, reason_of(bad.data(), bad.size()));
}

TEST(FrameRequest, RejectsBadNames) {
  auto bad = encode_frame_request(sample());
  bad[56] = 32;  // longer than the field
  EXPECT_EQ(RequestReject::Name, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[56] = 200;
  EXPECT_EQ(RequestReject::Name, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[58] = '/';  // path characters are not preset names
  EXPECT_EQ(RequestReject::Name, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[58] = 0;  // NUL inside the name
  EXPECT_EQ(RequestReject::Name, reason_of(bad.data(), bad.size()));
  bad = encode_frame_request(sample());
  bad[87] = 1;  // padding must be zero
  EXPECT_EQ(RequestReject::Name, reason_of(bad.data(), bad.size()));
  FrameRequest r = sample();
  r.transfer_function = std::string(kMaxPresetName + 1, 'a');
  EXPECT_THROW(encode_frame_request(r), RequestError);
  r.transfer_function.clear();  // flag without a name
  EXPECT_THROW(encode_frame_request(r), RequestError);
}

TEST(FrameRequest, EveryByteFlipDecodesOrThrowsCleanly) {
  const auto good = encode_frame_request(sample());
  for (size_t i = 0; i < good.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      auto m = good;
      m[i] ^= static_cast<uint8_t>(1u << bit);
      try {
        const FrameRequest r = decode_frame_request(m.data(), m.size());
        EXPECT_NO_THROW(validate_frame_request(r));
      } catch (const RequestError &) {
      }
    }
}

TEST(SequenceFilter, RejectsReplayAndReorder) {
  SequenceFilter f;
  EXPECT_TRUE(f.accept(1, 5));
  EXPECT_FALSE(f.accept(1, 5));  // replay
  EXPECT_FALSE(f.accept(1, 4));  // late (out of order)
  EXPECT_TRUE(f.accept(1, 9));   // gaps are fine (lost messages)
  EXPECT_TRUE(f.accept(2, 1));   // clients are independent
  EXPECT_FALSE(f.accept(2, 1));
  EXPECT_EQ(2u, f.clients());
}

TEST(SequenceFilter, BoundedMemoryForgetsLeastRecent) {
  SequenceFilter f(2);
  EXPECT_TRUE(f.accept(1, 10));
  EXPECT_TRUE(f.accept(2, 10));
  EXPECT_TRUE(f.accept(1, 11));  // 1 is now the most recent
  EXPECT_TRUE(f.accept(3, 10));  // evicts 2
  EXPECT_EQ(2u, f.clients());
  EXPECT_FALSE(f.accept(1, 11));  // 1 still remembered
  EXPECT_TRUE(f.accept(2, 1));    // 2 was forgotten
  SequenceFilter zero(0);         // degenerate capacity acts as 1
  EXPECT_TRUE(zero.accept(1, 1));
  EXPECT_FALSE(zero.accept(1, 1));
}

TEST(RequestEcho, DistinguishesClientsAndIsNonzero) {
  EXPECT_EQ(0u, request_echo(0));
  EXPECT_EQ(0x0000'0000'0000'0007ull, request_tag(0, 7));
  EXPECT_EQ(0x0000'0001'0000'0007ull, request_tag(1, 7));
  EXPECT_NE(request_echo(request_tag(1, 7)), request_echo(request_tag(2, 7)));
  EXPECT_NE(request_echo(request_tag(1, 7)), request_echo(request_tag(1, 8)));
  for (uint32_t c = 1; c < 2000; ++c) EXPECT_NE(0u, request_echo(request_tag(c, c * 0x9E3779B1u)));
}
