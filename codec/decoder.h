// The frame decoder: the inverse of encoder.h.  Missing frequencies of the
// sparse levels are zero; the inverse DCT is the AAN float IDCT for every block.
// Output is RGBA, alpha 255.
//
// A delta frame is decoded only on top of the frame numbered one less, decoded
// completely and of the same size; otherwise decode() throws MissingReference
// and changes nothing.  Any malformed input throws BitstreamError and drops the
// reference (the next frame must be a key frame).  The output may be partially
// written when an error is thrown.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/frame_header.h"

namespace balance {

class Decoder {
 public:
  // Decodes `size` bytes into `rgba` (stride >= width * 4 bytes, height rows, the
  // size the header states: check it with parse_header() first).
  FrameHeader decode(const uint8_t *data, size_t size, uint8_t *rgba, size_t stride);

  bool has_reference() const { return has_reference_; }
  void reset() { has_reference_ = false; }

  // Levels of the last decoded frame (raster order).
  const std::vector<uint8_t> &levels() const { return ref_levels_; }

 private:
  void resize(int width, int height);

  int width_ = 0, height_ = 0, bx_ = 0, by_ = 0;
  bool has_reference_ = false;
  uint32_t ref_number_ = 0;
  float ref_alpha_ = 0.0f;
  std::vector<uint8_t> ref_levels_;
  std::vector<int16_t> ref_coef_;  // quantized, transposed order (u * 8 + v; fast_dct.h)
  std::vector<uint8_t> raw_;
  std::vector<uint8_t> levels_;
  std::vector<float> strip_;
};

}  // namespace balance
