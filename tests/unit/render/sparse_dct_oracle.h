// SPDX-License-Identifier: LGPL-2.1-or-later
// An independent sparse-DCT reconstruction for tests, written from the
// definition in docs/design/codec.md rather than from render/ or codec/:
//
//   a block at level l <= 4 has n samples s_i at pixels p_i and n frequencies
//   f_k; B_ik = phi_{f_k}(p_i) with the orthonormal 2-D DCT-II basis
//   phi_{u,v}(x, y) = c_u c_v cos(pi (x + 1/2) u / 8) cos(pi (y + 1/2) v / 8),
//   c_0 = sqrt(1/8), c_u = sqrt(2/8); F solves B F = s; the block shows
//   pixel(q) = sum_k phi_{f_k}(q) F_k (the other coefficients zero).
//
// The system is solved directly with a column-pivoted Householder QR (the
// library inverts B by LU in render/ and by SVD in codec/), in double
// precision, and the basis is evaluated here from the formula above.  The
// sample pixels are the documented sets (level 0 (5,5); 1 {1,5}^2; 2
// {1,3,5,7} x {1,5}; 3 {1,3,5,7}^2; 4 the checkerboard x + y even), which the
// test checks against codec/block_levels.h; only the frequency sets and the
// sample order (the column order of a reconstruction matrix) are taken from
// there.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <set>
#include <vector>

#include "codec/block_levels.h"

namespace balance::oracle {

inline double dct_phi(int freq, int pixel) {
  const int u = freq % 8, v = freq / 8, x = pixel % 8, y = pixel / 8;
  const double cu = u == 0 ? std::sqrt(1.0 / 8.0) : std::sqrt(2.0 / 8.0);
  const double cv = v == 0 ? std::sqrt(1.0 / 8.0) : std::sqrt(2.0 / 8.0);
  return cu * cv * std::cos(M_PI * (x + 0.5) * u / 8.0) * std::cos(M_PI * (y + 0.5) * v / 8.0);
}

// The documented sample pixels of level l (0..4), as a set of y * 8 + x.
inline std::set<int> documented_samples(int level) {
  std::set<int> s;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool odd = x % 2 == 1 && y % 2 == 1;
      bool in = false;
      switch (level) {
        case 0:
          in = x == 5 && y == 5;
          break;
        case 1:
          in = (x == 1 || x == 5) && (y == 1 || y == 5);
          break;
        case 2:
          in = odd && (y == 1 || y == 5);
          break;
        case 3:
          in = odd;
          break;
        case 4:
          in = (x + y) % 2 == 0;
          break;
      }
      if (in) s.insert(y * 8 + x);
    }
  return s;
}

// Coefficients F (in level_frequencies(l) order) of the samples (in
// level_pixel_order() order).
inline Eigen::VectorXd sparse_coefficients(int level, const Eigen::VectorXd &samples) {
  const int n = level_sample_count(level);
  const auto &order = level_pixel_order();
  const uint8_t *freq = level_frequencies(level);
  Eigen::MatrixXd b(n, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) b(i, k) = dct_phi(freq[k], order[i]);
  return b.colPivHouseholderQr().solve(samples);
}

// The 64 reconstructed pixels (y * 8 + x) of a block at level l.
inline std::array<double, 64> reconstruct(int level, const Eigen::VectorXd &samples) {
  const Eigen::VectorXd f = sparse_coefficients(level, samples);
  const uint8_t *freq = level_frequencies(level);
  std::array<double, 64> out{};
  for (int q = 0; q < 64; ++q)
    for (int k = 0; k < f.size(); ++k) out[q] += dct_phi(freq[k], q) * f(k);
  return out;
}

}  // namespace balance::oracle
