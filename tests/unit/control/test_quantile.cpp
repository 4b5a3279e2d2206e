// SPDX-License-Identifier: LGPL-2.1-or-later
// control/quantile.h and control/rate_clamp.h: the order statistics the
// controllers take, against sorted copies, and the clamps' edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "control/quantile.h"
#include "control/rate_clamp.h"

namespace balance {
namespace {

std::vector<double> sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Quantile, OrderStatisticsMatchASortedCopy) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (size_t n = 1; n <= 70; ++n) {
    std::vector<double> v(n);
    for (double &x : v) x = std::round(u(rng) * 4.0) / 4.0;  // ties too
    const std::vector<double> s = sorted(v);
    EXPECT_EQ(upper_median(v.data(), n), s[n / 2]) << n;
    for (double q : {0.05, 0.5, 0.9, 0.95, 1.0}) {
      const size_t k = upper_quantile_rank(q, n);
      // The smallest sample with at least q n samples at or below it.
      EXPECT_GE(static_cast<double>(k + 1), q * n - 1e-9) << n << " " << q;
      EXPECT_TRUE(k == 0 || static_cast<double>(k) < q * n) << n << " " << q;
      EXPECT_EQ(upper_quantile(v.data(), n, q), s[k]) << n << " " << q;
    }
    std::vector<double> w = v;
    const double m = median_in_place(w.data(), n);
    EXPECT_EQ(m, n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2])) << n;
  }
}

TEST(Quantile, DeliveryQuantileRanks) {
  // What the frame controller's delivery margin takes: with 5 to 19 samples
  // the largest, with 20 to 32 the second largest (ceil(0.95 n) = n - 1).
  for (size_t n = 5; n <= 19; ++n) EXPECT_EQ(upper_quantile_rank(0.95, n), n - 1) << n;
  for (size_t n = 20; n <= 32; ++n) EXPECT_EQ(upper_quantile_rank(0.95, n), n - 2) << n;
}

TEST(Quantile, RecentSamplesKeepTheLastN) {
  RecentSamples<5> r;
  EXPECT_TRUE(r.empty());
  for (double x : {100.0, 200.0, 1.0, 2.0, 3.0}) r.push(x);
  EXPECT_EQ(r.size(), 5u);
  EXPECT_EQ(r.upper_median(), 3.0);
  for (double x : {4.0, 5.0}) r.push(x);  // 100 and 200 leave
  EXPECT_EQ(r.size(), 5u);
  EXPECT_EQ(r.upper_median(), 3.0);
  EXPECT_EQ(r.upper_quantile(1.0), 5.0);
  EXPECT_EQ(r.order_statistic(0), 1.0);
  r.clear();
  EXPECT_TRUE(r.empty());
  r.push(7.0);
  EXPECT_EQ(r.upper_median(), 7.0);
}

TEST(Quantile, FiniteMedianAndLinearQuantile) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(finite_median({3.0, nan, 1.0, inf, 2.0, 10.0}), 2.5);
  EXPECT_TRUE(std::isnan(finite_median({nan, inf})));
  EXPECT_DOUBLE_EQ(linear_quantile({4.0, 1.0, 3.0, 2.0}, 0.9), 3.7);
  EXPECT_EQ(linear_quantile({4.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
  EXPECT_EQ(linear_quantile({4.0, 1.0, 3.0, 2.0}, 1.0), 4.0);
  EXPECT_TRUE(std::isnan(linear_quantile({}, 0.5)));
}

TEST(RateClamp, UnknownAndUnlimited) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const RateRange r{100.0, 1e13};
  EXPECT_EQ(r.clamp(nan), 100.0);
  EXPECT_EQ(r.clamp(inf), 1e13);
  EXPECT_EQ(r.clamp(-inf), 100.0);
  EXPECT_EQ(r.clamp(5e6), 5e6);
  EXPECT_TRUE(std::isnan(clamp_rate(nan, 1.0, 2.0)));
  EXPECT_EQ(planning_bandwidth(nan, kMaxPlanningBandwidth_Bps), 1e13);
  EXPECT_EQ(planning_bandwidth(-inf, 0.0), 1.0);
  EXPECT_EQ(planning_bandwidth(0.0, 0.0), 1.0);
  EXPECT_EQ(planning_bandwidth(2e6, 0.0), 2e6);
}

}  // namespace
}  // namespace balance
