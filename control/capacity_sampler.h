// SPDX-License-Identifier: LGPL-2.1-or-later
// Link capacity from burst dispersion (packet-pair / train dispersion; BBR's
// delivery rate, Cardwell et al. 2016).  A burst sent faster than the
// bottleneck leaves it spaced by packet size / capacity, whatever the
// stream's average rate, so a group of b bytes over a span max(R, S) says
// C = b / max(R, S).  Samples are ratios of sums, C_j = sum b / sum max(R, S),
// over groups pooled until their spans add up to min_span_s (the receive
// clock's rounding error of a difference is unbiased, so it averages out),
// max_groups groups or max_age_s; the capacity estimate is the median of
// the last `window` samples.  A burst whose span is off from b / C by more
// than half (and two ticks) is a receiver hiccup and stays out of the pool,
// unless three in a row are off the same way: then the link changed and
// their pooled rate replaces the samples (a wider link only while no queue
// stands in front of it, and not from pairs that arrived as they were
// sent).  A burst read within one tick that should have taken two or more
// is a receiver's batched read: no sample.  Lower bounds ("at least this
// much": an application-limited group, a burst within one tick) enter only
// above the current rate estimate.  The rules' measurements:
// docs/design/bandwidth-estimation.md, section 7.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "control/rate_clamp.h"

namespace balance {

struct CapacitySamplerConfig {
  RateRange range;               // every sample is clamped to it
  size_t window = 5;             // samples the median is taken of, >= 1
  double resolution_s = 250e-6;  // the receive clock's tick, > 0
  double min_span_s = 0.0025;    // pooled spans of one sample
  int max_groups = 16;           // groups of one sample
  double max_age_s = 0.5;        // a pool this old closes with its report
};

class CapacitySampler {
 public:
  explicit CapacitySampler(const CapacitySamplerConfig &config) : cfg_(config) {}

  bool empty() const { return window_.empty(); }
  // Samples in the window (at most the configured window).
  size_t size() const { return window_.size(); }
  // The median of the samples (the mean of the middle two of an even count); 0 before any.
  double capacity() const;
  // Samples that entered, and restarts of the window by a changed link.
  uint64_t samples() const { return samples_; }

  // A measured rate (a lower bound enters only above `estimate`, the rate
  // the estimator currently offers); non-positive rates are ignored.
  void add(double rate_Bps, bool lower_bound, double estimate_Bps);
  // The same, a measured sample of any size (a transport's backlogged rate).
  void push(double rate_Bps);
  // A link-paced group: b bytes delivered over the receive span R, span =
  // max(R, S); ref the rate its own burst is timed against.
  // `queued`: a standing queue is in front of the link, so it cannot have
  // got wider (a wider one would drain it): bursts read faster than the
  // estimate are then a receiver's batched reads and stay out.
  // `sender_spaced`: a pair that arrived as the sender spaced it (its receive
  // span within a tick of its send span); read faster, it stays out too: its
  // one interval is the sender's where a token bucket passed both at once.
  void add_burst(double bytes, double recv_span, double span, double ref_Bps, double estimate_Bps, double now,
                 bool queued = false, bool sender_spaced = false);
  // Closes the pool in progress if it is older than max_age_s or there is
  // no sample yet (a noisy measurement beats the configured guess).
  void close_stale_pool(double now, double estimate_Bps);
  // The link changed: `rate` is its only sample, the pool of the old link is dropped.
  void restart(double rate_Bps);
  void drop_pool();

 private:
  bool outlier(double bytes, double span, double ref, bool queued, bool sender_spaced);
  void close_pool(double estimate);

  CapacitySamplerConfig cfg_;
  std::deque<double> window_;
  uint64_t samples_ = 0;
  // The pooled sample in progress.
  double pool_bytes_ = 0.0, pool_span_ = 0.0, pool_since_ = 0.0;
  int pool_groups_ = 0;
  // Bursts far off the capacity estimate, in a row and the same way.
  int outlier_run_ = 0, outlier_dir_ = 0;
  double outlier_bytes_ = 0.0, outlier_span_ = 0.0;
};

}  // namespace balance
