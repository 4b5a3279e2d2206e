// SPDX-License-Identifier: LGPL-2.1-or-later
// finalize_volume: range, automatic window (percentiles), NaN policy and the
// degenerate cases, checked against a sort-based reference.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "io_test_util.h"
#include "render/io/volume.h"

using balance::finalize_volume;
using balance::Volume;
using balance::VolumeError;

namespace {

Volume make(std::vector<float> data) {
  Volume v;
  v.nx = int(data.size());
  v.ny = v.nz = 1;
  v.data = std::move(data);
  v.source = "test";
  return v;
}

// Reference percentiles: sorted finite values at floor(0.005 (n-1)), ceil(0.995 (n-1)).
std::pair<float, float> reference_window(std::vector<float> d) {
  d.erase(std::remove_if(d.begin(), d.end(), [](float x) { return !std::isfinite(x); }), d.end());
  std::sort(d.begin(), d.end());
  const double last = double(d.size() - 1);
  return {d[size_t(std::floor(0.005 * last))], d[size_t(std::ceil(0.995 * last))]};
}

}  // namespace

TEST(VolumeStats, IntegerDataWindowIsExactPercentile) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dist(-1000, 3000);
  std::vector<float> d(20000);
  for (float &x : d) x = float(dist(rng));
  d[5] = 1e6f;  // one hot voxel: must not stretch the window (and puts many
                // distinct values into each histogram bin)
  const auto ref = reference_window(d);
  Volume v = make(d);
  finalize_volume(v);
  EXPECT_EQ(v.max_value, 1e6f);
  EXPECT_EQ(v.window_low, ref.first);
  EXPECT_EQ(v.window_high, ref.second);
  EXPECT_LT(v.window_high, 3001.0f);
}

TEST(VolumeStats, FloatDataWindowIsExactPercentile) {
  std::mt19937 rng(3);
  std::normal_distribution<float> dist(0.0f, 1.0f);
  std::vector<float> d(50000);
  for (float &x : d) x = dist(rng);
  const auto ref = reference_window(d);
  Volume v = make(d);
  finalize_volume(v);
  EXPECT_EQ(v.window_low, ref.first);
  EXPECT_EQ(v.window_high, ref.second);
}

// Above 65536 finite voxels finalize_volume finds the ranks through its
// histogram (below, by nth_element on all of them): the same exact answer.
TEST(VolumeStats, HistogramPathIsExactPercentile) {
  std::mt19937 rng(11);
  std::normal_distribution<float> dist(100.0f, 30.0f);
  std::vector<float> d(200000);
  for (float &x : d) x = std::round(dist(rng) * 4.0f) / 4.0f;  // ties in every bin
  d[17] = -5e7f;
  d[99] = std::nanf("");
  const auto ref = reference_window(d);
  Volume v = make(d);
  finalize_volume(v);
  EXPECT_EQ(v.window_low, ref.first);
  EXPECT_EQ(v.window_high, ref.second);
}

TEST(VolumeStats, SparseVolumeFallsBackToFullRange) {
  std::vector<float> d(10000, 0.0f);
  d[10] = 4.0f;  // 0.01 % of the voxels: both percentiles are 0
  Volume v = make(d);
  finalize_volume(v);
  EXPECT_EQ(v.window_low, 0.0f);
  EXPECT_EQ(v.window_high, 4.0f);
}

TEST(VolumeStats, ConstantVolumeGetsNonZeroWindow) {
  Volume v = make(std::vector<float>(64, 7.0f));
  finalize_volume(v);
  EXPECT_EQ(v.min_value, 7.0f);
  EXPECT_EQ(v.max_value, 7.0f);
  EXPECT_FLOAT_EQ(v.window_low, 3.5f);
  EXPECT_FLOAT_EQ(v.window_high, 10.5f);
  Volume z = make(std::vector<float>(8, 0.0f));
  finalize_volume(z);
  EXPECT_FLOAT_EQ(z.window_low, -0.5f);
  EXPECT_FLOAT_EQ(z.window_high, 0.5f);
  Volume one = make({-3.0f});
  finalize_volume(one);
  EXPECT_LT(one.window_low, one.window_high);
  // At the ends of the float range the window stays finite (fuzz_nifti found
  // a scaled NIfTI file whose window ended at -infinity).
  const float top = std::numeric_limits<float>::max();
  Volume low = make(std::vector<float>(4, -top));
  finalize_volume(low);
  EXPECT_EQ(low.window_low, -top);
  EXPECT_FLOAT_EQ(low.window_high, -top / 2);
  Volume high = make({top});
  finalize_volume(high);
  EXPECT_FLOAT_EQ(high.window_low, top / 2);
  EXPECT_EQ(high.window_high, top);
}

TEST(VolumeStats, NonFiniteExcludedFromStatisticsThenReplaced) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> d;
  for (int i = 0; i < 1000; ++i) d.push_back(float(i));
  for (int i = 0; i < 500; ++i) d.push_back(i % 2 ? nan : -inf);
  const auto ref = reference_window(d);
  Volume v = make(d);
  finalize_volume(v);
  EXPECT_EQ(v.non_finite, 500u);
  EXPECT_EQ(v.min_value, 0.0f);
  EXPECT_EQ(v.max_value, 999.0f);
  EXPECT_EQ(v.window_low, ref.first);
  EXPECT_EQ(v.window_high, ref.second);
  for (size_t i = 1000; i < v.data.size(); ++i) ASSERT_EQ(v.data[i], 0.0f);
}

TEST(VolumeStats, ExtremeFloatRange) {
  Volume v = make({-std::numeric_limits<float>::max(), 0.0f, std::numeric_limits<float>::max()});
  finalize_volume(v);
  EXPECT_EQ(v.window_low, -std::numeric_limits<float>::max());
  EXPECT_EQ(v.window_high, std::numeric_limits<float>::max());
}

TEST(VolumeStats, Errors) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Volume all = make({nan, nan, nan});
  iotest::expect_error<VolumeError>([&] { finalize_volume(all); }, {"test", "no finite voxel", "all 3"});
  Volume wrong = make({1, 2, 3});
  wrong.nx = 2;
  iotest::expect_error<VolumeError>([&] { finalize_volume(wrong); }, {"3 values for 2x1x1"});
  Volume empty;
  EXPECT_THROW(finalize_volume(empty), VolumeError);
}
