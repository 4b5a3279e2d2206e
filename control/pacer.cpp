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
  return c;
}
}  // namespace

Pacer::Pacer(const PacerConfig &config) : cfg_(sanitize(config)) {}

void Pacer::reset() { started_ = false; }

double Pacer::schedule(double bytes, double now, double rate) {
  if (!std::isfinite(now)) return now;
  if (!(rate > 0.0) || !std::isfinite(rate) || !(bytes > 0.0) || !std::isfinite(bytes)) return now;
  if (!started_) {
    avg_ = peak_ = now;
    started_ = true;
  }
  double t = std::max(now, avg_ - cfg_.burst_s);
  if (cfg_.factor > 0.0) t = std::max(t, peak_);
  t = std::min(t, now + cfg_.max_wait_s);
  // A debt beyond what max_wait_s lets the pacer hold is forgotten: it would
  // only hold the packets after a capped one longer.
  avg_ = std::min(std::max(avg_, t), t + cfg_.burst_s + cfg_.max_wait_s) + bytes / rate;
  peak_ = cfg_.factor > 0.0 ? t + bytes / (cfg_.factor * rate) : t;
  return t;
}

}  // namespace balance
