// SPDX-License-Identifier: LGPL-2.1-or-later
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
#include "codec/lossless_residual.h"
#include "codec/quant_tables.h"
#include "codec/reconstruct.h"
#include "codec/sparse_dct.h"

namespace balance {

Encoder::Encoder(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxDimension || height > kMaxDimension)
    throw std::invalid_argument("frame size " + std::to_string(width) + "x" + std::to_string(height) +
                                " out of range 1.." + std::to_string(kMaxDimension));
  bx_ = (width + 7) / 8;
  by_ = (height + 7) / 8;
  padded_width_ = bx_ * 8;
  coef_.assign(block_count() * 3 * 64, 0.0f);
  // The reference's three buffers (the current one, the previous one's
  // storage, a probe's) trade places in emit() and are never reallocated in
  // a stream, so all three are made here.  Made on demand, the first frames
  // paid for them within their time budget: 3.7 MB each at 1024x600, a
  // 9-10 ms first exact size probe in each of a session's first three frames
  // against 1 ms after (page faults on a VM), 3 of the 4 frames of an
  // eval-bench pose set.
  ref_coef_.assign(block_count() * 3 * 64, 0);
  ref_coef_scratch_.assign(block_count() * 3 * 64, 0);
  kept_ref_.assign(block_count() * 3 * 64, 0);
  levels_.assign(block_count(), kMaxLevel);
  chroma_stale_.assign(block_count(), 0);
  strip_.assign(static_cast<size_t>(3) * padded_width_ * 8, 0.0f);
  SparseDct::get();  // builds (and checks) the level matrices now, not mid-stream
}

void Encoder::analyze(const uint8_t *rgba, size_t stride, const uint8_t *levels) {
  analyze_blocks(rgba, stride, levels, nullptr, 0, 3);
  std::fill(chroma_stale_.begin(), chroma_stale_.end(), 0);
  chroma_pending_ = false;
}

void Encoder::analyze_changed(const uint8_t *rgba, size_t stride, const uint8_t *levels, const uint8_t *changed,
                              bool luma_only) {
  if (changed == nullptr) throw std::invalid_argument("analyze_changed: no change flags");
  if (!luma_only) {
    analyze_blocks(rgba, stride, levels, changed, 0, 3);
    for (size_t b = 0; b < block_count(); ++b)
      if (changed[b]) chroma_stale_[b] = 0;
    chroma_pending_ = std::find(chroma_stale_.begin(), chroma_stale_.end(), 1) != chroma_stale_.end();
    return;
  }
  analyze_blocks(rgba, stride, levels, changed, 0, 1);
  for (size_t b = 0; b < block_count(); ++b)
    if (changed[b]) chroma_stale_[b] = 1, chroma_pending_ = true;
}

void Encoder::complete_analysis(const uint8_t *rgba, size_t stride) {
  if (!chroma_pending_) return;
  // The stale blocks at the levels their luma was analysed at.
  analyze_blocks(rgba, stride, levels_.data(), chroma_stale_.data(), 1, 3);
  std::fill(chroma_stale_.begin(), chroma_stale_.end(), 0);
  chroma_pending_ = false;
}

void Encoder::require_complete() const {
  if (chroma_pending_) throw std::logic_error("Encoder: luma-only analysis not completed (complete_analysis)");
}

