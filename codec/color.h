// SPDX-License-Identifier: LGPL-2.1-or-later
// RGB <-> YCbCr, JPEG full range (JFIF / ITU-T T.871):
//   Y  =  0.299 R + 0.587 G + 0.114 B
//   Cb = -0.168736 R - 0.331264 G + 0.5 B + 128
//   Cr =  0.5 R - 0.418688 G - 0.081312 B + 128
//   R = Y + 1.402 (Cr - 128), G = Y - 0.344136 (Cb - 128) - 0.714136 (Cr - 128),
//   B = Y + 1.772 (Cb - 128).
// The codec works on one strip of 8 rows at a time, level-shifted by -128 as in
// JPEG, padded to whole blocks by repeating the last column and row.  Chroma stays
// at full resolution (4:4:4).
#pragma once

#include <cstddef>
#include <cstdint>

namespace balance {

// Converts rows [row0, row0 + 8) of an RGBA image into three float planes of
// padded_width x 8 (row stride padded_width).  Rows past `height` repeat the
// last row, columns past `width` the last column.
void rgba_to_ycbcr_strip(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width,
                         float *y, float *cb, float *cr);

// The same for columns [x0, x1) of the strip only (x0 < width; the planes'
// other columns are left as they are), and for luma alone when cb and cr are
// null: the encoder's incremental analysis converts just the blocks it
// transforms, and its luma-only pass no chroma.  Each value is the one the
// whole-strip conversion gives.
void rgba_to_ycbcr_columns(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width,
                           int x0, int x1, float *y, float *cb, float *cr);

// The inverse for the rows of the strip that lie inside the image; alpha = 255.
// The planes hold level-shifted values (value - 128).
void ycbcr_strip_to_rgba(const float *y, const float *cb, const float *cr, int padded_width, int width, int height,
                         int row0, uint8_t *rgba, size_t stride);

}  // namespace balance
