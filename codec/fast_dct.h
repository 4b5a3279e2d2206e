// SPDX-License-Identifier: LGPL-2.1-or-later
// Fast separable 8x8 DCT for full-level blocks: the Arai-Agui-Nakajima (AAN)
// factorisation in floating point, as in libjpeg(-turbo)'s jfdctflt.c / jidctflt.c
// (5 multiplies per 1-D pass forward, the same structure inverse).
//
// AAN leaves each output scaled: forward_aan() returns
//   G(u, v) = 8 * s_u * s_v * F(u, v),  s_0 = 1, s_k = sqrt(2) cos(k pi / 16),
// where F is the orthonormal 2-D DCT-II (JPEG's FDCT):
//   F(u, v) = 1/4 C_u C_v sum_{x,y} f(x, y) cos((2x+1) u pi / 16) cos((2y+1) v pi / 16).
// inverse_aan() expects its input pre-multiplied by s_u * s_v (libjpeg folds that
// into the dequantization table) and returns 8 * f(x, y).  aan_scale() gives
// s_u * s_v, so the codec folds these factors into its quantization multipliers.
//
// The codec calls the two block kernels below, which wrap the same arithmetic
// with the strip access and the scaling folded in; they pick the AVX2 path at
// run time (simd_dispatch.h), where a block is 8 registers of 8 floats and
// each 1-D pass is one butterfly over all of them.  Both paths evaluate the
// same float expressions in the same order, so they agree bit for bit.
#pragma once

#include <array>
#include <cstdint>

namespace balance {

// In place on 64 floats in natural order (row y, column x / row v, column u).
void forward_aan(float *block);
void inverse_aan(float *block);

// The orthonormal coefficients F (natural order) of the 8x8 pixels at `origin`
// (row stride `stride` floats): forward_aan() followed by F_k = G_k / (8 s_k).
void forward_dct_8x8(const float *origin, int stride, float *F);

// The decoder's block: dst[y * stride + x] = inverse_aan() of Q * mult, where
// mult = step s_u s_v / 8 folds the quantization step, the AAN factors and
// inverse_aan's output factor 8 together.  Q and mult are in TRANSPOSED order
// (index u * 8 + v): the first 1-D pass then runs along u, and the result comes
// out in image order after one transpose instead of two.  A block whose AC
// values are all zero is filled with Q_0 * mult_0 (the IDCT of a lone DC)
// without a transform.
void inverse_dct_8x8(const int16_t *Q, const float *mult, float *dst, int stride);

// s_u * s_v for natural index v * 8 + u.
const std::array<float, 64> &aan_scale();

}  // namespace balance
