// SPDX-License-Identifier: LGPL-2.1-or-later
// The controller's per-block error signal (paper: sigma_l).
//
// Definition.  For a block and level l >= 1, let W_l[c][k] (c = Y, Cb, Cr;
// k = v * 8 + u) be the block's table-weighted frequencies W = F / T (F the
// orthonormal DCT coefficients of the level's samples as the encoder computes
// them, T the Annex K table of the channel; frequencies the level lacks are 0).
// Then
//   sigma_l = sqrt( 1/192 * sum_{c<3} sum_{k<64} (W_l[c][k] - W_{l-1}[c][k])^2 ),
// the standard deviation (about zero) of the frequency change from level l-1 to
// l over the 3 x 64 weighted frequencies, in units of the quality-50 step
// (alpha = 1).  sigma_0 compares level 0 with an all-zero block.  It is
// alpha-free: in quantization steps at alpha it is sigma_l / alpha.
//
// Which pixels.  Levels 0..5 cast rays pass 0 only and nest in image space, so
// the level l-1 samples are a subset of the level l image: one image serves
// both.  Levels 6 and 7 change pixel values (more ray passes), so W_{l-1} comes
// from the image the block had at level l-1 (`lower`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace balance {

struct ImageView {
  const uint8_t *rgba = nullptr;
  size_t stride = 0;
  int width = 0, height = 0;
};

// Weighted frequencies W (3 x 64, natural order) of block (bx, by) at `level`.
void block_weighted_frequencies(const ImageView &image, int bx, int by, int level, float *out192);

// sigma_l of block (bx, by) as defined above; `lower` is required for l >= 6
// (std::invalid_argument otherwise) and ignored for l <= 5.
double block_level_deviation(const ImageView &image, int bx, int by, int level, const ImageView *lower = nullptr);

}  // namespace balance
