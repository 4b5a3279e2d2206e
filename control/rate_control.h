// SPDX-License-Identifier: LGPL-2.1-or-later
// The rate decision of the bandwidth estimator: GCC's AIMD (draft-ietf-
// rmcat-gcc-02 section 5.5) with the measured capacity as the ceiling of
// the increase, and GCC's loss-based limit (section 6).
//   overuse:                          B <- min(B, beta R)   (R: what the link delivered)
//   underuse while a queue stands:    B <- min(B, C)        (it drains; hold)
//   otherwise:                        B <- C                (the capacity estimate)
//   no dispersion in a report, no queue: B <- min(P, B g^dt) (a probe; the caller's P, g)
//   fraction lost p > 0.1:            L <- min(L, B) (1 - p / 2), at most once per 0.3 s
//   p < 0.02:                         L lifted
// The estimate is min(B, L), clamped; before any feedback B is the start
// value.  docs/design/bandwidth-estimation.md, section 7.
#pragma once

#include <cstdint>

#include "control/rate_clamp.h"

namespace balance {

class RateControl {
 public:
  RateControl(RateRange range, double decrease_factor) : range_(range), beta_(decrease_factor) {}

  // The configured start / fallback value: NaN is "unknown" (the range's
  // minimum), +inf "unlimited" (its maximum).
  void set_start(double bytes_per_s) { start_ = std::isnan(bytes_per_s) ? range_.min : range_.clamp(bytes_per_s); }
  double start() const { return start_; }

  // Whether feedback set B or L.
  bool measured() const { return have_rate_ || have_loss_limit_; }
  // B, the loss limit apart (the start value before feedback).
  double base() const { return have_rate_ ? rate_ : start_; }
  // min(B, L), clamped.
  double estimate() const;

  // B <- c, or min(B, c) when holding for a queue to drain.
  void follow(double capacity_Bps, bool hold = false);
  // Overuse: B <- min(B, beta from).
  void decrease(double from_Bps);
  // No measurement of the link in a report, no queue: B <- min(ceiling,
  // B g^dt), dt at most 0.2 s (a probe back towards what the link gave).
  void probe(double gain_per_s, double dt_s, double ceiling_Bps);
  void apply_loss(double fraction_lost, double now_s);

  uint64_t overuse_events() const { return overuse_events_; }
  // Decreases: overuse and loss limits.
  uint64_t decreases() const { return decreases_; }

 private:
  RateRange range_;
  double beta_;
  double start_ = 0.0;
  double rate_ = 0.0;  // B; meaningful once have_rate_
  bool have_rate_ = false;
  double loss_limit_ = 0.0;  // L; meaningful while have_loss_limit_
  bool have_loss_limit_ = false;
  double loss_since_ = 0.0;  // its last decrease
  uint64_t overuse_events_ = 0, decreases_ = 0;
};

}  // namespace balance
