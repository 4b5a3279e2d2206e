// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/decoder.h"

#include <lz4.h>

#include <algorithm>
#include <string>

#include "codec/bit_io.h"
#include "codec/block_levels.h"
#include "codec/codec_error.h"
#include "codec/coefficient_coding.h"
#include "codec/color.h"
#include "codec/fast_dct.h"
#include "codec/lossless_residual.h"
#include "codec/quant_tables.h"
#include "codec/reconstruct.h"

namespace balance {

void Decoder::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  bx_ = (width + 7) / 8;
  by_ = (height + 7) / 8;
  const size_t n = static_cast<size_t>(bx_) * by_;
  ref_coef_.assign(n * 3 * 64, 0);
  ref_levels_.assign(n, 0);
  block_alpha_.assign(n, 1.0f);
  valid_.assign(n, 0);
  strip_.assign(static_cast<size_t>(3) * bx_ * 8 * 8, 0.0f);
  base_.assign(static_cast<size_t>(width) * height * 4, 0);
  corr_.assign(static_cast<size_t>(width) * height * 4, 0);
  corrected_.assign(by_, 0);
  has_reference_ = false;
}

const float *Decoder::multipliers(float alpha) {
  for (int i = 0; i < 2; ++i)
    if (mult_alpha_[i] == alpha) return &mult_[i][0][0];
  const int i = mult_next_;
  mult_next_ ^= 1;
  dequant_multipliers(alpha, &mult_[i][0][0]);  // shared with the encoder's mirror (reconstruct.h)
  mult_alpha_[i] = alpha;
  return &mult_[i][0][0];
}

void Decoder::reconstruct_stored(size_t b, int bxi) {
  const int pw = bx_ * 8;
  const float *mult = multipliers(block_alpha_[b]);
  for (int c = 0; c < 3; ++c)
    inverse_dct_8x8(&ref_coef_[(b * 3 + c) * 64], mult + c * 64, strip_.data() + c * pw * 8 + bxi * 8, pw);
}

void Decoder::show_stored_rows(const SliceEntry &s, uint8_t *rgba, size_t stride) {
  const int pw = bx_ * 8;
  const float *planes[3] = {strip_.data(), strip_.data() + pw * 8, strip_.data() + 2 * pw * 8};
  for (int byi = s.first_row; byi < s.first_row + s.rows; ++byi) {
    for (int bxi = 0; bxi < bx_; ++bxi) {
      const size_t b = static_cast<size_t>(byi) * bx_ + bxi;
      valid_[b] = 0;
      reconstruct_stored(b, bxi);
    }
    ycbcr_strip_to_rgba(planes[0], planes[1], planes[2], pw, width_, height_, byi * 8, rgba, stride);
  }
}

void Decoder::decode_slice(const FrameHeader &h, const SliceEntry &s, const uint8_t *packed, uint8_t *rgba,
                           size_t stride) {
  raw_.resize(s.raw_size);
  const int got = LZ4_decompress_safe(reinterpret_cast<const char *>(packed), reinterpret_cast<char *>(raw_.data()),
                                      static_cast<int>(s.packed_size), static_cast<int>(s.raw_size));
  if (got < 0 || static_cast<uint32_t>(got) != s.raw_size) throw BitstreamError("corrupt LZ4 payload");

  const size_t b_begin = static_cast<size_t>(s.first_row) * bx_;
  const size_t n_blocks = static_cast<size_t>(s.rows) * bx_;
  for (size_t i = 0; i < n_blocks; ++i) {
    const uint8_t m = raw_[i];
    if ((m & ~(kBlockLevelMask | kBlockResidual)) != 0) throw BitstreamError("reserved bits set in the block map");
    if (h.key && (m & kBlockResidual)) throw BitstreamError("residual block in a key frame");
  }
  BitReader reader(raw_.data() + n_blocks, raw_.size() - n_blocks);
  const float *mult = multipliers(h.alpha);
  const int pw = bx_ * 8;
  float *planes[3] = {strip_.data(), strip_.data() + pw * 8, strip_.data() + 2 * pw * 8};
  int32_t pred[3] = {0, 0, 0};  // intra DC prediction starts afresh in every slice
  for (int byi = s.first_row; byi < s.first_row + s.rows; ++byi) {
    for (int bxi = 0; bxi < bx_; ++bxi) {
      const size_t b = static_cast<size_t>(byi) * bx_ + bxi;
      const uint8_t map = raw_[b - b_begin];
      const int level = map & kBlockLevelMask;
      const bool residual = (map & kBlockResidual) != 0;
      // A residual on a block whose coefficients are not the encoder's reference
      // (a slice was lost): parsed, not applied; the block shows its old pixels.
      const bool stale = residual && !valid_[b];
      if (residual && !stale && (ref_levels_[b] != level || block_alpha_[b] != h.alpha))
        throw BitstreamError("residual block " + std::to_string(b) + " against a reference of another level or alpha");
      for (int c = 0; c < 3; ++c) {
        int16_t *Q = &ref_coef_[(b * 3 + c) * 64];
        const bool ok = stale ? skip_block(reader, level) : decode_block(reader, level, residual, Q, pred[c]);
        if (!ok) throw BitstreamError("corrupt coefficient data in block " + std::to_string(b));
        if (!stale) inverse_dct_8x8(Q, mult + c * 64, planes[c] + bxi * 8, pw);
      }
      if (stale) {
        reconstruct_stored(b, bxi);
        mult = multipliers(h.alpha);  // the two-entry cache may have dropped the frame's alpha
      } else {
        ref_levels_[b] = static_cast<uint8_t>(level);
        block_alpha_[b] = h.alpha;
        valid_[b] = 1;
      }
    }
    ycbcr_strip_to_rgba(planes[0], planes[1], planes[2], pw, width_, height_, byi * 8, rgba, stride);
  }
  if (reader.failed() || (reader.consumed_bits() + 7) / 8 != raw_.size() - n_blocks)
    throw BitstreamError("coefficient data does not end where the slice does");
}

