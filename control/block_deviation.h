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
// sigma_r at alpha = sigma(alpha * round(F_l / alpha), F_7).  Frequencies
// are the JPEG-weighted ones (F divided by the quantization table), so
// sigma is in units of JPEG quantization steps at alpha = 1.
#pragma once

namespace balance {

// sigma over 64 frequencies; a and b must each point at 64 floats.
double block_deviation(const float *a, const float *b);

// sigma between a quantized then dequantized a (round half away from zero)
// and the reference b.  alpha is clamped to [0.02, 10].
double quantized_block_deviation(const float *a, const float *b, double alpha);

// The block's own quantization error at every grid alpha (alpha_grid.h):
// out[k] = quantized_block_deviation(a, a, alpha_k).  For a block at level 7
// (its own reference) this is its quantized sigma_r exactly: the quantization
// floor, measured rather than predicted (error_model.h, measured floor).
// out must hold kNumAlphas floats.
void quantization_floor(const float *a, float *out);

}  // namespace balance
