// SPDX-License-Identifier: LGPL-2.1-or-later
// See pacer.h for the rule and its source.
#include "control/pacer.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {
PacerConfig sanitize(PacerConfig c) {
  if (!(c.factor >= 0.0) || !std::isfinite(c.factor)) c.factor = 0.0;
  if (!(c.burst_s >= 0.0) || !std::isfinite(c.burst_s)) c.burst_s = 0.0;
  if (!(c.max_wait_s >= 0.0) || !std::isfinite(c.max_wait_s)) c.max_wait_s = 0.0;
  if (c.burst_packets < 1) c.burst_packets = 1;
  if (!(c.early_s >= 0.0) || !std::isfinite(c.early_s)) c.early_s = 0.0;
  if (c.early_packets < 0) c.early_packets = 0;
  if (!(c.pair_window_s >= 0.0) || !std::isfinite(c.pair_window_s)) c.pair_window_s = 0.0;
  return c;
}
}  // namespace

Pacer::Pacer(const PacerConfig &config) : cfg_(sanitize(config)) {}

void Pacer::reset() {
  started_ = false;
  left_ = 0;
}

double Pacer::schedule(double bytes, double now, double rate) {
  if (!std::isfinite(now)) return now;
  if (!(rate > 0.0) || !std::isfinite(rate) || !(bytes > 0.0) || !std::isfinite(bytes)) return now;
  if (!started_) {
    avg_ = peak_ = last_ = now;
    started_ = true;
  }
  double t;
  if (left_ > 0 && now - last_ <= cfg_.pair_window_s) {
    // The rest of a burst: at once.
    t = std::max(now, last_);
    --left_;
  } else {
    t = std::max(now, avg_ - cfg_.burst_s);
    if (cfg_.factor > 0.0) t = std::max(t, peak_);
    t = std::min(t, now + cfg_.max_wait_s);
    left_ = cfg_.burst_packets - 1;
  }
  // A debt beyond what max_wait_s lets the pacer hold is forgotten: it would
  // only hold the packets after a capped one longer.
  avg_ = std::min(std::max(avg_, t), t + cfg_.burst_s + cfg_.max_wait_s) + bytes / rate;
  peak_ = cfg_.factor > 0.0 ? std::min(std::max(peak_, t), t + cfg_.max_wait_s) + bytes / (cfg_.factor * rate) : t;
  last_ = t;
  double early = cfg_.early_s;
  if (cfg_.factor > 0.0) early = std::max(early, cfg_.early_packets * bytes / (cfg_.factor * rate));
  return std::max(now, t - early);
}

}  // namespace balance
