// SPDX-License-Identifier: LGPL-2.1-or-later
// Sparse DCT of the partially sampled levels (Bolin & Meyer 1995).
//
// A block at level l < 5 holds n = level_sample_count(l) samples s_i at the pixels
// p_i = level_pixel_order()[i] and is represented by n DCT frequencies
// f_k = level_frequencies(l)[k].  With the orthonormal 2-D DCT basis
//   phi_{u,v}(x, y) = c_u c_v cos((2x+1) u pi / 16) cos((2y+1) v pi / 16),
//   c_0 = sqrt(1/8), c_k = 1/2,
// the sample matrix B (n x n) is B_ik = phi_{f_k}(p_i), and the coefficients are
// the least-squares solution of B F = s; B is square and invertible, so
// F = B^{-1} s, and the full inverse DCT of F (other frequencies zero) passes
// exactly through the samples.  B^{-1} is computed once per level with Eigen's
// SVD (pseudo-inverse), which also gives the condition number
// cond(B) = sigma_max / sigma_min; block_levels.h guarantees cond <= 3.25, and the
// constructor refuses a level whose matrix exceeds kMaxCondition.
// Coefficients are on the JPEG FDCT scale (F_00 = 8 * mean for a flat block).
#pragma once

#include <array>
#include <vector>

#include "codec/block_levels.h"

namespace balance {

class SparseDct {
 public:
  static constexpr double kMaxCondition = 3.25 + 1e-6;

  // The shared instance (the matrices never change).
  static const SparseDct &get();

  // Coefficients (in level_frequencies(l) order) of the n samples (pixel order).
  // Only for levels 0..4.
  void forward(int level, const float *samples, float *coefficients) const;

  double condition_number(int level) const { return cond_[level]; }

  SparseDct();  // public for tests; use get()

 private:
  // B^{-1} column by column: inverse_[l][i * n + k] = (B^{-1})_ki, so forward()
  // adds one sample's column to all n coefficients at a time (vectorizes; each
  // coefficient's sum keeps the order i = 0..n-1 of a row-by-row product).
  std::array<std::vector<float>, kFirstFullLevel> inverse_;
  std::array<double, kNumLevels> cond_{};
};

// The orthonormal basis function, for tests and reference paths.
double dct_basis(int u, int x);

}  // namespace balance
