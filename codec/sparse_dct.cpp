// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/sparse_dct.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

namespace balance {

double dct_basis(int u, int x) {
  const double c = u == 0 ? std::sqrt(1.0 / 8.0) : 0.5;
  return c * std::cos((2 * x + 1) * u * M_PI / 16.0);
}

namespace {
// coefficients = B^{-1} samples with B^{-1} stored column by column: one
// sample's column added to all N sums at a time, each sum in the order
// i = 0..N-1 of a row-by-row product (the same floats).
template <int N>
void apply_inverse(const float *m, const float *samples, float *coefficients) {
  float acc[N] = {};
  for (int i = 0; i < N; ++i) {
    const float s = samples[i];
    const float *column = m + i * N;
    for (int k = 0; k < N; ++k) acc[k] += column[k] * s;
  }
  for (int k = 0; k < N; ++k) coefficients[k] = acc[k];
}
}  // namespace

SparseDct::SparseDct() {
  const auto &order = level_pixel_order();
  for (int l = 0; l < kNumLevels; ++l) {
    const int n = level_sample_count(l);
    const uint8_t *freq = level_frequencies(l);
    Eigen::MatrixXd b(n, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) {
        const int p = order[i], f = freq[k];
        b(i, k) = dct_basis(f % 8, p % 8) * dct_basis(f / 8, p / 8);
      }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto &sv = svd.singularValues();
    cond_[l] = sv(n - 1) > 0 ? sv(0) / sv(n - 1) : INFINITY;
    if (!(cond_[l] <= kMaxCondition))
      throw std::logic_error("sparse DCT level " + std::to_string(l) +
                             " is ill-conditioned: cond = " + std::to_string(cond_[l]));
    if (l >= kFirstFullLevel) continue;  // full levels use the fast DCT
    const Eigen::MatrixXd inv = svd.matrixV() * sv.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
    inverse_[l].resize(static_cast<size_t>(n) * n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) inverse_[l][i * n + k] = static_cast<float>(inv(k, i));
  }
}

const SparseDct &SparseDct::get() {
  static const SparseDct instance;
  return instance;
}

void SparseDct::forward(int level, const float *samples, float *coefficients) const {
  if (level < 0 || level >= kFirstFullLevel) throw std::invalid_argument("sparse level out of range");
  const int n = level_sample_count(level);
  const float *m = inverse_[level].data();
  switch (n) {  // a constant size per level, so that the compiler vectorizes the loops
    case 1:
      return apply_inverse<1>(m, samples, coefficients);
    case 4:
      return apply_inverse<4>(m, samples, coefficients);
    case 8:
      return apply_inverse<8>(m, samples, coefficients);
    case 16:
      return apply_inverse<16>(m, samples, coefficients);
    case 32:
      return apply_inverse<32>(m, samples, coefficients);
  }
  throw std::logic_error("sparse DCT: unexpected sample count");
}

}  // namespace balance
