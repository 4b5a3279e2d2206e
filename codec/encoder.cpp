#include "codec/encoder.h"

#include <lz4.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "codec/bit_io.h"
#include "codec/block_levels.h"
#include "codec/coefficient_coding.h"
#include "codec/color.h"
#include "codec/fast_dct.h"
#include "codec/quant_tables.h"
#include "codec/sparse_dct.h"

namespace balance {

Encoder::Encoder(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxDimension || height > kMaxDimension)
    throw std::invalid_argument("frame size " + std::to_string(width) + "x" +
                                std::to_string(height) + " out of range 1.." +
                                std::to_string(kMaxDimension));
  bx_ = (width + 7) / 8;
  by_ = (height + 7) / 8;
  padded_width_ = bx_ * 8;
  coef_.assign(block_count() * 3 * 64, 0.0f);
  levels_.assign(block_count(), kMaxLevel);
  strip_.assign(static_cast<size_t>(3) * padded_width_ * 8, 0.0f);
  SparseDct::get();  // builds (and checks) the level matrices now, not mid-stream
}

void Encoder::analyze(const uint8_t *rgba, size_t stride, const uint8_t *levels) {
  if (rgba == nullptr || stride < static_cast<size_t>(width_) * 4)
    throw std::invalid_argument("bad frame buffer");
  const size_t n_blocks = block_count();
  if (levels)
    for (size_t b = 0; b < n_blocks; ++b) levels_[b] = std::min<uint8_t>(levels[b], kMaxLevel);
  else
    std::fill(levels_.begin(), levels_.end(), kMaxLevel);

  const SparseDct &sparse = SparseDct::get();
  const auto &order = level_pixel_order();
  const int pw = padded_width_;
  float *planes[3] = {strip_.data(), strip_.data() + pw * 8, strip_.data() + 2 * pw * 8};
  for (int byi = 0; byi < by_; ++byi) {
    rgba_to_ycbcr_strip(rgba, stride, width_, height_, byi * 8, pw, planes[0], planes[1], planes[2]);
    for (int bxi = 0; bxi < bx_; ++bxi) {
      const size_t b = static_cast<size_t>(byi) * bx_ + bxi;
      const int level = levels_[b];
      for (int c = 0; c < 3; ++c) {
        const float *origin = planes[c] + bxi * 8;
        float *F = &coef_[(b * 3 + c) * 64];
        if (level >= kFirstFullLevel) {
          forward_dct_8x8(origin, pw, F);
        } else {
          const int n = level_sample_count(level);
          const uint8_t *freq = level_frequencies(level);
          float samples[64], coded[64];
          for (int i = 0; i < n; ++i) samples[i] = origin[(order[i] / 8) * pw + order[i] % 8];
          sparse.forward(level, samples, coded);
          std::fill(F, F + 64, 0.0f);
          for (int k = 0; k < n; ++k) F[freq[k]] = coded[k];
        }
      }
    }
  }
}

const float *Encoder::frequencies(size_t block, int channel) const {
  if (block >= block_count() || channel < 0 || channel > 2) throw std::out_of_range("block or channel");
  return &coef_[(block * 3 + channel) * 64];
}

void Encoder::weighted_frequencies(size_t block, int channel, float *out64) const {
  const float *F = frequencies(block, channel);
  const auto &t = channel == 0 ? kLumaTable : kChromaTable;
  for (int k = 0; k < 64; ++k) out64[k] = F[k] / static_cast<float>(t[k]);
}

size_t Encoder::build(float alpha, bool key, std::vector<uint8_t> &out,
                      std::vector<int16_t> *ref_out) const {
  const QuantSteps steps = quant_steps(alpha);
  float inv[3][64];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 64; ++k) inv[c][k] = 1.0f / steps.channel(c)[k];
  const bool same_alpha = !key && alpha == ref_alpha_;
  const size_t n_blocks = block_count();

  raw_.clear();
  raw_.insert(raw_.end(), levels_.begin(), levels_.end());
  BitWriter w(raw_);
  // Every block writes all 64 entries of its reference (zeros where its level
  // has no frequency), so the storage needs no clearing.
  if (ref_out) ref_out->resize(n_blocks * 3 * 64);
  int32_t pred[3] = {0, 0, 0};
  for (size_t b = 0; b < n_blocks; ++b) {
    const int level = levels_[b];
    const bool residual = same_alpha && ref_levels_[b] == level;
    for (int c = 0; c < 3; ++c) {
      const size_t at = (b * 3 + c) * 64;
      encode_block(w, &coef_[at], inv[c], level, residual ? &ref_coef_[at] : nullptr,
                   ref_out ? &(*ref_out)[at] : nullptr, pred[c]);
    }
  }
  w.flush();
  if (raw_.size() > static_cast<size_t>(LZ4_MAX_INPUT_SIZE)) throw std::length_error("frame too large for LZ4");

  const int raw_size = static_cast<int>(raw_.size());
  const int bound = LZ4_compressBound(raw_size);
  out.resize(kHeaderSize + static_cast<size_t>(bound));
  const int packed = LZ4_compress_default(reinterpret_cast<const char *>(raw_.data()),
                                          reinterpret_cast<char *>(out.data() + kHeaderSize),
                                          raw_size, bound);
  if (packed <= 0) throw std::runtime_error("LZ4 compression failed");
  out.resize(kHeaderSize + static_cast<size_t>(packed));

  FrameHeader h;
  h.width = static_cast<uint16_t>(width_);
  h.height = static_cast<uint16_t>(height_);
  h.frame_number = frame_number_;
  h.request_echo = request_echo_;
  h.key = key;
  h.alpha = alpha;
  h.raw_size = static_cast<uint32_t>(raw_size);
  h.payload_size = static_cast<uint32_t>(packed);
  write_header(h, out.data());
  return out.size();
}

size_t Encoder::compressed_size(float alpha, bool key) const {
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  return build(alpha, key || !has_reference_, probe_, nullptr);
}

EncodedFrameInfo Encoder::emit(float alpha, bool key, std::vector<uint8_t> &out) {
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  key = key || !has_reference_;
  std::vector<int16_t> next_ref;
  next_ref.swap(ref_coef_scratch_);
  EncodedFrameInfo info;
  info.size = build(alpha, key, out, &next_ref);
  info.key = key;
  info.frame_number = frame_number_;
  ref_coef_scratch_.swap(ref_coef_);
  ref_coef_.swap(next_ref);
  ref_levels_ = levels_;
  ref_alpha_ = alpha;
  has_reference_ = true;
  ++frame_number_;
  return info;
}

}  // namespace balance
