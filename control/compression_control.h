// Compression control (paper, sec. 3, Alg. 1 lines 5-7): the byte budgets
// for sending the frame now and after the next iteration, and the alpha
// whose compressed size meets each.
//
// Byte budgets.  With B the bandwidth estimate (bytes/s), L the one-way
// latency estimate, s a safety factor (< 1, absorbs estimation error),
// t_enc the time to finish encoding and hand the frame to the network,
// T = t-bar - t the time left of the target frame latency t-bar at elapsed
// time t, and dt the expected duration of the next iteration:
//   bytes_now  = s B max(0, T - t_enc - L)
//   bytes_next = s B max(0, T - dt - t_enc - L)
// All in double; B is clamped to [1, 1e13] bytes/s, so "unlimited" stays
// finite and a zero bandwidth gives zero budgets (then alpha = 10).
//
// Size model.  Compressed size is modelled as a power law in alpha, scaled
// with the frame's number of frequencies n (sum of level_sample_count):
//   log S(alpha, n) = a + b log alpha + log n.
// Every probe_interval-th iteration the encoder compresses with two alphas
// (probe_alphas() gives a pair bracketing the current alpha by a factor 1.6
// each way), and a, b are refitted through the two points; in between, the
// last fit is extrapolated to the current (and next) frequency count, which
// is how the model follows the frame growing with refinement.  Robustness:
//   - sizes are floored at 1 byte before the logarithm (zero sizes);
//   - b is clamped to [-4, 0]; equal alphas, a rising size (non-monotone
//     data) or a NaN slope use the last measured negative slope (initially
//     -1, a typical JPEG exponent) and refit only a through the geometric
//     mean point;
//   - equal sizes (|log S_a - log S_b| < 1e-3) mean the size does not depend
//     on alpha (an empty or constant frame): b = 0;
//   - alpha_for(budget) solves log budget = a + b log alpha + log n and clamps
//     to [0.02, 10]; with b = 0 it is 0.02 if the size fits and 10 if not; a
//     budget <= 0 gives 10; before the first probe there is no fit and it
//     gives 1 (the controller probes in its first iteration).  A fit
//     outlives its frame: the next frame starts from it (and its slope is
//     the prior for the next probe) until that frame's first probe.
#pragma once

#include <cstdint>

#include "control/alpha_grid.h"

namespace balance {

struct LinkEstimate {
  double bandwidth_Bps = 2e6;  // bytes per second
  double latency_s = 0.005;    // one way
};

struct ByteBudgets {
  double now = 0.0;
  double next = 0.0;
};

ByteBudgets byte_budgets(double time_left_s, double next_iteration_s, double encode_s,
                         const LinkEstimate& link, double safety = 0.9);

class SizeModel {
 public:
  SizeModel() = default;

  // Two sizes of the same frame (frequencies = its frequency count).
  void observe(double alpha_a, double bytes_a, double alpha_b, double bytes_b,
               double frequencies);
  bool valid() const { return valid_; }
  double slope() const { return b_; }

  // Predicted size at alpha for a frame with the given frequency count.
  double predict(double alpha, double frequencies) const;
  double alpha_for(double budget_bytes, double frequencies) const;

  // The two alphas to probe with around a current alpha.
  static void probe_alphas(double alpha, double* lo, double* hi);

 private:
  bool valid_ = false;
  double a_ = 0.0;   // log bytes per frequency at alpha = 1
  double b_ = -1.0;      // d log S / d log alpha
  double prior_ = -1.0;  // the last measured (negative) slope
};

}  // namespace balance
