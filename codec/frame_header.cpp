// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/frame_header.h"

#include <lz4.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec/byte_reader.h"
#include "codec/byte_writer.h"
#include "codec/codec_error.h"
#include "codec/lossless_residual.h"
#include "codec/quant_tables.h"

namespace balance {

namespace {
const uint8_t kMagic[4] = {'B', 'L', 'N', 'C'};

// A present slice of `blocks` blocks: raw size plausible for its blocks and for
// its packed size (LZ4 expands at most ~255:1, so the decoder never allocates
// much more than its input justifies), packed size within LZ4's bound.
void check_slice_sizes(const SliceEntry &s, size_t blocks, size_t index, size_t lossless_bytes) {
  const std::string which = "slice " + std::to_string(index);
  if (s.missing()) {
    if (s.raw_size != 0) throw BitstreamError(which + ": missing (packed size 0) but raw size set");
    return;
  }
  if (lossless_bytes != 0) {
    // A lossless slice: one mode byte, then nothing (unchanged) or the residual.
    if (s.raw_size != 1 && s.raw_size != 1 + lossless_bytes)
      throw BitstreamError(which + ": lossless slice of raw size " + std::to_string(s.raw_size));
  } else if (s.raw_size < blocks || s.raw_size > max_raw_size(blocks) || s.raw_size > LZ4_MAX_INPUT_SIZE ||
             s.raw_size > 255ull * s.packed_size + 64) {
    throw BitstreamError(which + ": implausible raw size " + std::to_string(s.raw_size));
  }
  if (lossless_bytes != 0 && (s.raw_size > LZ4_MAX_INPUT_SIZE || s.raw_size > 255ull * s.packed_size + 64))
    throw BitstreamError(which + ": implausible raw size " + std::to_string(s.raw_size));
  if (s.packed_size > static_cast<uint32_t>(LZ4_compressBound(static_cast<int>(s.raw_size))))
    throw BitstreamError(which + ": packed size larger than LZ4 can produce for its raw size");
}
}  // namespace

size_t max_raw_size(size_t blocks) { return blocks * (1 + 3 * 64 * 9) + 16; }

size_t FrameHeader::payload_size() const {
  size_t n = 0;
  for (const SliceEntry &s : slices) n += s.packed_size;
  return n;
}

size_t FrameHeader::missing_slices() const {
  size_t n = 0;
  for (const SliceEntry &s : slices) n += s.missing() ? 1 : 0;
  return n;
}

void write_header(const FrameHeader &h, uint8_t *out) {
  std::memcpy(out, kMagic, 4);
  put_u16le(out + 4, h.version);
  put_u16le(out + 6, static_cast<uint16_t>(h.header_size()));
  put_u16le(out + 8, h.width);
  put_u16le(out + 10, h.height);
  put_u32le(out + 12, h.frame_number);
  out[16] =
      static_cast<uint8_t>((h.key ? kFlagKey : 0) | (h.lossless ? kFlagLossless : 0) | (h.exact ? kFlagExact : 0));
  out[17] = 0;
  put_u16le(out + 18, static_cast<uint16_t>(h.slices.size()));
  uint32_t a;
  std::memcpy(&a, &h.alpha, 4);
  put_u32le(out + 20, a);
  put_u32le(out + 24, h.request_echo);
  put_u32le(out + 28, h.exact ? h.exact_hash : 0);
  uint8_t *e = out + kFixedHeaderSize;
  for (const SliceEntry &s : h.slices) {
    put_u16le(e, s.first_row);
    put_u16le(e + 2, s.rows);
    put_u32le(e + 4, s.raw_size);
    put_u32le(e + 8, s.packed_size);
    e += kSliceEntrySize;
  }
}

FrameHeader parse_header(const uint8_t *data, size_t size) {
  ByteReader r(data, size);
  if (std::memcmp(r.bytes(4, "magic"), kMagic, 4) != 0) throw BitstreamError("bad magic (not a balance frame)");
  FrameHeader h;
  h.version = r.u16le("version");
  if (h.version < kOldestStreamVersion || h.version > kStreamVersion)
    throw BitstreamError("unsupported stream version " + std::to_string(h.version) + " (this decoder reads version " +
                         std::to_string(kStreamVersion) + ")");
  const uint16_t header_size = r.u16le("header size");
  h.width = r.u16le("width");
  h.height = r.u16le("height");
  if (h.width == 0 || h.height == 0 || h.width > kMaxDimension || h.height > kMaxDimension)
    throw BitstreamError("frame size " + std::to_string(h.width) + "x" + std::to_string(h.height) + " out of range");
  h.frame_number = r.u32le("frame number");
  const uint8_t flags = r.u8("flags");
  const uint8_t known = h.version >= 4 ? (kFlagKey | kFlagLossless | kFlagExact) : kFlagKey;
  if ((flags & ~known) != 0 || r.u8("reserved byte") != 0) throw BitstreamError("reserved header bits set");
  h.key = (flags & kFlagKey) != 0;
  h.lossless = (flags & kFlagLossless) != 0;
  h.exact = (flags & kFlagExact) != 0;
  if (h.key && h.lossless) throw BitstreamError("a lossless frame cannot be a key frame");
  if (h.exact && !h.lossless) throw BitstreamError("exact flag on a frame that is not lossless");
  const uint16_t count = r.u16le("slice count");
  const int rows_total = h.blocks_y();
  if (count < 1 || count > rows_total)
    throw BitstreamError("slice count " + std::to_string(count) + " not in 1.." + std::to_string(rows_total));
  if (header_size != kFixedHeaderSize + kSliceEntrySize * count)
    throw BitstreamError("header size " + std::to_string(header_size) + " does not match " + std::to_string(count) +
                         " slices");
  h.alpha = r.f32le("alpha");
  if (!std::isfinite(h.alpha) || h.alpha < kAlphaMin || h.alpha > kAlphaMax) throw BitstreamError("alpha out of range");
  h.request_echo = r.u32le("request echo");
  h.exact_hash = r.u32le("exact hash");
  if (!h.exact && h.exact_hash != 0) throw BitstreamError("reserved header bits set");

  h.slices.resize(count);
  unsigned next_row = 0;
  uint64_t packed_total = 0;
  for (size_t i = 0; i < count; ++i) {
    SliceEntry &s = h.slices[i];
    s.first_row = r.u16le("slice first row");
    s.rows = r.u16le("slice rows");
    s.raw_size = r.u32le("slice raw size");
    s.packed_size = r.u32le("slice packed size");
    if (s.first_row != next_row || s.rows == 0 || s.first_row + s.rows > rows_total)
      throw BitstreamError("slice " + std::to_string(i) + " (rows " + std::to_string(s.first_row) + "+" +
                           std::to_string(s.rows) + ") does not continue the tiling of " + std::to_string(rows_total) +
                           " block rows at row " + std::to_string(next_row));
    next_row = s.first_row + s.rows;
    const size_t lossless_bytes =
        h.lossless ? lossless_residual_bytes(h.width, std::min<int>(h.height - s.first_row * 8, s.rows * 8)) : 0;
    check_slice_sizes(s, static_cast<size_t>(s.rows) * h.blocks_x(), i, lossless_bytes);
    packed_total += s.packed_size;
  }
  if (next_row != static_cast<unsigned>(rows_total))
    throw BitstreamError("slices end at block row " + std::to_string(next_row) + " of " + std::to_string(rows_total));
  if (packed_total != r.remaining())
    throw BitstreamError("slice sizes add up to " + std::to_string(packed_total) + " bytes, " +
                         std::to_string(r.remaining()) + " present after the header");
  return h;
}

}  // namespace balance
