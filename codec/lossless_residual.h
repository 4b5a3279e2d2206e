// SPDX-License-Identifier: LGPL-2.1-or-later
// The lossless residual of a lossless frame (frame_header.h), one slice's
// pixel rows at a time.
//
// residual  r = target - base (mod 256), per byte of RGBA, where base is the
// decoder's reconstruction of the coefficients it holds (reconstruct.h) and
// target the image the encoder wants shown; the decoder shows base + r (mod
// 256), which is target exactly.  The residual is stored in planes (R, G, B,
// A; each rows x width, row major) and, before LZ4, replaced by its
// prediction error  e = r - p (mod 256)  under the slice's predictor:
//   none: p = 0;  left: p = the same plane's pixel to the left (0 at x = 0);
//   up:   p = the pixel above (0 in the slice's first row: slices are
//         independent).
// The slice payload is one mode byte (LosslessMode), then, unless the mode is
// kUnchanged, the 4 * width * rows prediction errors.  kUnchanged keeps the
// correction the decoder holds for those rows.
//
// The exact image's hash is FNV-1a (32 bit; Fowler, Noll, Vo) over its rows'
// width * 4 bytes: a decoder never claims an exact frame its pixels do not
// match (a collision has odds 2^-32).
#pragma once

#include <cstddef>
#include <cstdint>

namespace balance {

enum class LosslessMode : uint8_t { kUnchanged = 0, kNone = 1, kLeft = 2, kUp = 3 };
constexpr uint8_t kLosslessModeCount = 4;

// Bytes of one slice's residual: 4 * width * rows.
inline size_t lossless_residual_bytes(int width, int rows) {
  return static_cast<size_t>(4) * static_cast<size_t>(width) * static_cast<size_t>(rows);
}

// The residual planes of `rows` pixel rows (target - base, mod 256).
void lossless_residual(const uint8_t *target, size_t target_stride, const uint8_t *base, size_t base_stride, int width,
                       int rows, uint8_t *planes);
// Prediction errors of the residual planes under `mode` (not kUnchanged), and back.
void lossless_predict(LosslessMode mode, const uint8_t *planes, int width, int rows, uint8_t *errors);
void lossless_unpredict(LosslessMode mode, const uint8_t *errors, int width, int rows, uint8_t *planes);
// out = base + residual planes (mod 256); out may be base.
void lossless_apply(const uint8_t *planes, const uint8_t *base, size_t base_stride, int width, int rows, uint8_t *out,
                    size_t out_stride);

uint32_t image_hash(const uint8_t *rgba, size_t stride, int width, int height);

}  // namespace balance
