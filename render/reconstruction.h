// SPDX-License-Identifier: LGPL-2.1-or-later
// Reconstruction of a sparsely sampled block (levels 0..4) to all 64 pixels.
//
// Math: with the orthonormal 8x8 DCT-II basis b_k(x, y), a block at level l has
// n samples s_i at pixels p_i and n frequencies f_k (codec/block_levels.h).  The
// sparse DCT (Bolin & Meyer 1995) solves B F = s with B_ik = b_{f_k}(p_i), so
// F = B^-1 s, and the block is shown as the inverse DCT of F with the missing
// coefficients zero: pixel(q) = sum_k b_{f_k}(q) F_k = (R s)(q), R = D_l B^-1.
// B is square and its condition number is at most 3.25 by construction (tested
// in test_block_levels), so the inverse is computed once, by LU with pivoting.
#pragma once

#include <vector>

namespace balance {

// Row-major 64 x n matrix R_l for level l in 0..4.
std::vector<float> reconstruction_matrix(int level);

}  // namespace balance
