// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame encoder: RGBA in, one bitstream frame (frame_header.h) out.
//
// Per 8x8 block and channel (Y, Cb, Cr at full resolution, 4:4:4):
//   levels >= 5: fast AAN DCT of all 64 pixels (fast_dct.h);
//   levels 0..4: sparse DCT of the level's samples (sparse_dct.h);
//   quantize  q_k = round(F_k / Q_k(alpha))  (quant_tables.h);
//   residual: if the previous emitted frame coded this block at the same level
//   with the same alpha, the values coded are q - q_prev; otherwise (and always
//   in key frames) q itself, the DC predicted from the previous intra block;
//   coefficient_coding.h, then LZ4 per slice (block map + bits).
//
// Slices (frame_header.h): the frame is cut into slices of whole block rows,
// each independently decodable.  The encoder picks a fixed number of rows per
// frame: set_slice_rows(), or (the default) as many rows as make about
// slice_bytes() of output, estimated from the bytes per intra and per residual
// block of the frames before (a function of the state only, so that
// compressed_size() and emit() agree).
//
// Lossless frames (frame_header.h): emit_lossless() codes what still differs
// between a target image and the decoder's reconstruction of the reference
// (mirrored with reconstruct.h), as many block rows per frame as a byte budget
// allows, until the decoder's image equals the target; then it marks the frame
// exact, and further calls cost a header and one kept slice.
//
// Use: analyze() a frame once, then compressed_size() for any number of alphas
// (no state change; the controller's size probe), and emit() once, which makes
// the emitted quantized coefficients the reference of the next frame.  encode()
// does analyze + emit.  Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/frame_header.h"

