// SPDX-License-Identifier: LGPL-2.1-or-later
// Writing fixed-width integers into a byte buffer, the counterpart of
// byte_reader.h (the codec library has no GStreamer types, so no GstByteWriter).
// The frame header and the back-channel message are little-endian (as the
// reader reads them); the RTP payload header is big-endian (network order,
// codec/rtp_format.h).  The caller owns the room: the put_* forms write
// at a pointer with at least the value's width left, the append_* forms grow a
// vector.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace balance {

// Little-endian: the least significant byte first.
inline void put_u16le(uint8_t *p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void put_u32le(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
inline void put_u64le(uint8_t *p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

// Big-endian (network order): the most significant byte first.
inline void append_u16be(std::vector<uint8_t> &v, uint16_t x) {
  v.push_back(static_cast<uint8_t>(x >> 8));
  v.push_back(static_cast<uint8_t>(x));
}
inline void append_u32be(std::vector<uint8_t> &v, uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<uint8_t>(x >> s));
}

}  // namespace balance
