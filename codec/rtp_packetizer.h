// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancepay's packing of a frame into RTP payloads (codec/rtp_format.h),
// without GStreamer types: the element, the fuzz seeds (fuzz/make_seeds.cpp)
// and the depacketizer's tests pack frames the same way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/frame_header.h"

namespace balance {

// The payloads of one frame (`frame` points at its bytes, `h` is its parsed
// header) for packets of at most `room` payload bytes, which must be at least
// kPacketHeaderSize + kChunkHeaderSize + 1: whole slices, as many as fit, or a
// slice too large for one packet in fragments, one per packet.  Missing slices
// are skipped.  The last payload goes into the packet with the marker bit.
std::vector<std::vector<uint8_t>> rtp_packetize(const FrameHeader &h, const uint8_t *frame, size_t room);

}  // namespace balance
