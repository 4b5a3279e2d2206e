// SPDX-License-Identifier: LGPL-2.1-or-later
// The RTP payload format of the balance codec (encoding-name X-BALANCE,
// media video, clock-rate 90000), shared by rtpbalancepay and by
// codec/rtp_depacketizer.h, which does rtpbalancedepay's parsing and reassembly.
// Network byte order.  Each RTP packet carries one frame's
//
//   packet header (kPacketHeaderSize = 24 bytes, repeated in every packet so
//   that any packet that arrives describes its frame):
//     0  1  bitstream version (4, codec/frame_header.h)
//     1  1  flags: the frame header's (bit 0 key, 1 lossless, 2 exact); others 0
//     2  2  width
//     4  2  height
//     6  2  reserved, 0
//     8  4  frame number
//    12  4  alpha (IEEE-754 float32 bits)
//    16  4  request echo
//    20  4  exact hash (exact frames; otherwise 0)
//
//   then one or more chunks, each a slice or a fragment of one (kChunkHeaderSize
//   = 16 bytes of chunk header, then the bytes):
//     0  2  first block row of the slice
//     2  2  block rows of the slice
//     4  4  raw size of the slice
//     8  4  packed size of the slice (its whole LZ4 block)
//    12  4  fragment offset: where in the slice's LZ4 block these bytes go
//   The chunk's length is min(packed size - offset, bytes left in the packet):
//   offset 0 marks the first fragment, offset + length = packed size the last.
//   A packet holds either whole slices or one fragment of one slice.
//
// The RTP marker bit is set on the last packet of a frame; the RTP timestamp is
// the frame's.  The depayloader rebuilds a version-4 frame from the slices it
// received completely; the block rows of the others become missing entries
// (packed size 0) of the slice table.
#pragma once

#include <cstddef>
#include <cstdint>

namespace balance {

constexpr size_t kPacketHeaderSize = 24;
constexpr size_t kChunkHeaderSize = 16;
constexpr uint8_t kPacketFlagKey = 0x01;
constexpr uint8_t kPacketFlagLossless = 0x02;
constexpr uint8_t kPacketFlagExact = 0x04;

}  // namespace balance
