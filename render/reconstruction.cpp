// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/reconstruction.h"

#include <Eigen/Dense>
#include <cmath>

#include "codec/block_levels.h"

namespace balance {

namespace {
double basis(int u, int x) {
  const double c = u == 0 ? std::sqrt(1.0 / 8.0) : 0.5;
  return c * std::cos((2 * x + 1) * u * M_PI / 16.0);
}
double basis2(int f, int p) { return basis(f % 8, p % 8) * basis(f / 8, p / 8); }
}  // namespace

std::vector<float> reconstruction_matrix(int level) {
  const int n = level_sample_count(level);
  const auto &order = level_pixel_order();
  const uint8_t *freq = level_frequencies(level);
  Eigen::MatrixXd b(n, n), d(64, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) b(i, k) = basis2(freq[k], order[i]);
  for (int q = 0; q < 64; ++q)
    for (int k = 0; k < n; ++k) d(q, k) = basis2(freq[k], q);
  const Eigen::MatrixXd r = d * b.partialPivLu().inverse();
  std::vector<float> out(static_cast<size_t>(64) * n);
  for (int q = 0; q < 64; ++q)
    for (int i = 0; i < n; ++i) out[static_cast<size_t>(q) * n + i] = static_cast<float>(r(q, i));
  return out;
}

}  // namespace balance
