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
#include "codec/quant_tables.h"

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
  levels_.assign(n, 0);
  strip_.assign(static_cast<size_t>(3) * bx_ * 8 * 8, 0.0f);
  has_reference_ = false;
}

FrameHeader Decoder::decode(const uint8_t *data, size_t size, uint8_t *rgba, size_t stride) {
  const FrameHeader h = parse_header(data, size);
  if (rgba == nullptr || stride < static_cast<size_t>(h.width) * 4)
    throw std::invalid_argument("output buffer too small");
  if (!h.key) {
    if (!has_reference_)
      throw MissingReference("delta frame " + std::to_string(h.frame_number) +
                             " without a decoded frame before it");
    if (h.frame_number != ref_number_ + 1u)
      throw MissingReference("delta frame " + std::to_string(h.frame_number) +
                             " refers to a frame this decoder did not get (last decoded: " +
                             std::to_string(ref_number_) + ")");
    if (h.width != width_ || h.height != height_)
      throw MissingReference("delta frame of a different size than its reference");
  }
  resize(h.width, h.height);

  // From here on the reference is overwritten in place: it is valid again only
  // if the whole frame decodes.
  has_reference_ = false;
  raw_.resize(h.raw_size);
  const int got = LZ4_decompress_safe(reinterpret_cast<const char *>(data + kHeaderSize),
                                      reinterpret_cast<char *>(raw_.data()),
                                      static_cast<int>(h.payload_size), static_cast<int>(h.raw_size));
  if (got < 0 || static_cast<uint32_t>(got) != h.raw_size) throw BitstreamError("corrupt LZ4 payload");

  const size_t n_blocks = h.block_count();
  for (size_t b = 0; b < n_blocks; ++b) {
    if (raw_[b] > kMaxLevel) throw BitstreamError("block level out of range");
    levels_[b] = raw_[b];
  }
  BitReader reader(raw_.data() + n_blocks, raw_.size() - n_blocks);

  const QuantSteps steps = quant_steps(h.alpha);
  // Dequantization with the AAN factors and the 1/8 folded in, transposed
  // (u * 8 + v) like the coefficients (fast_dct.h: inverse_dct_8x8).
  alignas(32) float mult[3][64];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 64; ++k) mult[c][(k % 8) * 8 + k / 8] = steps.channel(c)[k] * aan_scale()[k] / 8.0f;
  const bool same_alpha = !h.key && h.alpha == ref_alpha_;

  const int pw = bx_ * 8;
  float *planes[3] = {strip_.data(), strip_.data() + pw * 8, strip_.data() + 2 * pw * 8};
  int32_t pred[3] = {0, 0, 0};
  for (int byi = 0; byi < by_; ++byi) {
    for (int bxi = 0; bxi < bx_; ++bxi) {
      const size_t b = static_cast<size_t>(byi) * bx_ + bxi;
      const int level = levels_[b];
      const bool residual = same_alpha && ref_levels_[b] == level;
      for (int c = 0; c < 3; ++c) {
        int16_t *Q = &ref_coef_[(b * 3 + c) * 64];
        if (!decode_block(reader, level, residual, Q, pred[c]))
          throw BitstreamError("corrupt coefficient data in block " + std::to_string(b));
        inverse_dct_8x8(Q, mult[c], planes[c] + bxi * 8, pw);
      }
    }
    ycbcr_strip_to_rgba(planes[0], planes[1], planes[2], pw, width_, height_, byi * 8, rgba, stride);
  }
  if (reader.failed() || (reader.consumed_bits() + 7) / 8 != raw_.size() - n_blocks)
    throw BitstreamError("coefficient data does not end where the payload does");

  ref_levels_.swap(levels_);
  ref_alpha_ = h.alpha;
  ref_number_ = h.frame_number;
  has_reference_ = true;
  return h;
}

}  // namespace balance
