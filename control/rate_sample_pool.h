// SPDX-License-Identifier: LGPL-2.1-or-later
// TCP's delivery-rate samples of a frame interval pooled into one: their median.
//
// The kernel's rate samples (TCP_INFO tcpi_delivery_rate, gst/balance_tcp_feedback.h)
// of one frame interval are one sample: the reads of a frame's decisions see
// several acknowledgements of the same burst, and a burst whose samples all
// read high would otherwise fill the estimator's median window on its own
// (measured: single backlogged samples up to 35 times a 300 kB/s tbf link).  On
// a slow link a frame brings one sample or none, each from two or three
// segments (quartiles 1.0 and 1.5 of a 150 kB/s link), so the pool spans frames
// until it holds kCount samples or its first is kMaxAge_s old.
//
//   per read of the socket:  pool.add(rate, now);          // backlogged samples only
//   at a frame's end:        if (auto r = pool.close(now)) estimator.on_transport({..., *r, ...}, now);
//
// The pooled sample is the median of the pool (the upper one of an even
// count).  Rates that are not finite and positive are not pooled.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace balance {

class RateSamplePool {
 public:
  static constexpr size_t kCount = 3;
  static constexpr double kMaxAge_s = 0.5;

  void add(double rate_Bps, double now_s);

  // The pooled sample when the pool is full or old enough (then it starts
  // anew); nothing otherwise.
  std::optional<double> close(double now_s);

  size_t size() const { return rates_.size(); }

 private:
  std::vector<double> rates_;
  double since_s_ = 0.0;  // when the first sample of the pool came
};

}  // namespace balance
