#include "codec/frame_header.h"

#include <lz4.h>

#include <cmath>
#include <cstring>
#include <string>

#include "codec/codec_error.h"
#include "codec/quant_tables.h"

namespace balance {

namespace {
const uint8_t kMagic[4] = {'B', 'L', 'N', 'C'};

void put16(uint8_t *p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint16_t get16(const uint8_t *p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t *p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
}  // namespace

size_t max_raw_size(size_t blocks) { return blocks * (1 + 3 * 64 * 9) + 16; }

void write_header(const FrameHeader &h, uint8_t *out) {
  std::memcpy(out, kMagic, 4);
  put16(out + 4, h.version);
  put16(out + 6, static_cast<uint16_t>(kHeaderSize));
  put16(out + 8, h.width);
  put16(out + 10, h.height);
  put32(out + 12, h.frame_number);
  out[16] = h.key ? kFlagKey : 0;
  out[17] = out[18] = out[19] = 0;
  uint32_t a;
  std::memcpy(&a, &h.alpha, 4);
  put32(out + 20, a);
  put32(out + 24, h.raw_size);
  put32(out + 28, h.payload_size);
  put32(out + 32, h.request_echo);
}

FrameHeader parse_header(const uint8_t *data, size_t size) {
  if (data == nullptr || size < kHeaderSize)
    throw BitstreamError("frame of " + std::to_string(size) + " bytes is shorter than the " +
                         std::to_string(kHeaderSize) + "-byte header");
  if (std::memcmp(data, kMagic, 4) != 0) throw BitstreamError("bad magic (not a balance frame)");
  FrameHeader h;
  h.version = get16(data + 4);
  if (h.version != kStreamVersion)
    throw BitstreamError("unsupported stream version " + std::to_string(h.version) +
                         " (this decoder reads version " + std::to_string(kStreamVersion) + ")");
  if (get16(data + 6) != kHeaderSize) throw BitstreamError("bad header size");
  h.width = get16(data + 8);
  h.height = get16(data + 10);
  if (h.width == 0 || h.height == 0 || h.width > kMaxDimension || h.height > kMaxDimension)
    throw BitstreamError("frame size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                         " out of range");
  h.frame_number = get32(data + 12);
  h.request_echo = get32(data + 32);
  const uint8_t flags = data[16];
  if ((flags & ~kFlagKey) != 0 || data[17] || data[18] || data[19])
    throw BitstreamError("reserved header bits set");
  h.key = (flags & kFlagKey) != 0;
  const uint32_t a = get32(data + 20);
  std::memcpy(&h.alpha, &a, 4);
  if (!std::isfinite(h.alpha) || h.alpha < kAlphaMin || h.alpha > kAlphaMax)
    throw BitstreamError("alpha out of range");
  h.raw_size = get32(data + 24);
  h.payload_size = get32(data + 28);
  if (h.payload_size != size - kHeaderSize)
    throw BitstreamError("payload size " + std::to_string(h.payload_size) + " does not match the " +
                         std::to_string(size - kHeaderSize) + " bytes present");
  // LZ4 expands at most ~255:1, so raw_size is bounded by the bytes present too:
  // the decoder never allocates much more than its input justifies.
  if (h.raw_size < h.block_count() || h.raw_size > max_raw_size(h.block_count()) ||
      h.raw_size > LZ4_MAX_INPUT_SIZE || h.raw_size > 255ull * h.payload_size + 64)
    throw BitstreamError("implausible raw payload size");
  if (h.payload_size > static_cast<uint32_t>(LZ4_compressBound(static_cast<int>(h.raw_size))))
    throw BitstreamError("payload larger than LZ4 can produce for its raw size");
  return h;
}

}  // namespace balance
