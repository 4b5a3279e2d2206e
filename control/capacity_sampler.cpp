// SPDX-License-Identifier: LGPL-2.1-or-later
// See capacity_sampler.h.
#include "control/capacity_sampler.h"

#include <algorithm>
#include <vector>

#include "control/quantile.h"

namespace balance {

namespace {
// A burst whose span is off by more than this fraction (and two clock ticks)
// from what the capacity estimate predicts is a receiver hiccup (a thread
// that woke late stretches a burst; one that woke late for its first packet
// compresses it), unless kOutlierRun bursts in a row are off the same way.
constexpr double kOutlierFraction = 0.5;
constexpr int kOutlierRun = 3;
}  // namespace

double CapacitySampler::capacity() const {
  if (window_.empty()) return 0.0;
  std::vector<double> v(window_.begin(), window_.end());
  return median_in_place(v.data(), v.size());
}

void CapacitySampler::push(double rate) {
  window_.push_back(cfg_.range.clamp(rate));
  while (window_.size() > cfg_.window) window_.pop_front();
  ++samples_;
}

void CapacitySampler::add(double rate, bool lower_bound, double estimate) {
  if (!(rate > 0.0)) return;
  // An application-limited sample says "at least this much" (BBR's rule).
  if (lower_bound && cfg_.range.clamp(rate) <= estimate) return;
  push(rate);
}

void CapacitySampler::add_burst(double bytes, double recv_span, double span, double ref, double estimate, double now,
                                bool queued, bool sender_spaced) {
  const double res = cfg_.resolution_s;
  // A burst that arrived within one tick says only C > b / tick; it is
  // pooled too, as the tick quantizes short bursts on a slower link the same
  // way.  One that should have taken two ticks or more at the capacity
  // estimate is rather a receiver that read it late and all at once (the
  // outlier rule's case).
  if (recv_span < res && (window_.empty() || bytes / ref < 2.0 * res)) add(bytes / res, true, estimate);
  // Read all at once by a receiver that woke late (a stall batches what
  // arrived during it): no dispersion to measure, and no evidence of a
  // wider link however many come in a row.
  if (recv_span < res && !window_.empty() && bytes / ref >= 2.0 * res) return;
  if (outlier(bytes, span, ref, queued, sender_spaced)) return;
  if (pool_groups_ == 0) pool_since_ = now;
  pool_bytes_ += bytes;
  pool_span_ += span;
  ++pool_groups_;
  if (pool_span_ >= cfg_.min_span_s || pool_groups_ >= cfg_.max_groups) close_pool(estimate);
}

void CapacitySampler::close_stale_pool(double now, double estimate) {
  if (pool_groups_ > 0 && (window_.empty() || now - pool_since_ >= cfg_.max_age_s)) close_pool(estimate);
}

void CapacitySampler::close_pool(double estimate) {
  add(pool_bytes_ / std::max(pool_span_, cfg_.resolution_s), pool_span_ < cfg_.resolution_s, estimate);
  drop_pool();
}

void CapacitySampler::restart(double rate) {
  window_.assign(1, cfg_.range.clamp(rate));
  drop_pool();
}

void CapacitySampler::drop_pool() {
  pool_bytes_ = pool_span_ = 0.0;
  pool_groups_ = 0;
}

bool CapacitySampler::outlier(double bytes, double span, double ref, bool queued, bool sender_spaced) {
  const double res = cfg_.resolution_s;
  const double expected = bytes / ref;
  // Only a burst long enough to time (2 ticks at the capacity estimate) can
  // be judged; shorter ones are the pooling's job.
  if (window_.empty() || expected < 2.0 * res) return false;
  const double band = std::max(kOutlierFraction * expected, 2.0 * res);
  const int dir = span > expected + band ? -1 : span < expected - band ? 1 : 0;
  if (dir == 0) {
    outlier_run_ = 0;
    return false;
  }
  if (dir == 1 && queued) return true;  // batched reads behind a queue: no evidence of a wider link
  // A pair that arrived as it was sent: its one interval is the sender's
  // where a token bucket in front of the link held both packets.  Behind a
  // tc tbf of two packets at 60 kB/s, the pairs of a stream its source held
  // below the link read 15 to 30 times the link, and three in a row
  // restarted the capacity there.  (A pair the link spread, as after a
  // decrease below it, still counts.)
  if (dir == 1 && sender_spaced) return true;
  if (dir != outlier_dir_ || outlier_run_ == 0) {
    outlier_dir_ = dir;
    outlier_run_ = 0;
    outlier_bytes_ = outlier_span_ = 0.0;
  }
  outlier_bytes_ += bytes;
  outlier_span_ += span;
  if (++outlier_run_ >= kOutlierRun) {
    // Not a hiccup: the link changed by more than the factor.
    restart(outlier_bytes_ / std::max(outlier_span_, res));
    ++samples_;
    outlier_run_ = 0;
  }
  return true;
}

}  // namespace balance
