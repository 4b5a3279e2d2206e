// SPDX-License-Identifier: LGPL-2.1-or-later
// See rate_control.h.
#include "control/rate_control.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {
constexpr double kLossThreshold = 0.1;  // GCC: above, the loss limit falls
constexpr double kLossFree = 0.02;      // GCC: below, it is lifted
// At most one loss decrease per this interval (libwebrtc's
// kBweDecreaseInterval): reports come once per frame, and 20 reports a
// second compounding (1 - p/2) would take any lossy link to the floor
// within a second.
constexpr double kLossInterval_s = 0.3;
}  // namespace

double RateControl::estimate() const {
  double b = base();
  if (have_loss_limit_) b = std::min(b, loss_limit_);
  return range_.clamp(b);
}

void RateControl::follow(double c, bool hold) {
  rate_ = hold && have_rate_ ? std::min(rate_, c) : c;
  have_rate_ = true;
}

void RateControl::decrease(double from) {
  rate_ = range_.clamp(std::min(base(), beta_ * from));
  have_rate_ = true;
  ++overuse_events_;
  ++decreases_;
}

void RateControl::probe(double gain, double dt, double ceiling) {
  if (!have_rate_ || !(dt > 0.0) || !(gain > 1.0) || !(rate_ < ceiling)) return;
  rate_ = range_.clamp(std::min(ceiling, rate_ * std::pow(gain, std::min(dt, 0.2))));
}

void RateControl::apply_loss(double p, double now) {
  if (!std::isfinite(p) || p < 0.0) return;
  p = std::min(p, 1.0);
  if (p > kLossThreshold) {
    if (!have_loss_limit_ || !(now - loss_since_ < kLossInterval_s)) {
      loss_limit_ = range_.clamp(estimate() * (1.0 - 0.5 * p));
      loss_since_ = now;
      ++decreases_;
    }
    have_loss_limit_ = true;
  } else if (p < kLossFree) {
    have_loss_limit_ = false;
  }
}

}  // namespace balance
