// SPDX-License-Identifier: LGPL-2.1-or-later
// Block deviations sigma, the inputs and targets of the error model
// (paper, sec. 4): "the standard deviation between" two frequency
// representations of a block, taken over the 64 weighted DCT frequencies of
// the 8x8 block, a frequency a level does not have counting as 0:
//
//   sigma(a, b) = sqrt( (1/64) sum_k (a_k - b_k)^2 ).
//
// sigma_l = sigma(F_l, F_{l-1}), sigma_{l-1} = sigma(F_{l-1}, F_{l-2}) (a
// level below 0 is all zeros), sigma_r = sigma(F_l, F_7) and the quantized
// sigma_r at alpha = sigma(s * round(F_l / s), F_7), per frequency with the
// codec's step s_k = Q_k(alpha) / T_k (codec/quant_tables.h,
// luma_weighted_steps).  The paper's quantizer has s_k = alpha; the codec's
// integer steps are up to five times that at alpha 0.02 (Q_k is at least 1)
// and a fraction of it at alpha 10 (Q_k is at most 255), and what the
// decoder shows is their error: with s_k = alpha the measured floor of a
// 256x150 frame at alpha 0.02 read half its decoded error.  Frequencies
// are the JPEG-weighted ones (F divided by the luma quantization table), so
// sigma is in units of JPEG quantization steps at alpha = 1.
#pragma once

namespace balance {

// sigma over 64 frequencies; a and b must each point at 64 floats.
double block_deviation(const float *a, const float *b);

// sigma between a quantized then dequantized a (round half away from zero,
// the codec's steps at alpha) and the reference b.  alpha is clamped to
// [0.02, 10].
double quantized_block_deviation(const float *a, const float *b, double alpha);

// The block's own quantization error at every grid alpha (alpha_grid.h):
// out[k] = quantized_block_deviation(a, a, alpha_k).  For a block at level 7
// (its own reference) this is its quantized sigma_r exactly: the quantization
// floor, measured rather than predicted (error_model.h, measured floor).
// out must hold kNumAlphas floats.
void quantization_floor(const float *a, float *out);

}  // namespace balance
