// Value statistics of a loaded volume: NaN policy, range, automatic window.
//
// Window: the 0.5 and 99.5 percentiles of the finite voxels, so a few outliers
// (scanner spikes, a single hot voxel) do not compress the useful range.  The
// percentile of rank k = p*(n-1) is found with a 65536-bin histogram over
// [min, max] that also records each bin's smallest and largest value: the low
// end takes the smallest value of the bin holding rank floor(k_low), the high
// end the largest value of the bin holding rank ceil(k_high).  For data with
// fewer distinct levels than bins (8/16-bit scans) this is exact; otherwise the
// window is at most one bin width (range/65536) wider than the exact one.
// Degenerate cases: when the percentiles coincide (a volume that is >99% one
// value, e.g. a small object in empty space) the window is the full range; a
// constant volume gets [v - d, v + d] with d = 0.5*max(1, |v|) so the window
// never has zero width.
#include <algorithm>
#include <cmath>
#include <limits>

#include "render/io/volume.h"

namespace balance {

namespace {

// Sets the window from the finite voxels of vol.data (min/max already known).
void compute_window(Volume& vol, size_t finite) {
  const float lo = vol.min_value, hi = vol.max_value;
  if (!(hi > lo)) {
    const float d = 0.5f * std::max(1.0f, std::fabs(lo));
    vol.window_low = lo - d;
    vol.window_high = lo + d;
    return;
  }
  constexpr int kBins = 65536;
  std::vector<uint32_t> count(kBins, 0);
  std::vector<float> bin_min(kBins, std::numeric_limits<float>::infinity());
  std::vector<float> bin_max(kBins, -std::numeric_limits<float>::infinity());
  // Scale in double: (hi - lo) may overflow float for extreme float data.
  const double scale = double(kBins) / (double(hi) - double(lo));
  for (float v : vol.data) {
    if (!std::isfinite(v)) continue;
    int b = int((double(v) - double(lo)) * scale);
    b = std::min(std::max(b, 0), kBins - 1);
    ++count[b];
    bin_min[b] = std::min(bin_min[b], v);
    bin_max[b] = std::max(bin_max[b], v);
  }
  const double last = double(finite - 1);
  const uint64_t rank_low = uint64_t(std::floor(0.005 * last));
  const uint64_t rank_high = uint64_t(std::ceil(0.995 * last));
  float p_low = lo, p_high = hi;
  uint64_t seen = 0;
  bool have_low = false;
  for (int b = 0; b < kBins; ++b) {
    if (count[b] == 0) continue;
    const uint64_t next = seen + count[b];
    if (!have_low && rank_low < next) {
      p_low = bin_min[b];
      have_low = true;
    }
    if (rank_high < next) {
      p_high = bin_max[b];
      break;
    }
    seen = next;
  }
  if (p_high > p_low) {
    vol.window_low = p_low;
    vol.window_high = p_high;
  } else {
    vol.window_low = lo;
    vol.window_high = hi;
  }
}

}  // namespace

void finalize_volume(Volume& vol) {
  const size_t n = vol.data.size();
  if (n == 0 || n != vol.voxel_count())
    throw VolumeError(vol.source + ": volume holds " + std::to_string(n) + " values for " +
                      std::to_string(vol.nx) + "x" + std::to_string(vol.ny) + "x" +
                      std::to_string(vol.nz) + " voxels");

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
    throw VolumeError(vol.source + ": no finite voxel (all " + std::to_string(n) +
                      " values are NaN or Inf)");
  vol.non_finite = bad;
  vol.min_value = lo;
  vol.max_value = hi;

  compute_window(vol, n - bad);
  if (bad > 0)
    for (float& v : vol.data)
      if (!std::isfinite(v)) v = lo;
}

}  // namespace balance

