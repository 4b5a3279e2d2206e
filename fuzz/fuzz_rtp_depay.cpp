// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for rtpbalancedepay's packet parsing and frame reassembly
// (codec/rtp_depacketizer.h), driven as the element drives it.  The input is a
// sequence of packets, each
//   u8 control, u16 little-endian length, then that many payload bytes
// (a short last packet takes what is left).  Control bit 0 is the RTP marker,
// bit 1 a flush before the packet, bit 2 an EOS before it (the open frame is
// pushed), bits 3..5 the RTP timestamp step (times 3000) from the packet before.
// Every frame pushed must be a consistent version-3 frame: the slice table
// tiles the block rows and the bytes are exactly the header and the packed
// sizes; small frames are also decoded, as balancedec would.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "codec/decoder.h"
#include "codec/frame_header.h"
#include "codec/rtp_depacketizer.h"

namespace {
// Frames above this are checked but not decoded (keeps each run cheap).
constexpr size_t kMaxDecodePixels = 1u << 14;

[[noreturn]] void finding(const char *what) {
  std::fprintf(stderr, "fuzz_rtp_depay: %s\n", what);
  std::abort();
}

struct Receiver {
  balance::RtpDepacketizer depay;
  balance::Decoder decoder;
  bool have_last = false;
  uint32_t last_number = 0, last_rtptime = 0;

  void push() {
    const uint32_t rtptime = depay.open_rtptime();
    balance::DepacketizedFrame f = depay.finish();
    const balance::FrameHeader &h = f.header;
    if (f.bytes.size() != h.header_size() + h.payload_size()) finding("frame size does not match its table");
    int row = 0;
    for (const balance::SliceEntry &s : h.slices) {
      if (s.first_row != row || s.rows == 0) finding("slice table does not tile the rows");
      if (s.missing() != (s.raw_size == 0)) finding("missing slice with a raw size");
      row += s.rows;
    }
    if (row != h.blocks_y()) finding("slice table does not end at the last row");
    // The late-packet rule: a frame pushed is later than the one before.
    if (have_last && static_cast<int32_t>(h.frame_number - last_number) <= 0 &&
        static_cast<int32_t>(rtptime - last_rtptime) <= 0)
      finding("pushed a frame that is not later than the last one");
    have_last = true;
    last_number = h.frame_number;
    last_rtptime = rtptime;
    const size_t pixels = static_cast<size_t>(h.width) * h.height;
    if (pixels > kMaxDecodePixels) return;
    std::vector<uint8_t> rgba(pixels * 4);
    try {
      decoder.decode(f.bytes.data(), f.bytes.size(), rgba.data(), static_cast<size_t>(h.width) * 4);
    } catch (const std::runtime_error &) {
      // BitstreamError, MissingReference: balancedec counts a decode error.
    }
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  Receiver rx;
  uint32_t rtptime = 0;
  size_t pos = 0;
  while (pos + 3 <= size) {
    const uint8_t control = data[pos];
    const size_t len = std::min<size_t>(data[pos + 1] | (data[pos + 2] << 8), size - pos - 3);
    const uint8_t *payload = data + pos + 3;
    pos += 3 + len;
    if (control & 0x02) {
      rx.depay.reset();
      rx.have_last = false;
    }
    if ((control & 0x04) && rx.depay.open()) rx.push();
    rtptime += ((control >> 3) & 0x07) * 3000u;
    // As gst_rtp_balance_depay_process: a packet of a later frame pushes the
    // open one first; the marker pushes the frame unless that push failed.
    const bool ok = rx.depay.add_packet(payload, len, rtptime, pos, [&] { rx.push(); });
    if (rx.depay.open() && rx.depay.open_header().width == 0) finding("open frame without a size");
    if (ok && (control & 0x01) && rx.depay.open()) rx.push();
  }
  return 0;
}
