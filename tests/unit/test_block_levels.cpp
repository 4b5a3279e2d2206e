// SPDX-License-Identifier: LGPL-2.1-or-later
// The level definition: nesting, counts, and the conditioning of each level's
// sparse DCT sample matrix (the bound the codec relies on).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <set>

#include "codec/block_levels.h"

using namespace balance;

namespace {
double basis(int u, int x) {
  const double c = u == 0 ? std::sqrt(1.0 / 8.0) : 0.5;
  return c * std::cos((2 * x + 1) * u * M_PI / 16.0);
}
}  // namespace

TEST(BlockLevels, CountsAndNesting) {
  const int expected[] = {1, 4, 8, 16, 32, 64, 64, 64};
  for (int l = 0; l < kNumLevels; ++l) EXPECT_EQ(level_sample_count(l), expected[l]);
  const auto &order = level_pixel_order();
  std::set<int> seen(order.begin(), order.end());
  EXPECT_EQ(seen.size(), 64u);
  for (int i = 0; i < 64; ++i) {
    const int p = order[i];
    const int l = pixel_first_level(p % 8, p / 8);
    EXPECT_LT(i, level_sample_count(l)) << "pixel " << p;
    if (l > 0) EXPECT_GE(i, level_sample_count(l - 1)) << "pixel " << p;
  }
}

TEST(BlockLevels, FrequenciesNestedAndDistinct) {
  for (int l = 0; l <= 4; ++l) {
    const int n = level_sample_count(l);
    std::set<int> f(level_frequencies(l), level_frequencies(l) + n);
    EXPECT_EQ(static_cast<int>(f.size()), n);
    if (l > 0) {
      const int m = level_sample_count(l - 1);
      for (int k = 0; k < m; ++k) EXPECT_TRUE(f.count(level_frequencies(l - 1)[k]));
    }
  }
}

TEST(BlockLevels, SparseDctWellConditioned) {
  const auto &order = level_pixel_order();
  for (int l = 0; l < kNumLevels; ++l) {
    const int n = level_sample_count(l);
    Eigen::MatrixXd b(n, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) {
        const int p = order[i], f = level_frequencies(l)[k];
        b(i, k) = basis(f % 8, p % 8) * basis(f / 8, p / 8);
      }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(b);
    const auto sv = svd.singularValues();
    const double cond = sv(0) / sv(n - 1);
    EXPECT_LE(cond, 3.25) << "level " << l;
    if (l >= kFirstFullLevel) EXPECT_NEAR(cond, 1.0, 1e-9);
  }
}

TEST(BlockLevels, PassMasks) {
  EXPECT_EQ(level_pass_mask(-1), 0u);
  for (int l = 0; l <= 5; ++l) EXPECT_EQ(level_pass_mask(l), 1u);
  EXPECT_EQ(level_pass_mask(6), 5u);
  EXPECT_EQ(level_pass_mask(7), 15u);
}