// Colour conversion of the blocks to transform (runs of them along each strip
// of 8 rows; luma alone for a luma-only pass), then the DCT of each at its
// level.  The same arithmetic for every block whichever way it is reached, so
// a block analysed incrementally has exactly the coefficients of a full
// analysis.  (Whole strips in all three channels cost a sixth of the
// controller's time at 256x150, most of it for blocks that had not changed
// and for chroma that a luma pass discards.)
void Encoder::analyze_blocks(const uint8_t *rgba, size_t stride, const uint8_t *levels, const uint8_t *changed, int c0,
                             int c1) {
  if (rgba == nullptr || stride < static_cast<size_t>(width_) * 4) throw std::invalid_argument("bad frame buffer");
  kept_valid_ = false;
  const SparseDct &sparse = SparseDct::get();
  const auto &order = level_pixel_order();
  const int pw = padded_width_;
  float *planes[3] = {strip_.data(), strip_.data() + pw * 8, strip_.data() + 2 * pw * 8};
  float *cb = c1 > 1 ? planes[1] : nullptr, *cr = c1 > 1 ? planes[2] : nullptr;
  for (int byi = 0; byi < by_; ++byi) {
    const size_t row = static_cast<size_t>(byi) * bx_;
    if (!changed) {
      rgba_to_ycbcr_columns(rgba, stride, width_, height_, byi * 8, pw, 0, pw, planes[0], cb, cr);
    } else {
      bool any = false;
      for (int b0 = 0; b0 < bx_;) {
        if (!changed[row + b0]) {
          ++b0;
          continue;
        }
        int b1 = b0 + 1;
        while (b1 < bx_ && changed[row + b1]) ++b1;
        rgba_to_ycbcr_columns(rgba, stride, width_, height_, byi * 8, pw, b0 * 8, b1 * 8, planes[0], cb, cr);
        any = true;
        b0 = b1;
      }
      if (!any) continue;
    }
    for (int bxi = 0; bxi < bx_; ++bxi) {
      const size_t b = row + bxi;
      if (changed && !changed[b]) continue;
      const int level = levels ? std::min<uint8_t>(levels[b], kMaxLevel) : kMaxLevel;
      levels_[b] = static_cast<uint8_t>(level);
      for (int c = c0; c < c1; ++c) {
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

bool Encoder::residual_block(size_t b, bool same_alpha) const { return same_alpha && ref_levels_[b] == levels_[b]; }

std::vector<SliceEntry> Encoder::plan_slices(bool same_alpha) const {
  int rows = slice_rows_;
  if (rows <= 0) {
    // Rows per slice from the expected bytes of this frame: the per-block sizes
    // of the last frames, intra and residual blocks apart.
    size_t residual = 0;
    for (size_t b = 0; b < block_count(); ++b) residual += residual_block(b, same_alpha) ? 1 : 0;
    const double expected = static_cast<double>(block_count() - residual) * intra_block_bytes_ +
                            static_cast<double>(residual) * residual_block_bytes_;
    const double per_row = std::max(expected / by_, 1e-3);
    rows = slice_bytes_ == 0 ? by_ : static_cast<int>(std::floor(static_cast<double>(slice_bytes_) / per_row));
  }
  rows = std::clamp(rows, 1, by_);
  std::vector<SliceEntry> slices;
  for (int r = 0; r < by_; r += rows) {
    SliceEntry s;
    s.first_row = static_cast<uint16_t>(r);
    s.rows = static_cast<uint16_t>(std::min(rows, by_ - r));
    slices.push_back(s);
  }
  return slices;
}

size_t Encoder::build(float alpha, bool key, std::vector<uint8_t> &out, std::vector<int16_t> *ref_out, int slice_step,
                      FrameHeader *header) const {
  const QuantSteps steps = quant_steps(alpha);
  float inv[3][64];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 64; ++k) inv[c][k] = 1.0f / steps.channel(c)[k];
  const bool same_alpha = !key && alpha == ref_alpha_;

  FrameHeader h;
  h.width = static_cast<uint16_t>(width_);
  h.height = static_cast<uint16_t>(height_);
  h.frame_number = frame_number_;
  h.request_echo = request_echo_;
  h.key = key;
  h.alpha = alpha;
  h.slices = plan_slices(same_alpha);
  out.resize(h.header_size());
  // Every block writes all 64 entries of its reference (zeros where its level
  // has no frequency), so the storage needs no clearing.
  if (ref_out) ref_out->resize(block_count() * 3 * 64);

  size_t coded = 0, coded_bytes = 0;
  for (size_t si = 0; si < h.slices.size(); ++si) {
    SliceEntry &slice = h.slices[si];
    if (slice_step > 1 && si % static_cast<size_t>(slice_step) != 0) continue;  // estimated_size()
    // One slice: its block map, then its blocks' coefficient bits, then LZ4.
    const size_t b_begin = static_cast<size_t>(slice.first_row) * bx_;
    const size_t b_end = b_begin + static_cast<size_t>(slice.rows) * bx_;
    raw_.clear();
    for (size_t b = b_begin; b < b_end; ++b)
      raw_.push_back(static_cast<uint8_t>(levels_[b] | (residual_block(b, same_alpha) ? kBlockResidual : 0)));
    BitWriter w(raw_);
    int32_t pred[3] = {0, 0, 0};  // intra DC prediction starts afresh in every slice
    for (size_t b = b_begin; b < b_end; ++b) {
      const int level = levels_[b];
      const bool residual = residual_block(b, same_alpha);
      for (int c = 0; c < 3; ++c) {
        const size_t at = (b * 3 + c) * 64;
        encode_block(w, &coef_[at], inv[c], level, residual ? &ref_coef_[at] : nullptr,
                     ref_out ? &(*ref_out)[at] : nullptr, pred[c]);
      }
    }
    w.flush();
    if (raw_.size() > static_cast<size_t>(LZ4_MAX_INPUT_SIZE)) throw std::length_error("slice too large for LZ4");

    const int raw_size = static_cast<int>(raw_.size());
    const int bound = LZ4_compressBound(raw_size);
    const size_t at = out.size();
    out.resize(at + static_cast<size_t>(bound));
    const int packed = LZ4_compress_default(reinterpret_cast<const char *>(raw_.data()),
                                            reinterpret_cast<char *>(out.data() + at), raw_size, bound);
    if (packed <= 0) throw std::runtime_error("LZ4 compression failed");
    out.resize(at + static_cast<size_t>(packed));
    slice.raw_size = static_cast<uint32_t>(raw_size);
    slice.packed_size = static_cast<uint32_t>(packed);
    ++coded;
    coded_bytes += static_cast<size_t>(packed);
  }
  if (slice_step > 1)  // an estimate: nothing to write, the header's size is exact
    return h.header_size() + static_cast<size_t>(std::llround(static_cast<double>(coded_bytes) * h.slices.size() /
                                                              std::max<size_t>(coded, 1)));
  write_header(h, out.data());
  if (header) *header = h;
  return out.size();
}

void Encoder::update_block_size_estimates(size_t intra, size_t residual, size_t bytes) {
  // One equation, two unknowns: the majority kind takes what the other kind's
  // estimate leaves of the frame's bytes.
  const double total = static_cast<double>(bytes);
  if (intra >= residual)
    intra_block_bytes_ = std::max(0.01, (total - residual * residual_block_bytes_) / static_cast<double>(intra));
  else
    residual_block_bytes_ = std::max(0.001, (total - intra * intra_block_bytes_) / static_cast<double>(residual));
}

size_t Encoder::compressed_size(float alpha, bool key) const {
  require_complete();
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  key = key || !has_reference_;
  const size_t size = build(alpha, key, probe_, &kept_ref_, 1, &kept_header_);
  kept_valid_ = true;
  kept_alpha_ = alpha;
  kept_key_ = key;
  return size;
}

size_t Encoder::estimated_size(float alpha, bool key, int step) const {
  require_complete();
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  key = key || !has_reference_;
  kept_valid_ = false;  // probe_ is overwritten
  const size_t slices = step > 1 ? plan_slices(!key && alpha == ref_alpha_).size() : 0;
  if (step <= 1 || slices < 2 * static_cast<size_t>(step)) return build(alpha, key, probe_, nullptr);
  return build(alpha, key, probe_, nullptr, step);
}

EncodedFrameInfo Encoder::emit(float alpha, bool key, std::vector<uint8_t> &out) {
  require_complete();
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  key = key || !has_reference_;
  std::vector<int16_t> next_ref;
  next_ref.swap(ref_coef_scratch_);
  EncodedFrameInfo info;
  const bool same_alpha = !key && alpha == ref_alpha_;
  size_t residual = 0;
  for (size_t b = 0; b < block_count(); ++b) residual += residual_block(b, same_alpha) ? 1 : 0;
  if (kept_valid_ && kept_alpha_ == alpha && kept_key_ == key) {
    // The frame compressed_size() built: the same bytes but for the header's
    // request echo, which may have been set since.
    out.swap(probe_);
    next_ref.swap(kept_ref_);
    kept_header_.request_echo = request_echo_;
    write_header(kept_header_, out.data());
    info.size = out.size();
  } else {
    info.size = build(alpha, key, out, &next_ref);
  }
  kept_valid_ = false;
  update_block_size_estimates(block_count() - residual, residual, info.size);
  info.key = key;
  info.frame_number = frame_number_;
  ref_coef_scratch_.swap(ref_coef_);
  ref_coef_.swap(next_ref);
  ref_levels_ = levels_;
  ref_alpha_ = alpha;
  has_reference_ = true;
  base_valid_ = false;  // the decoder drops its lossless correction
  ++frame_number_;
  return info;
}

bool Encoder::reference_full_level() const {
  return has_reference_ &&
         std::all_of(ref_levels_.begin(), ref_levels_.end(), [](uint8_t l) { return l >= kMaxLevel; });
}

size_t Encoder::code_lossless_row(const uint8_t *target, size_t stride, int r, std::vector<uint8_t> &packed,
                                  uint32_t &raw_size) {
  const int y0 = r * 8, rows = std::min(height_ - y0, 8);
  const size_t n = lossless_residual_bytes(width_, rows);
  planes_.resize(n);
  lossless_residual(target + y0 * stride, stride, base_.data() + static_cast<size_t>(y0) * width_ * 4,
                    static_cast<size_t>(width_) * 4, width_, rows, planes_.data());
  // The residual as it is (kNone): of none, left and up, none coded smallest
  // on every row of three real renders at two alphas (the residual of a
  // quantized DCT is noise-like; docs/results/still-views.md), by 3-6 %.
  errors_.resize(n + 1);
  errors_[0] = static_cast<uint8_t>(LosslessMode::kNone);
  lossless_predict(LosslessMode::kNone, planes_.data(), width_, rows, errors_.data() + 1);
  const int bound = LZ4_compressBound(static_cast<int>(n + 1));
  packed.resize(static_cast<size_t>(bound));
  const int got = LZ4_compress_default(reinterpret_cast<const char *>(errors_.data()),
                                       reinterpret_cast<char *>(packed.data()), static_cast<int>(n + 1), bound);
  if (got <= 0) throw std::runtime_error("LZ4 compression failed");
  packed.resize(static_cast<size_t>(got));
  const size_t best = static_cast<size_t>(LosslessMode::kNone);
  ++mode_wins_[best];
  raw_size = static_cast<uint32_t>(n + 1);
  // What the decoder holds for these rows from now on.
  const size_t plane = static_cast<size_t>(width_) * rows;
  uint8_t *c = corr_.data() + static_cast<size_t>(y0) * width_ * 4;
  for (size_t i = 0; i < plane; ++i)
    for (int ch = 0; ch < 4; ++ch) c[i * 4 + ch] = planes_[ch * plane + i];
  row_corrected_[r] = 1;
  return packed.size();
}

EncodedFrameInfo Encoder::emit_lossless(const uint8_t *target, size_t stride, size_t max_bytes,
                                        std::vector<uint8_t> &out) {
  if (!has_reference_) throw std::logic_error("Encoder: a lossless frame needs a reference");
  if (target == nullptr || stride < static_cast<size_t>(width_) * 4) throw std::invalid_argument("bad frame buffer");
  const size_t row_bytes = static_cast<size_t>(width_) * 4;
  if (!base_valid_) {
    base_.resize(row_bytes * height_);
    corr_.assign(row_bytes * height_, 0);
    row_corrected_.assign(by_, 0);
    reconstruct_frame(width_, height_, ref_coef_.data(), ref_alpha_, base_.data(), row_bytes);
    base_valid_ = true;
    lossless_cursor_ = 0;
  }
  // Which block rows the decoder shows differently from the target.
  std::vector<uint8_t> differs(by_, 0);
  for (int r = 0; r < by_; ++r) {
    for (int y = r * 8; y < std::min(height_, r * 8 + 8) && !differs[r]; ++y) {
      const uint8_t *t = target + y * stride, *b = base_.data() + y * row_bytes, *c = corr_.data() + y * row_bytes;
      for (size_t i = 0; i < row_bytes; ++i)
        if (static_cast<uint8_t>(b[i] + (row_corrected_[r] ? c[i] : 0)) != t[i]) {
          differs[r] = 1;
          break;
        }
    }
  }
  // Rows to code: from the cursor on, wrapping, while the budget lasts.
  std::vector<std::vector<uint8_t>> coded(by_);
  std::vector<uint32_t> raw(by_, 0);
  size_t bytes = kFixedHeaderSize + 2 * kSliceEntrySize, rows_coded = 0;
  const int start = lossless_cursor_;
  for (int k = 0; k < by_; ++k) {
    const int r = (start + k) % by_;
    if (!differs[r]) continue;
    // The row's size is known only once coded; a row that does not fit waits.
    std::vector<uint8_t> packed;
    uint32_t raw_size = 0;
    std::vector<uint8_t> keep_corr(corr_.begin() + r * 8 * row_bytes,
                                   corr_.begin() + std::min<size_t>(height_, r * 8 + 8) * row_bytes);
    const uint8_t keep_flag = row_corrected_[r];
    const size_t n = code_lossless_row(target, stride, r, packed, raw_size);
    if (rows_coded > 0 && bytes + n + 2 * kSliceEntrySize > max_bytes) {
      std::copy(keep_corr.begin(), keep_corr.end(), corr_.begin() + r * 8 * row_bytes);
      row_corrected_[r] = keep_flag;
      break;
    }
    bytes += n + 2 * kSliceEntrySize;
    coded[r] = std::move(packed);
    raw[r] = raw_size;
    differs[r] = 0;
    ++rows_coded;
    lossless_cursor_ = (r + 1) % by_;
  }
  const size_t pending = static_cast<size_t>(std::count(differs.begin(), differs.end(), 1));

  FrameHeader h;
  h.width = static_cast<uint16_t>(width_);
  h.height = static_cast<uint16_t>(height_);
  h.frame_number = frame_number_;
  h.request_echo = request_echo_;
  h.lossless = true;
  h.alpha = ref_alpha_;
  h.exact = pending == 0;
  if (h.exact) h.exact_hash = image_hash(target, stride, width_, height_);
  // One slice per coded row, one per run of rows between them (kept).
  static const uint8_t kUnchanged = static_cast<uint8_t>(LosslessMode::kUnchanged);
  std::vector<uint8_t> unchanged_packed(static_cast<size_t>(LZ4_compressBound(1)));
  const int up = LZ4_compress_default(reinterpret_cast<const char *>(&kUnchanged),
                                      reinterpret_cast<char *>(unchanged_packed.data()), 1,
                                      static_cast<int>(unchanged_packed.size()));
  if (up <= 0) throw std::runtime_error("LZ4 compression failed");
  unchanged_packed.resize(static_cast<size_t>(up));
  std::vector<const std::vector<uint8_t> *> payloads;
  for (int r = 0; r < by_;) {
    SliceEntry e;
    e.first_row = static_cast<uint16_t>(r);
    if (!coded[r].empty()) {
      e.rows = 1;
      e.raw_size = raw[r];
      e.packed_size = static_cast<uint32_t>(coded[r].size());
      payloads.push_back(&coded[r]);
      ++r;
    } else {
      int r1 = r + 1;
      while (r1 < by_ && coded[r1].empty()) ++r1;
      e.rows = static_cast<uint16_t>(r1 - r);
      e.raw_size = 1;
      e.packed_size = static_cast<uint32_t>(unchanged_packed.size());
      payloads.push_back(&unchanged_packed);
      r = r1;
    }
    h.slices.push_back(e);
  }
  out.resize(h.header_size());
  write_header(h, out.data());
  for (const std::vector<uint8_t> *p : payloads) out.insert(out.end(), p->begin(), p->end());
  kept_valid_ = false;

  EncodedFrameInfo info;
  info.lossless = true;
  info.exact = h.exact;
  info.rows_coded = rows_coded;
  info.rows_pending = pending;
  info.frame_number = frame_number_;
  info.size = out.size();
  ++frame_number_;
  return info;
}

}  // namespace balance
