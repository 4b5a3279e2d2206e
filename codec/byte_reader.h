// SPDX-License-Identifier: LGPL-2.1-or-later
// Bounds-checked little-endian reading of a byte buffer, in the manner of
// GStreamer's GstByteReader (the codec library has no GStreamer types): every
// read checks the bytes left first and throws BitstreamError instead of reading
// past the end, so a parser written with it cannot overrun its input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "codec/codec_error.h"

namespace balance {

class ByteReader {
 public:
  ByteReader(const uint8_t *data, size_t size) : data_(data), size_(data ? size : 0) {}

  size_t pos() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }

  uint8_t u8(const char *what) { return *take(1, what); }
  uint16_t u16le(const char *what) {
    const uint8_t *p = take(2, what);
    return static_cast<uint16_t>(p[0] | (p[1] << 8));
  }
  uint32_t u32le(const char *what) {
    const uint8_t *p = take(4, what);
    return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
           (static_cast<uint32_t>(p[3]) << 24);
  }
  float f32le(const char *what) {
    const uint32_t u = u32le(what);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  const uint8_t *bytes(size_t n, const char *what) { return take(n, what); }

 private:
  const uint8_t *take(size_t n, const char *what) {
    if (n > remaining())
      throw BitstreamError(std::string("truncated frame: no room for the ") + what + " (" + std::to_string(n) +
                           " bytes at offset " + std::to_string(pos_) + ", " + std::to_string(size_) + " present)");
    const uint8_t *p = data_ + pos_;
    pos_ += n;
    return p;
  }

  const uint8_t *data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace balance
