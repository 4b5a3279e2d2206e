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
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i) inverse_[l][k * n + i] = static_cast<float>(inv(k, i));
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
  for (int k = 0; k < n; ++k) {
    float acc = 0.0f;
    const float *row = m + k * n;
    for (int i = 0; i < n; ++i) acc += row[i] * samples[i];
    coefficients[k] = acc;
  }
}

}  // namespace balance
