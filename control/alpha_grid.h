// SPDX-License-Identifier: LGPL-2.1-or-later
// The quantization factors alpha_0..alpha_15 the error model is fitted at.
//
// The paper (sec. 4) fixes alpha_0 = 0.02 and alpha_15 = 10 and puts "the
// other values distributed evenly in between (i.e. between 5 and 99 in terms
// of JPEG's quality definition)".  We read that parenthesis literally: the 16
// points are evenly spaced in JPEG quality,
//
//   q_k = 99 - k * (99 - 5) / 15,            k = 0..15 (not rounded),
//   alpha(q) = (200 - 2 q) / 100  for q >= 50,   50 / q  for q < 50,
//
// the continuous form of libjpeg's quality scaling divided by 100 (which
// codec/quant_tables.h applies to the integer qualities a user gives, with
// libjpeg's truncated 5000 / q: the one mapping from quality to alpha; this
// file only samples the same scale between integers).  This gives 0.020,
// 0.145, 0.271, 0.396, 0.521, 0.647, 0.772, 0.897, 1.023, 1.174, 1.376,
// 1.663, 2.101, 2.852, 4.438, 10.  Spacing evenly in alpha instead would put
// 14 of the 16 fits above alpha 0.68 (quality 66) and leave the high-quality
// half, where the paper's adaptive runs spend most frames (mean quality 58
// and 82 at 16 and 64 MB/s), with two fits; spacing in quality follows the
// perceptual scale the paper names and is denser where the error changes
// fastest with alpha.  Between grid points the prediction is interpolated
// linearly in alpha, as the paper does; outside [kAlphaMin, kAlphaMax]
// (codec/quant_tables.h: the range the bitstream carries) alpha is clamped.
#pragma once

#include <array>

#include "codec/quant_tables.h"

namespace balance {

constexpr int kNumAlphas = 16;

// The 16 grid values, increasing.
const std::array<double, kNumAlphas> &alpha_grid();

// Index k and weight t with alpha = (1 - t) alpha_k + t alpha_{k+1}
// (alpha clamped to [kAlphaMin, kAlphaMax]; k + 1 < kNumAlphas).
struct AlphaBracket {
  int k;
  double t;
};
AlphaBracket alpha_bracket(double alpha);

// An alpha with its bracket, found once for a loop over many blocks (the
// bracket search was the largest part of a frame-error sum over 9600 blocks).
struct AlphaPoint {
  double alpha;       // clamp_alpha of the alpha asked for
  AlphaBracket grid;  // alpha_bracket(alpha)
};
AlphaPoint alpha_point(double alpha);

// Clamps alpha to [kAlphaMin, kAlphaMax]; NaN gives kAlphaMax (the safe side
// for a byte budget).
double clamp_alpha(double alpha);

// A quantity tabulated at the 16 grid alphas (values[k] at alpha_k),
// interpolated linearly at the bracket, as the fits are.
template <typename T>
double at_grid(const T *values, const AlphaBracket &b) {
  const double lo = values[b.k];
  return b.t <= 0.0 ? lo : (1.0 - b.t) * lo + b.t * values[b.k + 1];
}

}  // namespace balance
