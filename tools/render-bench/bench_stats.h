// SPDX-License-Identifier: LGPL-2.1-or-later
// What the render benches report of their runs: the median of repeated timings
// (control/quantile.h's upper median, `empty` when there are none) and the
// PSNR of two RGBA8 images over R, G and B (infinite when they are equal).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "control/quantile.h"

namespace balance {

inline double bench_median(std::vector<double> v, double empty = 0.0) {
  return v.empty() ? empty : upper_median_in_place(v);
}

inline double rgba_psnr(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(a[i]) - b[i];
    se += d * d;
    ++n;
  }
  return se == 0 ? INFINITY : 10 * std::log10(255.0 * 255.0 * n / se);
}

}  // namespace balance
