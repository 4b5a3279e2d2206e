// SPDX-License-Identifier: LGPL-2.1-or-later
// See delay_gradient.h for the math and its sources.
#include "control/delay_gradient.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {
constexpr int kMinPoints = 3;
constexpr int kMaxDeltas = 60;  // libwebrtc kMinNumDeltas: the trend's weight saturates here
constexpr int kDeltaCounterMax = 1000;
constexpr double kMaxAdaptOffsetMs = 15.0;
constexpr double kMaxTimeDeltaMs = 100.0;
constexpr double kMinThresholdMs = 6.0;
constexpr double kGroupMs = 5.0;  // libwebrtc's burst time: its smoothing is per group of this length
constexpr double kMaxThresholdMs = 600.0;
}  // namespace

DelayGradient::DelayGradient(const DelayGradientConfig &config) : cfg_(config) {
  if (cfg_.window < kMinPoints) cfg_.window = kMinPoints;
  if (!(cfg_.smoothing >= 0.0 && cfg_.smoothing < 1.0)) cfg_.smoothing = 0.9;
  if (!(cfg_.threshold_gain > 0.0)) cfg_.threshold_gain = 4.0;
  if (!(cfg_.initial_threshold_ms > 0.0)) cfg_.initial_threshold_ms = 12.5;
  threshold_ = std::clamp(cfg_.initial_threshold_ms, kMinThresholdMs, kMaxThresholdMs);
}

void DelayGradient::reset() {
  points_.clear();
  deltas_ = 0;
  have_first_ = false;
  have_last_arrival_ = false;
  accumulated_ = smoothed_ = 0.0;
  trend_ = prev_trend_ = modified_trend_ = 0.0;
  time_over_ms_ = -1.0;
  overuse_count_ = 0;
  state_ = DelayState::Normal;
}

double DelayGradient::fit_slope() const {
  const double n = static_cast<double>(points_.size());
  double mx = 0.0, my = 0.0;
  for (const auto &p : points_) mx += p.first, my += p.second;
  mx /= n;
  my /= n;
  double num = 0.0, den = 0.0;
  for (const auto &p : points_) {
    num += (p.first - mx) * (p.second - my);
    den += (p.first - mx) * (p.first - mx);
  }
  // All groups arrived at once (within the clock's resolution): no slope to fit.
  return den > 0.0 ? num / den : trend_;
}

void DelayGradient::update(double d_s, double arrival_s, double send_delta_s) {
  if (!std::isfinite(d_s) || !std::isfinite(arrival_s) || !std::isfinite(send_delta_s)) return;
  const double d = d_s * 1e3, arrival = arrival_s * 1e3, send_delta = std::max(0.0, send_delta_s * 1e3);
  deltas_ = std::min(deltas_ + 1, kDeltaCounterMax);
  if (!have_first_) {
    first_arrival_ms_ = arrival;
    have_first_ = true;
  }
  accumulated_ += d;
  // libwebrtc smooths by 0.9 per group at its ~5 ms groups; per 5 ms of
  // arrival time here, so that one group per video frame (50 ms) is not
  // smoothed ten times as long.
  const double dt = have_last_arrival_ ? std::max(0.0, arrival - last_arrival_ms_) : kGroupMs;
  const double a = std::pow(cfg_.smoothing, std::max(dt, 1e-3) / kGroupMs);
  smoothed_ = a * smoothed_ + (1.0 - a) * accumulated_;
  last_arrival_ms_ = arrival;
  have_last_arrival_ = true;
  points_.emplace_back(arrival - first_arrival_ms_, smoothed_);
  while (points_.size() > static_cast<size_t>(cfg_.window)) points_.pop_front();
  if (points_.size() >= static_cast<size_t>(kMinPoints)) trend_ = fit_slope();
  detect(send_delta, arrival);
}

void DelayGradient::detect(double send_delta_ms, double now_ms) {
  if (deltas_ < 2) {
    state_ = DelayState::Normal;
    return;
  }
  modified_trend_ = std::min(deltas_, kMaxDeltas) * trend_ * cfg_.threshold_gain;
  if (modified_trend_ > threshold_) {
    time_over_ms_ = time_over_ms_ < 0.0 ? 0.5 * send_delta_ms : time_over_ms_ + send_delta_ms;
    ++overuse_count_;
    if (time_over_ms_ > cfg_.overuse_time_ms && overuse_count_ > 1 && trend_ >= prev_trend_) {
      time_over_ms_ = 0.0;
      overuse_count_ = 0;
      state_ = DelayState::Overuse;
    }
  } else if (modified_trend_ < -threshold_) {
    time_over_ms_ = -1.0;
    overuse_count_ = 0;
    state_ = DelayState::Underuse;
  } else {
    time_over_ms_ = -1.0;
    overuse_count_ = 0;
    state_ = DelayState::Normal;
  }
  prev_trend_ = trend_;
  adapt_threshold(now_ms);
}

void DelayGradient::adapt_threshold(double now_ms) {
  if (!have_update_time_) {
    last_update_ms_ = now_ms;
    have_update_time_ = true;
  }
  const double m = std::fabs(modified_trend_);
  if (m > threshold_ + kMaxAdaptOffsetMs) {
    last_update_ms_ = now_ms;
    return;
  }
  const double k = m < threshold_ ? cfg_.k_down : cfg_.k_up;
  const double dt = std::clamp(now_ms - last_update_ms_, 0.0, kMaxTimeDeltaMs);
  threshold_ += k * (m - threshold_) * dt;
  threshold_ = std::clamp(threshold_, kMinThresholdMs, kMaxThresholdMs);
  last_update_ms_ = now_ms;
}

}  // namespace balance
