// SPDX-License-Identifier: LGPL-2.1-or-later
// The decoder's reconstruction of quantized coefficients, shared by the
// decoder and by the encoder, which mirrors it to code a lossless residual
// against exactly the pixels the decoder shows (same functions, same inputs:
// the same bytes on one machine and build).
#pragma once

#include <cstddef>
#include <cstdint>

namespace balance {

// Dequantization multipliers for `alpha` with the AAN factors and the 1/8
// folded in, transposed (u * 8 + v) like the decoder's stored coefficients
// (fast_dct.h: inverse_dct_8x8): out[c * 64 + k].
void dequant_multipliers(float alpha, float *out192);

// RGBA (alpha 255) of a frame of quantized coefficients in natural order
// (v * 8 + u; block_count * 3 * 64, as the encoder keeps its reference), all
// at `alpha`.
void reconstruct_frame(int width, int height, const int16_t *coef_natural, float alpha, uint8_t *rgba, size_t stride);

}  // namespace balance
