// SPDX-License-Identifier: LGPL-2.1-or-later
// Delay-gradient overuse detection, as Google Congestion Control does it.
//
// Sources: Carlucci, De Cicco, Holmer, Mascolo, "Analysis and Design of the
// Google Congestion Control for Web Real-time Communication (WebRTC)", MMSys
// 2016, and draft-ietf-rmcat-gcc-02 sections 5.1-5.4 (arrival-time model,
// adaptive threshold, overuse detector); the filter is the trendline of
// libwebrtc's TrendlineEstimator (modules/congestion_controller/goog_cc/
// trendline_estimator.cc), which replaced the paper's Kalman filter there.
//
// Input, per packet group i (packets sent as one burst; the caller forms the
// groups): the inter-group delay variation
//   d_i = (t_i - t_{i-1}) - (T_i - T_{i-1})
// with t the group's arrival (receiver clock) and T its send time (sender
// clock), so a queue that grows between two groups makes d positive, a
// draining one negative, whatever the clock offset.  Milliseconds inside,
// as the constants below are in libwebrtc.
//
// Trendline: accumulated delay D_i = sum_{j<=i} d_j, smoothed
//   S_i = a S_{i-1} + (1 - a) D_i,   a = 0.9^(dt_i / 5 ms)
// (libwebrtc: a = 0.9 per group, its groups ~5 ms apart; dt_i is the arrival
// time since the previous group, so one group per video frame is smoothed
// over the same time, not ten times as long), and the least-squares slope
// over the last N = 20 points (x, y) =
// (t_i - t_first, S_i):
//   k = sum (x - mean x)(y - mean y) / sum (x - mean x)^2.
// libwebrtc waits for a full window; here a slope is fitted from 3 points on,
// since with one group per video frame 20 groups are a second (the scaling
// below keeps a slope from few points small).
// Modified trend: m_i = min(n_i, 60) k_i g, n_i the deltas seen, g = 4.
//
// Adaptive threshold gamma (draft section 5.4; libwebrtc's constants):
//   gamma_i = gamma_{i-1} + dt K (|m_i| - gamma_{i-1}),
//   K = k_up = 0.0087 when |m_i| > gamma_{i-1}, k_down = 0.039 otherwise,
//   dt = min(time since the last update, 100 ms), gamma in [6, 600] ms, and no
//   update when |m_i| > gamma + 15 ms (a spike must not raise the threshold).
// It rises with the noise of the path, so that self-inflicted jitter does not
// read as overuse, and falls back when the path is quiet.
//
// Hypothesis (libwebrtc's Detect): overuse once m > gamma for more than
// 10 ms of send time (counting half the first group's send delta) over at
// least two groups, with a slope that is not falling; underuse while
// m < -gamma; normal otherwise.  Overuse stays signalled while m > gamma.
#pragma once

#include <cstddef>
#include <deque>
#include <utility>

namespace balance {

enum class DelayState { Normal = 0, Overuse, Underuse };

struct DelayGradientConfig {
  int window = 20;              // N groups in the least-squares fit
  double smoothing = 0.9;       // a per 5 ms
  double threshold_gain = 4.0;  // g
  double initial_threshold_ms = 12.5;
  double k_up = 0.0087;
  double k_down = 0.039;
  double overuse_time_ms = 10.0;
};

class DelayGradient {
 public:
  explicit DelayGradient(const DelayGradientConfig &config = {});

  // One group: its delay variation d (s), its arrival time (receiver clock, s)
  // and the send-time delta to the previous group (s).  Non-finite input is
  // ignored.
  void update(double delay_variation_s, double arrival_s, double send_delta_s);
  // Forgets the trend (a stream that paused past the timeout); the threshold stays.
  void reset();

  DelayState state() const { return state_; }
  double threshold_ms() const { return threshold_; }
  double modified_trend_ms() const { return modified_trend_; }
  double slope() const { return trend_; }

 private:
  double fit_slope() const;
  void detect(double send_delta_ms, double now_ms);
  void adapt_threshold(double now_ms);

  DelayGradientConfig cfg_;
  std::deque<std::pair<double, double>> points_;  // (arrival - first arrival, smoothed delay), ms
  int deltas_ = 0;
  bool have_first_ = false;
  double first_arrival_ms_ = 0.0;
  bool have_last_arrival_ = false;
  double last_arrival_ms_ = 0.0;
  double accumulated_ = 0.0, smoothed_ = 0.0;
  double trend_ = 0.0, prev_trend_ = 0.0, modified_trend_ = 0.0;
  double threshold_;
  bool have_update_time_ = false;
  double last_update_ms_ = 0.0;
  double time_over_ms_ = -1.0;
  int overuse_count_ = 0;
  DelayState state_ = DelayState::Normal;
};

}  // namespace balance
