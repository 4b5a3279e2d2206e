// SPDX-License-Identifier: LGPL-2.1-or-later
// Packing of frames into RTP payloads (rtp_packetizer.h).
#include "codec/rtp_packetizer.h"

#include <algorithm>
#include <cstring>

#include "codec/byte_writer.h"
#include "codec/rtp_format.h"

namespace balance {

namespace {
std::vector<uint8_t> packet_header(const FrameHeader &h) {
  std::vector<uint8_t> p;
  p.reserve(kPacketHeaderSize);
  p.push_back(static_cast<uint8_t>(h.version));
  p.push_back(static_cast<uint8_t>((h.key ? kPacketFlagKey : 0) | (h.lossless ? kPacketFlagLossless : 0) |
                                   (h.exact ? kPacketFlagExact : 0)));
  append_u16be(p, h.width);
  append_u16be(p, h.height);
  append_u16be(p, 0);
  append_u32be(p, h.frame_number);
  uint32_t a;
  std::memcpy(&a, &h.alpha, 4);
  append_u32be(p, a);
  append_u32be(p, h.request_echo);
  append_u32be(p, h.exact ? h.exact_hash : 0);
  return p;
}

void append_chunk(std::vector<uint8_t> &p, const SliceEntry &s, const uint8_t *slice, uint32_t offset,
                  uint32_t length) {
  append_u16be(p, s.first_row);
  append_u16be(p, s.rows);
  append_u32be(p, s.raw_size);
  append_u32be(p, s.packed_size);
  append_u32be(p, offset);
  p.insert(p.end(), slice + offset, slice + offset + length);
}
}  // namespace

std::vector<std::vector<uint8_t>> rtp_packetize(const FrameHeader &h, const uint8_t *frame, size_t room) {
  std::vector<std::vector<uint8_t>> packets;
  const std::vector<uint8_t> head = packet_header(h);
  std::vector<uint8_t> packet = head;
  bool has_chunks = false;
  const uint8_t *slice = frame + h.header_size();
  for (const SliceEntry &s : h.slices) {
    if (s.missing()) continue;  // nothing to send (an encoder never writes one)
    const size_t whole = kChunkHeaderSize + s.packed_size;
    if (has_chunks && packet.size() + whole > room) {  // start a new packet
      packets.push_back(std::move(packet));
      packet = head;
      has_chunks = false;
    }
    if (packet.size() + whole <= room) {
      append_chunk(packet, s, slice, 0, s.packed_size);
      has_chunks = true;
    } else {  // fragments, one per packet
      const uint32_t step = static_cast<uint32_t>(room - kPacketHeaderSize - kChunkHeaderSize);
      for (uint32_t off = 0; off < s.packed_size; off += step) {
        const uint32_t len = std::min(step, s.packed_size - off);
        append_chunk(packet, s, slice, off, len);
        packets.push_back(std::move(packet));
        packet = head;
      }
      has_chunks = false;
    }
    slice += s.packed_size;
  }
  if (has_chunks) packets.push_back(std::move(packet));
  return packets;
}

}  // namespace balance
