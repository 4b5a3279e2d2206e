// SPDX-License-Identifier: LGPL-2.1-or-later
// Rates held to a range: bandwidths (bytes/s) and throughputs (rays/s).
// One clamp for every estimate in control/, so that "unknown" (NaN) and
// "unlimited" (+inf) mean the same everywhere:
//   clamp_rate(r, lo, hi)     r held to [lo, hi]; NaN stays NaN
//   RateRange::clamp(r)       the same, NaN read as lo (a conservative "unknown")
//   planning_bandwidth(B, u)  B held to [1, 1e13] bytes/s, a non-finite B read
//                             as u first: "unlimited" stays finite, so a byte
//                             budget B x time is finite, and a zero bandwidth
//                             still divides
//   usable_bandwidth(B)       B where finite and positive, else "unlimited"
//                             (kMaxPlanningBandwidth_Bps): a missing, broken or
//                             unbounded estimate as a rate to divide by, so a
//                             transfer time stays finite and a frame on an
//                             unlimited link takes no time worth planning for
#pragma once

#include <cmath>

namespace balance {

// Bounds of a link bandwidth that budgets and transfer times are computed with.
constexpr double kMinPlanningBandwidth_Bps = 1.0, kMaxPlanningBandwidth_Bps = 1e13;

inline double clamp_rate(double r, double lo, double hi) { return r < lo ? lo : (r > hi ? hi : r); }

struct RateRange {
  double min = 0.0, max = 0.0;  // min <= max
  double clamp(double r) const { return std::isnan(r) ? min : clamp_rate(r, min, max); }
};

inline double planning_bandwidth(double bandwidth_Bps, double if_not_finite) {
  return clamp_rate(std::isfinite(bandwidth_Bps) ? bandwidth_Bps : if_not_finite, kMinPlanningBandwidth_Bps,
                    kMaxPlanningBandwidth_Bps);
}

// bytes/s: the largest rate any estimate is taken at.
constexpr double kUnlimitedBandwidth_Bps = kMaxPlanningBandwidth_Bps;

inline double usable_bandwidth(double bytes_per_s) {
  return std::isfinite(bytes_per_s) && bytes_per_s > 0.0 ? bytes_per_s : kUnlimitedBandwidth_Bps;
}

// Seconds `bytes` take on a link of `bytes_per_s` (usable_bandwidth()).
inline double transfer_time_s(double bytes, double bytes_per_s) { return bytes / usable_bandwidth(bytes_per_s); }

}  // namespace balance
