// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the decoder's bitstream parser (frame_header.cpp with its
// slice table, byte_reader.h, coefficient_coding.h, decoder.cpp with missing
// slices and invalid blocks, lossless frames and their residual modes).  The input is one frame, or two frames
// (a little-endian uint16 length of the first, then both) so that mutations
// also reach the delta-frame path against a reference.  Any exception the codec
// declares is a correct rejection; a crash, leak, hang or sanitizer report is a
// finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "codec/decoder.h"
#include "codec/frame_header.h"

namespace {
// Keeps each execution cheap: frames above a megapixel are valid but slow.
constexpr size_t kMaxPixels = 1u << 20;

void decode_one(balance::Decoder &dec, const uint8_t *data, size_t size) {
  try {
    const balance::FrameHeader h = balance::parse_header(data, size);
    const size_t pixels = static_cast<size_t>(h.width) * h.height;
    if (pixels > kMaxPixels) return;
    std::vector<uint8_t> out(pixels * 4);
    dec.decode(data, size, out.data(), static_cast<size_t>(h.width) * 4);
  } catch (const std::runtime_error &) {
    // BitstreamError, MissingReference: rejected as it should be.
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  balance::Decoder dec;
  if (size >= 2) {
    const size_t first = static_cast<size_t>(data[0]) | (static_cast<size_t>(data[1]) << 8);
    if (first > 0 && first <= size - 2) {
      decode_one(dec, data + 2, first);
      decode_one(dec, data + 2 + first, size - 2 - first);
      return 0;
    }
  }
  decode_one(dec, data, size);
  return 0;
}
