// A bandwidth estimate as a rate to divide by.
//
// An estimate may be missing (0), unbounded (inf) or broken (NaN); a plan
// divides bytes by it.  Such an estimate counts as an unlimited link: the
// rate the estimator and the byte budgets cap every estimate at
// (control/compression_control.h, control/bandwidth_estimator.h), so that a
// transfer time stays finite and a frame on an "unlimited" link takes no
// time worth planning for.
#pragma once

#include <cmath>

namespace balance {

// bytes/s: the largest rate any estimate is taken at.
constexpr double kUnlimitedBandwidth_Bps = 1e13;

// `bytes_per_s` where it is finite and positive, else kUnlimitedBandwidth_Bps.
inline double usable_bandwidth(double bytes_per_s) {
  return std::isfinite(bytes_per_s) && bytes_per_s > 0.0 ? bytes_per_s : kUnlimitedBandwidth_Bps;
}

// Seconds `bytes` take on a link of `bytes_per_s` (usable_bandwidth()).
inline double transfer_time_s(double bytes, double bytes_per_s) { return bytes / usable_bandwidth(bytes_per_s); }

}  // namespace balance