namespace balance {

struct EncodedFrameInfo {
  bool key = false;
  bool lossless = false;
  bool exact = false;       // lossless: the decoder's image equals the target after it
  size_t rows_coded = 0;    // lossless: block rows whose residual it carries
  size_t rows_pending = 0;  // lossless: block rows still differing after it
  uint32_t frame_number = 0;
  size_t size = 0;  // bytes, header included
};

class Encoder {
 public:
  // Throws std::invalid_argument for sizes outside 1..kMaxDimension.
  Encoder(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int blocks_x() const { return bx_; }
  int blocks_y() const { return by_; }
  size_t block_count() const { return static_cast<size_t>(bx_) * by_; }

  // Transforms a frame.  `levels` holds block_count() levels (raster order,
  // values above 7 are treated as 7) or is null: every block at full level.
  // Pixels a block's level does not sample are not read.
  void analyze(const uint8_t *rgba, size_t stride, const uint8_t *levels);
  // Transforms only the blocks whose flag in `changed` (block_count() bytes,
  // 1 = changed) is set, at their levels in `levels` (null: full level); every
  // other block keeps the coefficients and level of the analysis before.  The
  // result equals analyze() of the frame when only the flagged blocks' pixels
  // or levels changed since -- how a progressive frame grows: the cost follows
  // the refined blocks, not the frame size.  Throws std::invalid_argument for
  // a null `changed`.
  // With `luma_only`, the flagged blocks' chroma is left for complete_analysis():
  // a controller that reads the luma of every refined block each iteration (its
  // error signal) and sizes or emits the frame only every few iterations does
  // the chroma of a block once, not at every level it passes.
  void analyze_changed(const uint8_t *rgba, size_t stride, const uint8_t *levels, const uint8_t *changed,
                       bool luma_only = false);
  // Transforms the chroma left out by luma-only analyses, from `rgba`, which
  // must hold those blocks' current pixels (a progressive frame's latest image
  // does).  compressed_size() and emit() throw std::logic_error until then.
  void complete_analysis(const uint8_t *rgba, size_t stride);
  bool analysis_complete() const { return !chroma_pending_; }

  // The orthonormal DCT coefficients F of the analysed frame, block b, channel c,
  // natural order (v * 8 + u); frequencies the block's level lacks are 0.
  const float *frequencies(size_t block, int channel) const;
  // The same weighted by the Annex K table: W_k = F_k / T_k (alpha-free; the
  // coded value is about round(W_k / alpha)).
  void weighted_frequencies(size_t block, int channel, float *out64) const;
  int block_level(size_t block) const { return levels_[block]; }

  // Bytes emit(alpha, key) would produce now, header included.  The frame
  // built for it is kept: an emit at the same alpha and key with no analysis
  // in between sends it instead of building it again (a controller's final
  // size check is at the alpha it then sends).
  size_t compressed_size(float alpha, bool key) const;
  // An estimate of compressed_size() from every `step`-th slice only (the
  // header exact, the slices' bytes scaled by slices / coded slices): slices
  // are coded independently, so this is the size of an evenly spaced sample of
  // the frame's rows.  step <= 1, or fewer than 2 step slices: exact.
  size_t estimated_size(float alpha, bool key, int step) const;

  // Emits the analysed frame.  A delta frame is only possible with a reference;
  // without one (first frame, after reset() or a size change) the frame is key.
  // alpha is clamped to [kAlphaMin, kAlphaMax].
  EncodedFrameInfo emit(float alpha, bool key, std::vector<uint8_t> &out);

  EncodedFrameInfo encode(const uint8_t *rgba, size_t stride, const uint8_t *levels, float alpha, bool key,
                          std::vector<uint8_t> &out) {
    analyze(rgba, stride, levels);
    return emit(alpha, key, out);
  }

  // A lossless frame towards `target` (RGBA, width x height): the block rows
  // whose pixels at the decoder differ from it, in row order from where the
  // last lossless frame stopped, as many as fit `max_bytes` (at least one);
  // each row coded without prediction (kNone, the smallest measured).  Exact (and a
  // header plus one slice when nothing differs) once no row differs.  Needs a
  // reference (throws std::logic_error); changes neither the reference's
  // coefficients nor the analysis.  Per predictor (LosslessMode), how many
  // rows it won: lossless_mode_counts().
  EncodedFrameInfo emit_lossless(const uint8_t *target, size_t stride, size_t max_bytes, std::vector<uint8_t> &out);
  // The reference was coded with every block at full level.
  bool reference_full_level() const;
  const size_t *lossless_mode_counts() const { return mode_wins_; }

  // Written into the header of every frame emitted from now on (0 = none).
  void set_request_echo(uint32_t echo) { request_echo_ = echo; }

  // Block rows per slice; 0 (default): chosen from slice_bytes().
  void set_slice_rows(int rows) {
    if ((rows < 0 ? 0 : rows) != slice_rows_) kept_valid_ = false;
    slice_rows_ = rows < 0 ? 0 : rows;
  }
  // Target bytes per slice when the rows are chosen automatically (default
  // kDefaultSliceBytes: about two slices to an RTP packet at the usual MTU of
  // 1400, which packs whole slices; larger targets leave packets half empty
  // when the next slice does not fit, smaller ones cost table entries and LZ4
  // restarts); 0: one slice per frame.
  void set_slice_bytes(size_t bytes) {
    if (bytes != slice_bytes_) kept_valid_ = false;
    slice_bytes_ = bytes;
  }
  size_t slice_bytes() const { return slice_bytes_; }
  static constexpr size_t kDefaultSliceBytes = 600;

  bool has_reference() const { return has_reference_; }
  void reset() {
    has_reference_ = false;
    kept_valid_ = false;
  }

 private:
  // Transforms channels [c0, c1) of the flagged blocks (all when changed is null).
  void analyze_blocks(const uint8_t *rgba, size_t stride, const uint8_t *levels, const uint8_t *changed, int c0,
                      int c1);
  void require_complete() const;
  // Builds the frame into `out`; writes the new reference into `ref_out` if set.
  size_t build(float alpha, bool key, std::vector<uint8_t> &out, std::vector<int16_t> *ref_out, int slice_step = 1,
               FrameHeader *header = nullptr) const;
  // Codes block b as a residual (same level and alpha as in the reference)?
  bool residual_block(size_t b, bool same_alpha) const;
  std::vector<SliceEntry> plan_slices(bool same_alpha) const;
  void update_block_size_estimates(size_t intra, size_t residual, size_t bytes);
  // Codes block row r's residual against base_ into `out` (LZ4 of mode + errors).
  size_t code_lossless_row(const uint8_t *target, size_t stride, int r, std::vector<uint8_t> &packed,
                           uint32_t &raw_size);

  int width_, height_, bx_, by_, padded_width_;
  std::vector<float> coef_;            // block_count * 3 * 64, natural order
  std::vector<uint8_t> levels_;        // of the analysed frame
  std::vector<uint8_t> chroma_stale_;  // per block: chroma not yet transformed at its level
  bool chroma_pending_ = false;
  std::vector<float> strip_;  // 3 * padded_width * 8

  // Reference: the last emitted frame.
  bool has_reference_ = false;
  float ref_alpha_ = 0.0f;
  uint32_t frame_number_ = 0;
  uint32_t request_echo_ = 0;
  std::vector<uint8_t> ref_levels_;
  std::vector<int16_t> ref_coef_;          // quantized, natural order
  std::vector<int16_t> ref_coef_scratch_;  // the previous reference's storage, reused

  // Slicing.  Start values of the estimates: about what a smooth frame at
  // quality 75 costs per intra block, and a moving one per residual block.
  int slice_rows_ = 0;
  size_t slice_bytes_ = kDefaultSliceBytes;
  double intra_block_bytes_ = 6.0, residual_block_bytes_ = 1.0;

  // Lossless mirror of the decoder: base_ the reconstruction of the
  // reference (valid until the next emit()), corr_ the correction the decoder
  // holds per block row (row_corrected_), mode_wins_ the predictor statistics.
  bool base_valid_ = false;
  std::vector<uint8_t> base_, corr_, row_corrected_;
  int lossless_cursor_ = 0;
  size_t mode_wins_[4] = {0, 0, 0, 0};
  std::vector<uint8_t> planes_, errors_;

  mutable std::vector<uint8_t> raw_;    // scratch payload
  mutable std::vector<uint8_t> probe_;  // scratch output of compressed_size

  // compressed_size()'s last frame, for emit(): valid until the analysis, the
  // reference or the slicing changes (or a size estimate reuses probe_).
  mutable bool kept_valid_ = false;
  mutable float kept_alpha_ = 0.0f;
  mutable bool kept_key_ = false;
  mutable FrameHeader kept_header_;
  mutable std::vector<int16_t> kept_ref_;
};

}  // namespace balance
