// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancedepay's parsing and reassembly (codec/rtp_depacketizer.h) on the
// payloads of rtpbalancepay's packer (codec/rtp_packetizer.h), without
// GStreamer: byte-exact rebuild, a lost fragment, late and reordered packets,
// a restarted sender and malformed packets.  The element's own tests
// (tests/check/codec/test_balance_payloader.cpp) run the same code in a pipeline.
#include <gtest/gtest.h>

#include <vector>

#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/rtp_depacketizer.h"
#include "codec/rtp_format.h"
#include "codec/rtp_packetizer.h"
#include "tests/unit/codec/test_images.h"

using namespace balance;

namespace {
constexpr int W = 64, H = 48;  // 8 x 6 blocks, one block row per slice
using Packets = std::vector<std::vector<uint8_t>>;

struct Stream {
  Encoder enc{W, H};
  std::vector<uint8_t> levels;
  Stream() : levels(enc.block_count(), 5) { enc.set_slice_rows(1); }
  std::vector<uint8_t> frame(int phase, bool key) {
    std::vector<uint8_t> out;
    enc.encode(balance::test::smooth_frame(W, H, phase).data(), W * 4, levels.data(), 0.5f, key, out);
    return out;
  }
};

Packets packets_of(const std::vector<uint8_t> &frame, size_t room) {
  return rtp_packetize(parse_header(frame.data(), frame.size()), frame.data(), room);
}

// Adds the packets as the element does; the frames pushed, in order.
struct Receiver {
  RtpDepacketizer depay;
  std::vector<DepacketizedFrame> pushed;
  bool add(const std::vector<uint8_t> &p, uint32_t rtptime, bool marker) {
    const bool ok = depay.add_packet(p.data(), p.size(), rtptime, rtptime, [&] { pushed.push_back(depay.finish()); });
    if (ok && marker && depay.open()) pushed.push_back(depay.finish());
    return ok;
  }
  void add_all(const Packets &ps, uint32_t rtptime, int skip = -1) {
    for (size_t i = 0; i < ps.size(); ++i)
      if (static_cast<int>(i) != skip) add(ps[i], rtptime, i + 1 == ps.size());
  }
};
}  // namespace

TEST(RtpDepacketizer, RebuildsTheFrameByteForByte) {
  Stream s;
  const std::vector<uint8_t> key = s.frame(0, true), delta = s.frame(3, false);
  for (size_t room : {size_t{1400}, size_t{100}}) {  // whole slices; fragments
    Receiver rx;
    rx.add_all(packets_of(key, room), 0);
    rx.add_all(packets_of(delta, room), 3000);
    ASSERT_EQ(rx.pushed.size(), 2u) << room;
    EXPECT_EQ(rx.pushed[0].bytes, key);
    EXPECT_EQ(rx.pushed[1].bytes, delta);
    EXPECT_EQ(rx.pushed[1].pts, 3000u);
  }
}

TEST(RtpDepacketizer, LostFragmentMakesItsSliceMissing) {
  Stream s;
  const std::vector<uint8_t> key = s.frame(0, true);
  const Packets ps = packets_of(key, 100);
  ASSERT_GT(ps.size(), 6u);
  Receiver rx;
  rx.add_all(ps, 0, 1);
  ASSERT_EQ(rx.pushed.size(), 1u);
  const FrameHeader &h = rx.pushed[0].header;
  EXPECT_EQ(h.missing_slices(), 1u);
  EXPECT_EQ(parse_header(rx.pushed[0].bytes.data(), rx.pushed[0].bytes.size()).slices.size(), h.slices.size());
}

TEST(RtpDepacketizer, LateAndReorderedPacketsAreDropped) {
  Stream s;
  const Packets f0 = packets_of(s.frame(0, true), 100), f1 = packets_of(s.frame(1, false), 100),
                f2 = packets_of(s.frame(2, false), 100);
  Receiver rx;
  rx.add_all(f0, 0);
  rx.add(f0[0], 0, false);  // a duplicate of a frame pushed
  EXPECT_FALSE(rx.depay.open());
  // Frame 1 is lost but for one packet, which arrives after frame 2's first:
  // frame 2 stays open and whole, frame 1 is never pushed (fuzz_rtp_depay).
  rx.add(f2[0], 6000, false);
  rx.add(f1[1], 3000, false);
  ASSERT_TRUE(rx.depay.open());
  EXPECT_EQ(rx.depay.open_header().frame_number, 2u);
  for (size_t i = 1; i < f2.size(); ++i) rx.add(f2[i], 6000, i + 1 == f2.size());
  ASSERT_EQ(rx.pushed.size(), 2u);
  EXPECT_EQ(rx.pushed[1].header.frame_number, 2u);
  EXPECT_EQ(rx.pushed[1].header.missing_slices(), 0u);
}

TEST(RtpDepacketizer, RestartedSenderAndMarkerLost) {
  Stream s;
  const Packets f0 = packets_of(s.frame(0, true), 1400), f1 = packets_of(s.frame(1, false), 1400);
  Receiver rx;
  rx.add_all(f1, 9000);
  // A restarted encoder counts from 0 again, its timestamps go on.
  rx.add(f0[0], 12000, false);  // no marker: pushed by the next frame's packet
  EXPECT_TRUE(rx.depay.open());
  rx.add(f1[0], 15000, true);
  ASSERT_EQ(rx.pushed.size(), 3u);
  EXPECT_EQ(rx.pushed[1].header.frame_number, 0u);
  EXPECT_EQ(rx.pushed[2].header.frame_number, 1u);
  rx.depay.reset();
  rx.add_all(f0, 0);  // after a flush, earlier timestamps are new again
  EXPECT_EQ(rx.pushed.size(), 4u);
}

TEST(RtpDepacketizer, MalformedPacketsAreRejected) {
  Stream s;
  const Packets ps = packets_of(s.frame(0, true), 1400);
  auto bad = [&](std::vector<uint8_t> p) {
    RtpDepacketizer d;
    return !d.add_packet(p.data(), p.size(), 0, 0, [] {});
  };
  std::vector<uint8_t> p = ps[0];
  EXPECT_TRUE(bad(std::vector<uint8_t>(p.begin(), p.begin() + kPacketHeaderSize - 1)));  // short header
  p[0] = 2;                                                                              // another stream version
  EXPECT_TRUE(bad(p));
  p = ps[0];
  p[1] = 0x08;  // unknown flag
  EXPECT_TRUE(bad(p));
  p = ps[0];
  p[kPacketHeaderSize + 1] = 7;  // a chunk of rows 0..7 in 6 block rows
  EXPECT_TRUE(bad(p));
  p = ps[0];
  p.resize(kPacketHeaderSize + kChunkHeaderSize - 2);  // a short chunk header
  EXPECT_TRUE(bad(p));
  EXPECT_FALSE(bad(ps[0]));
}