// A lossless slice (frame_header.h, lossless_residual.h): its rows' correction
// replaced (or kept: kUnchanged), then shown as base + correction.
void Decoder::decode_lossless_slice(const SliceEntry &s, const uint8_t *packed) {
  raw_.resize(s.raw_size);
  const int got = LZ4_decompress_safe(reinterpret_cast<const char *>(packed), reinterpret_cast<char *>(raw_.data()),
                                      static_cast<int>(s.packed_size), static_cast<int>(s.raw_size));
  if (got < 0 || static_cast<uint32_t>(got) != s.raw_size) throw BitstreamError("corrupt LZ4 payload");
  const uint8_t mode = raw_[0];
  if (mode >= kLosslessModeCount) throw BitstreamError("unknown lossless residual mode " + std::to_string(mode));
  const bool unchanged = mode == static_cast<uint8_t>(LosslessMode::kUnchanged);
  if (unchanged != (s.raw_size == 1)) throw BitstreamError("lossless slice size does not match its mode");
  if (unchanged) return;
  const int y0 = s.first_row * 8, rows = std::min(height_ - y0, s.rows * 8);
  const size_t n = lossless_residual_bytes(width_, rows);
  planes_.resize(n);
  lossless_unpredict(static_cast<LosslessMode>(mode), raw_.data() + 1, width_, rows, planes_.data());
  // Stored interleaved (RGBA per pixel) like the picture, for the output.
  const size_t plane = static_cast<size_t>(width_) * rows;
  uint8_t *c = corr_.data() + static_cast<size_t>(y0) * width_ * 4;
  for (size_t i = 0; i < plane; ++i)
    for (int ch = 0; ch < 4; ++ch) c[i * 4 + ch] = planes_[ch * plane + i];
  for (int r = s.first_row; r < s.first_row + s.rows; ++r) corrected_[r] = 1;
}

void Decoder::decode_lossless(const FrameHeader &h, const uint8_t *data, uint8_t *rgba, size_t stride) {
  const uint8_t *packed = data + h.header_size();
  for (const SliceEntry &s : h.slices) {
    if (s.missing()) {
      // Lost: those rows are not what the encoder believes they are.
      for (int r = s.first_row; r < s.first_row + s.rows; ++r) {
        corrected_[r] = 0;
        for (int bxi = 0; bxi < bx_; ++bxi) valid_[static_cast<size_t>(r) * bx_ + bxi] = 0;
      }
      continue;
    }
    decode_lossless_slice(s, packed);
    packed += s.packed_size;
  }
  for (int y = 0; y < height_; ++y) {
    const uint8_t *b = base_.data() + static_cast<size_t>(y) * width_ * 4;
    uint8_t *o = rgba + y * stride;
    if (!corrected_[y / 8]) {
      std::copy(b, b + static_cast<size_t>(width_) * 4, o);
      continue;
    }
    const uint8_t *c = corr_.data() + static_cast<size_t>(y) * width_ * 4;
    for (int i = 0; i < width_ * 4; ++i) o[i] = static_cast<uint8_t>(b[i] + c[i]);
  }
}

FrameHeader Decoder::decode(const uint8_t *data, size_t size, uint8_t *rgba, size_t stride) {
  const FrameHeader h = parse_header(data, size);
  if (rgba == nullptr || stride < static_cast<size_t>(h.width) * 4)
    throw std::invalid_argument("output buffer too small");
  if (!h.key) {
    if (!has_reference_)
      throw MissingReference("delta frame " + std::to_string(h.frame_number) + " without a decoded frame before it");
    if (h.frame_number != ref_number_ + 1u)
      throw MissingReference(
          "delta frame " + std::to_string(h.frame_number) +
          " refers to a frame this decoder did not get (last decoded: " + std::to_string(ref_number_) + ")");
    if (h.width != width_ || h.height != height_)
      throw MissingReference("delta frame of a different size than its reference");
  }
  resize(h.width, h.height);

  // From here on the reference is overwritten in place: it is valid again only
  // if the whole frame decodes.
  has_reference_ = false;
  exact_ = false;
  if (h.lossless) {
    decode_lossless(h, data, rgba, stride);
  } else {
    const uint8_t *packed = data + h.header_size();
    for (const SliceEntry &s : h.slices) {
      if (s.missing()) {
        show_stored_rows(s, rgba, stride);
        continue;
      }
      decode_slice(h, s, packed, rgba, stride);
      packed += s.packed_size;
    }
    // The base of lossless frames: these pixels, without correction.
    for (int y = 0; y < height_; ++y)
      std::copy(rgba + y * stride, rgba + y * stride + static_cast<size_t>(width_) * 4,
                base_.data() + static_cast<size_t>(y) * width_ * 4);
    std::fill(corrected_.begin(), corrected_.end(), 0);
  }
  invalid_count_ = static_cast<size_t>(std::count(valid_.begin(), valid_.end(), 0));
  // Exact only when every block is what the encoder coded and the pixels hash
  // to the encoder's source: never on a frame that differs from it.
  exact_ = h.exact && invalid_count_ == 0 && image_hash(rgba, stride, width_, height_) == h.exact_hash;
  ref_number_ = h.frame_number;
  has_reference_ = true;
  return h;
}

}  // namespace balance
