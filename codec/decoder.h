// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame decoder: the inverse of encoder.h.  Missing frequencies of the
// sparse levels are zero; the inverse DCT is the AAN float IDCT for every block.
// Output is RGBA, alpha 255.
//
// A delta frame is decoded only on top of the frame numbered one less, of the
// same size; otherwise decode() throws MissingReference and changes nothing.
// Any malformed input throws BitstreamError and drops the reference (the next
// frame must be a key frame).  The output may be partially written when an
// error is thrown.
//
// Slices (frame_header.h) decode independently.  The decoder keeps, per block,
// the quantized coefficients it last showed, their level and alpha, and whether
// they are the encoder's reference ("valid").  A slice marked missing leaves its
// blocks' coefficients as they were (the previous pixels are shown there) and
// makes them invalid; a residual block on an invalid block is parsed but not
// applied (old pixels, still invalid); an intra block makes its block valid.
// Every block is reconstructed into the output, so the output is a full picture
// even when slices are missing.
//
// A lossless frame (frame_header.h) leaves the coefficients as they are: its
// slices replace (or keep) a per-pixel correction of their rows, added mod 256
// to the reconstruction of the last coefficient frame (the "base"); a missing
// lossless slice drops its rows' correction and makes their blocks invalid.
// Any coefficient frame drops every correction.  exact() says the frame just
// decoded is the encoder's source byte for byte: the header says so, no block
// is invalid and the pixels match the header's hash.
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
  // The last decoded frame equals the encoder's source (see above).
  bool exact() const { return exact_; }
  void reset() { has_reference_ = false; }

  // Levels of the coefficients each block holds (raster order).
  const std::vector<uint8_t> &levels() const { return ref_levels_; }
  // Blocks whose pixels are not what the encoder coded for the last frame
  // (missing slices and residuals on them); 0 after a complete decode chain.
  size_t invalid_blocks() const { return invalid_count_; }
  bool block_valid(size_t block) const { return block < valid_.size() && valid_[block] != 0; }

 private:
  void resize(int width, int height);
  // Dequantization multipliers (with the AAN factors and the 1/8) for `alpha`.
  const float *multipliers(float alpha);
  // Reconstructs block b of the current strip from its stored coefficients.
  void reconstruct_stored(size_t b, int bxi);
  void decode_slice(const FrameHeader &h, const SliceEntry &s, const uint8_t *packed, uint8_t *rgba, size_t stride);
  void show_stored_rows(const SliceEntry &s, uint8_t *rgba, size_t stride);
  void decode_lossless(const FrameHeader &h, const uint8_t *data, uint8_t *rgba, size_t stride);
  void decode_lossless_slice(const SliceEntry &s, const uint8_t *packed);

  int width_ = 0, height_ = 0, bx_ = 0, by_ = 0;
  bool has_reference_ = false;
  bool exact_ = false;
  uint32_t ref_number_ = 0;
  size_t invalid_count_ = 0;
  std::vector<uint8_t> ref_levels_;
  std::vector<int16_t> ref_coef_;   // quantized, transposed order (u * 8 + v; fast_dct.h)
  std::vector<float> block_alpha_;  // the alpha ref_coef_ of each block was quantized with
  std::vector<uint8_t> valid_;
  std::vector<uint8_t> raw_;
  std::vector<float> strip_;
  std::vector<uint8_t> base_;             // RGBA of the last coefficient frame (tight rows)
  std::vector<uint8_t> corr_;             // RGBA correction of lossless frames
  std::vector<uint8_t> corrected_;        // per block row: corr_ applies
  std::vector<uint8_t> planes_;           // scratch
  float mult_alpha_[2] = {-1.0f, -1.0f};  // a two-entry cache: the frame's alpha and one other
  float mult_[2][3][64];
  int mult_next_ = 0;
};

}  // namespace balance
