// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame error E the controller compares (paper, sec. 3: E_now, E_next),
// block by block:
//
//   E = sqrt( (1/N) sum_b term_b^2 ),
//   term_b = the model's frame_term (error_model.h: RMS factor x predicted
//            quantized sigma_r at the block's target level and alpha),
//            except for a block already at level 7 whose floor was measured:
//            term_b = its own quantization error at alpha.
//
// Why the exception (the measured floor).  A level-7 block is its own
// reference, so its quantized sigma_r is exactly its quantization error,
// sigma(s round(W / s), W) over its weighted frequencies with the codec's
// steps s (block_deviation.h): nothing is left to predict.  The model's level-7 fits
// predict it from (sigma_7, sigma_6), the change of the last ray pass, which
// says little about one block's content: R^2 0.77 at alpha 1 over the
// training set; over a frame of held-out poses they read 0.77-1.23 of the
// measured floor (docs/results/error-model-fit.md, "The quantization floor"),
// and a view unlike the training renders can be further off.  At the floor
// the frame's E is mostly such blocks, so a floor predicted too high makes
// every step to a slightly larger alpha look costlier than it is, and frames
// stop by error crossing with budget left.  The measured value needs no RMS factor
// (it is the block's value, not a conditional mean).  Between grid alphas it
// is interpolated linearly, like the fits.  A block below level 7 keeps the
// model's prediction (its content at level 7 is not known yet).
#pragma once

#include <cstddef>

#include "control/error_model.h"
#include "control/sampling_control.h"

namespace balance {

// term_b of block i of v (above), with f = model.features() of that block.
double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        double alpha);
// The same with the alpha's bracket found once (alpha_grid.h), bit for bit.
double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        const AlphaPoint &alpha);

// The measured floor of a block interpolated at alpha (clamped to the grid):
// floor points at kNumAlphas floats.
double floor_at(const float *floor, double alpha);
double floor_at(const float *floor, const AlphaBracket &alpha);  // the bracket found already

}  // namespace balance
