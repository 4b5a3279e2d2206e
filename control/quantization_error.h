// SPDX-License-Identifier: LGPL-2.1-or-later
// The RMS luma quantization error of an analysed frame at alpha, sampled: a
// diagnostic of the sent frame (balanceenc's frame message), in the error
// model's table-weighted units (docs/design/control.md section 1):
//
//   e = sqrt( 1/(64 n) sum_{b in S} sum_k s_k^2 (round(W_bk / s_k) - W_bk / s_k)^2 )
//
// with the codec's steps s_k = Q_k(alpha) / T_k (codec/quant_tables.h,
// luma_weighted_steps; block_deviation.h says why not alpha) over the luma
// weighted frequencies W_bk (Encoder::weighted_frequencies) of
// the blocks S, every stride-th block with stride = max(1, N / max_blocks)
// (n = |S|, about max_blocks of the N blocks): a full pass over a 1024x600
// frame costs as much as a third of the encode.  Rounding is half away from
// zero in float, as the codec's quantizer rounds.  0 for a frame without
// blocks, for an alpha that is not finite and positive, and wherever the
// result is not finite.
#pragma once

#include <cstddef>

namespace balance {

class Encoder;

constexpr size_t kQuantizationErrorBlocks = 256;

double sampled_quantization_error(const Encoder &enc, double alpha, size_t max_blocks = kQuantizationErrorBlocks);

}  // namespace balance
