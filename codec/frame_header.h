// SPDX-License-Identifier: LGPL-2.1-or-later
// The bitstream of one frame (version 4: slices, lossless frames).  All
// integers little endian.
//
// Fixed part (kFixedHeaderSize = 32 bytes):
//
//   offset size  field
//        0    4  magic "BLNC"
//        4    2  version (kStreamVersion = 4; 3 is read too)
//        6    2  header size in bytes: 32 + 12 * slice count (must match)
//        8    2  width in pixels  (1..kMaxDimension)
//       10    2  height in pixels (1..kMaxDimension)
//       12    4  frame number (increments by one per emitted frame, wraps)
//       16    1  flags: bit 0 = key frame, bit 1 = lossless frame, bit 2 = exact
//                (bits 1 and 2 version 4 only; other bits must be 0)
//       17    1  reserved, must be 0
//       18    2  slice count (1..blocks_y)
//       20    4  alpha, IEEE-754 float32, in [kAlphaMin, kAlphaMax]
//       24    4  request echo: which remote frame request this frame answers
//                (control/frame_request.h request_echo(); 0 = none)
//       28    4  exact frames: the FNV-1a hash (lossless_residual.h) of the
//                image the decoder shows after this frame; otherwise 0
//
// Slice table (slice count entries of kSliceEntrySize = 12 bytes, in row order):
//
//        0    2  first block row of the slice
//        2    2  block rows in the slice (>= 1)
//        4    4  raw size: the slice payload before LZ4 (0 when missing)
//        8    4  packed size: the LZ4 block's size (0 = slice missing, no bytes)
//
// The slices tile the block rows: the first starts at row 0, each starts where
// the one before ends, the last ends at blocks_y.  After the table follow the
// LZ4 blocks of the present slices, in table order; their packed sizes add up to
// exactly the bytes after the header.  A missing slice (packed size 0, written
// by a depayloader for a slice it did not receive; an encoder never writes one)
// is skipped by the decoder, which keeps that region's previous pixels.
//
// Slice payload (independent of every other slice of the frame):
//   the block map, one byte per block of the slice (raster order):
//     bits 0..2 the block's level (0..7), bit 3 the residual flag, bits 4..7 zero;
//   then the coefficient bit stream of the slice's blocks (coefficient_coding.h),
//   padded with one bits to a byte; it ends where the raw size says.
// A residual block codes q - q_ref against the same block of the frame numbered
// one less (which the encoder coded at the same level and alpha); an intra block
// codes q, its DC predicted from the previous intra block *of the slice* (the
// prediction starts from 0 at every slice).  A key frame has no residual block.
//
// A lossless frame (version 4, never a key frame, numbered like a delta frame)
// carries no coefficients: each slice holds a lossless residual for its pixel
// rows (lossless_residual.h): the exact RGBA difference, mod 256, between the
// image the encoder wants shown and the decoder's reconstruction of the
// coefficients it holds.  Its alpha is the reference's.  The exact flag says
// the image shown after this frame equals the encoder's source byte for byte;
// the decoder confirms it with the hash before it reports an exact frame.
//
// Version 3 is version 4 without bits 1 and 2 of the flags.
// Version 1 (32-byte header) and 2 (36-byte header, request echo, one LZ4 block
// per frame, implicit residual decision) are no longer read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace balance {

constexpr uint16_t kStreamVersion = 4;
constexpr uint16_t kOldestStreamVersion = 3;
constexpr size_t kFixedHeaderSize = 32;
constexpr size_t kSliceEntrySize = 12;
// The fixed part; fields below it (frame number at 12) are where they were in v2.
constexpr size_t kHeaderSize = kFixedHeaderSize;
constexpr uint8_t kFlagKey = 0x01;
constexpr uint8_t kFlagLossless = 0x02;
constexpr uint8_t kFlagExact = 0x04;
// Block map byte: level in bits 0..2, the residual flag in bit 3.
constexpr uint8_t kBlockLevelMask = 0x07;
constexpr uint8_t kBlockResidual = 0x08;
// Largest frame side the codec accepts (bounds the decoder's allocations).
constexpr int kMaxDimension = 8192;

struct SliceEntry {
  uint16_t first_row = 0;
  uint16_t rows = 0;
  uint32_t raw_size = 0;
  uint32_t packed_size = 0;  // 0: missing
  bool missing() const { return packed_size == 0; }
};

struct FrameHeader {
  uint16_t version = kStreamVersion;
  uint16_t width = 0, height = 0;
  uint32_t frame_number = 0;
  bool key = false;
  bool lossless = false;
  bool exact = false;
  uint32_t exact_hash = 0;  // exact frames only
  float alpha = 1.0f;
  uint32_t request_echo = 0;
  std::vector<SliceEntry> slices;

  int blocks_x() const { return (width + 7) / 8; }
  int blocks_y() const { return (height + 7) / 8; }
  size_t block_count() const { return static_cast<size_t>(blocks_x()) * blocks_y(); }
  size_t header_size() const { return kFixedHeaderSize + kSliceEntrySize * slices.size(); }
  // Bytes of the LZ4 blocks after the header (the present slices' packed sizes).
  size_t payload_size() const;
  size_t missing_slices() const;
};

// Upper bound of a slice's raw size for `blocks` blocks: the block map plus, per
// coefficient, the longest code the coder writes (2 * 18 - 1 bits for the value,
// the same for its run), rounded up generously.
size_t max_raw_size(size_t blocks);

// Writes h.header_size() bytes.
void write_header(const FrameHeader &h, uint8_t *out);

// Parses and validates the header and slice table of a frame of `size` bytes:
// magic, version, sizes, flags, reserved bytes, alpha, that the slices tile the
// block rows, each present slice's raw size is plausible for its blocks and its
// packed size, each packed size within LZ4_compressBound of its raw size, and
// that the packed sizes add up to the bytes present.  Throws BitstreamError.
FrameHeader parse_header(const uint8_t *data, size_t size);

}  // namespace balance
