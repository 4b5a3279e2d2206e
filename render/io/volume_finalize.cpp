// SPDX-License-Identifier: LGPL-2.1-or-later
// Value statistics of a loaded volume: NaN policy, range, automatic window.
//
// Window: the 0.5 and 99.5 percentiles of the finite voxels, so a few outliers
// (scanner spikes, a single hot voxel) do not compress the useful range.  With
// n finite voxels sorted, the low end is the value of rank floor(0.005 (n-1)),
// the high end that of rank ceil(0.995 (n-1)) (0-based).  They are found
// exactly in O(n) without sorting: a 65536-bin histogram over [min, max]
// locates the bin of each rank, a second pass collects that bin's values and
// nth_element picks the rank inside it (volumes of at most 65536 finite voxels
// skip the histogram: nth_element on all of them).
// Degenerate cases: when the percentiles coincide (a volume that is >99% one
// value, e.g. a small object in empty space) the window is the full range; a
// constant volume gets [v - d, v + d] with d = 0.5*max(1, |v|), clamped to the
// float range, so the window never has zero width and stays finite.
#include <algorithm>
#include <cmath>
#include <limits>

#include "render/io/volume.h"

namespace balance {

namespace {

// The percentiles as the window, or the full range where they coincide.
void set_window(Volume &vol, float p_low, float p_high) {
  if (p_high > p_low) {
    vol.window_low = p_low;
    vol.window_high = p_high;
  } else {
    vol.window_low = vol.min_value;
    vol.window_high = vol.max_value;
  }
}

// Sets the window from the finite voxels of vol.data (min/max already known).
void compute_window(Volume &vol, size_t finite) {
  const float lo = vol.min_value, hi = vol.max_value;
  if (!(hi > lo)) {
    // In double and clamped to the float range: around +-FLT_MAX the window's
    // far end overflowed to infinity (found by fuzz_nifti).
    const double v = lo, d = 0.5 * std::max(1.0, std::fabs(v));
    const double top = std::numeric_limits<float>::max();
    vol.window_low = float(std::max(v - d, -top));
    vol.window_high = float(std::min(v + d, top));
    return;
  }
  const double last = double(finite - 1);
  const uint64_t rank_low = uint64_t(std::floor(0.005 * last));
  const uint64_t rank_high = uint64_t(std::ceil(0.995 * last));
  constexpr int kBins = 65536;
  if (finite <= size_t(kBins)) {
    // Few voxels: their order statistics directly, which costs less than
    // clearing the histogram (and is the same exact answer).
    std::vector<float> v;
    v.reserve(finite);
    for (float x : vol.data)
      if (std::isfinite(x)) v.push_back(x);
    std::nth_element(v.begin(), v.begin() + long(rank_low), v.end());
    const float p_low = v[size_t(rank_low)];
    std::nth_element(v.begin(), v.begin() + long(rank_high), v.end());
    set_window(vol, p_low, v[size_t(rank_high)]);
    return;
  }
  // Scale in double: (hi - lo) may overflow float for extreme float data.
  const double scale = double(kBins) / (double(hi) - double(lo));
  auto bin_of = [&](float v) {
    const int b = int((double(v) - double(lo)) * scale);
    return std::min(std::max(b, 0), kBins - 1);
  };
  std::vector<uint64_t> count(kBins, 0);
  for (float v : vol.data)
    if (std::isfinite(v)) ++count[size_t(bin_of(v))];
  // Bins holding the two ranks, and the ranks within them.
  int bin_low = -1, bin_high = -1;
  uint64_t in_low = 0, in_high = 0, seen = 0;
  for (int b = 0; b < kBins && bin_high < 0; ++b) {
    const uint64_t next = seen + count[size_t(b)];
    if (bin_low < 0 && rank_low < next) {
      bin_low = b;
      in_low = rank_low - seen;
    }
    if (rank_high < next) {
      bin_high = b;
      in_high = rank_high - seen;
    }
    seen = next;
  }
  // Second pass: exact order statistics inside the two bins.
  std::vector<float> low_vals, high_vals;
  low_vals.reserve(size_t(count[size_t(bin_low)]));
  if (bin_high != bin_low) high_vals.reserve(size_t(count[size_t(bin_high)]));
  for (float v : vol.data) {
    if (!std::isfinite(v)) continue;
    const int b = bin_of(v);
    if (b == bin_low)
      low_vals.push_back(v);
    else if (b == bin_high)
      high_vals.push_back(v);
  }
  std::vector<float> &hv = bin_high == bin_low ? low_vals : high_vals;
  std::nth_element(low_vals.begin(), low_vals.begin() + long(in_low), low_vals.end());
  const float p_low = low_vals[size_t(in_low)];
  std::nth_element(hv.begin(), hv.begin() + long(in_high), hv.end());
  set_window(vol, p_low, hv[size_t(in_high)]);
}

}  // namespace

void finalize_volume(Volume &vol) {
  const size_t n = vol.data.size();
  if (n == 0 || n != vol.voxel_count())
    throw VolumeError(vol.source + ": volume holds " + std::to_string(n) + " values for " + std::to_string(vol.nx) +
                      "x" + std::to_string(vol.ny) + "x" + std::to_string(vol.nz) + " voxels");

  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  size_t bad = 0;
  for (float v : vol.data) {
    if (!std::isfinite(v)) {
      ++bad;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (bad == n)
    throw VolumeError(vol.source + ": no finite voxel (all " + std::to_string(n) + " values are NaN or Inf)");
  vol.non_finite = bad;
  vol.min_value = lo;
  vol.max_value = hi;

  compute_window(vol, n - bad);
  if (bad > 0)
    for (float &v : vol.data)
      if (!std::isfinite(v)) v = lo;
}

}  // namespace balance
