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
#pragma once

#include <array>

namespace balance {

// In place on 64 floats in natural order (row y, column x / row v, column u).
void forward_aan(float *block);
void inverse_aan(float *block);

// s_u * s_v for natural index v * 8 + u.
const std::array<float, 64> &aan_scale();

}  // namespace balance
