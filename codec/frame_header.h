// The bitstream of one frame (version 2).  All integers little endian.
//
//   offset size  field
//        0    4  magic "BLNC"
//        4    2  version (kStreamVersion)
//        6    2  header size in bytes (32; a reader skips nothing, it must match)
//        8    2  width in pixels  (1..kMaxDimension)
//       10    2  height in pixels (1..kMaxDimension)
//       12    4  frame number (increments by one per emitted frame, wraps)
//       16    1  flags: bit 0 = key frame; other bits must be 0
//       17    3  reserved, must be 0
//       20    4  alpha, IEEE-754 float32, in [kAlphaMin, kAlphaMax]
//       24    4  payload size before LZ4 (raw_size)
//       28    4  payload size after LZ4 (must equal the bytes that follow)
//       32    4  request echo: which remote frame request this frame answers
//                (control/frame_request.h request_echo(); 0 = none)
//       36  ...  LZ4 block of the payload
//
// Payload: the block level map (blocks_x * blocks_y bytes, raster order, 0..7),
// then the coefficient bit stream (coefficient_coding.h).  A delta frame
// (flag clear) refers to the frame numbered one less.
#pragma once

#include <cstddef>
#include <cstdint>

namespace balance {

// Version 2 added the request echo (version 1 had a 32-byte header without it).
constexpr uint16_t kStreamVersion = 2;
constexpr size_t kHeaderSize = 36;
constexpr uint8_t kFlagKey = 0x01;
// Largest frame side the codec accepts (bounds the decoder's allocations).
constexpr int kMaxDimension = 8192;

struct FrameHeader {
  uint16_t version = kStreamVersion;
  uint16_t width = 0, height = 0;
  uint32_t frame_number = 0;
  bool key = false;
  float alpha = 1.0f;
  uint32_t raw_size = 0;
  uint32_t payload_size = 0;
  uint32_t request_echo = 0;

  int blocks_x() const { return (width + 7) / 8; }
  int blocks_y() const { return (height + 7) / 8; }
  size_t block_count() const { return static_cast<size_t>(blocks_x()) * blocks_y(); }
};

// Upper bound of raw_size for a frame of `blocks` blocks: the level map plus, per
// coefficient, the longest code the coder writes (2 * 18 - 1 bits for the value,
// the same for its run), rounded up generously.
size_t max_raw_size(size_t blocks);

void write_header(const FrameHeader &h, uint8_t *out);  // kHeaderSize bytes

// Parses and validates the header of a frame of `size` bytes: magic, version,
// sizes, flags, alpha, and that payload_size matches the bytes present and
// raw_size is plausible.  Throws BitstreamError.
FrameHeader parse_header(const uint8_t *data, size_t size);

}  // namespace balance
