// SPDX-License-Identifier: LGPL-2.1-or-later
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
// Size model.  Compressed size is modelled as a power law in alpha and in
// the frame's number of frequencies n (sum of level_sample_count):
//   log S(alpha, n) = a + b log alpha + c log n.
// Every probe_interval-th iteration the encoder compresses with two alphas
// (probe_alphas() gives a pair bracketing an alpha by a factor 1.6 each
// way): b is the slope through the two points, and c is measured from the
// previous probe of the same frame, c = d(log S - b log alpha) / d(log n),
// when n grew by more than 10 % since (the growth of the encoded frame per
// added frequency: high frequencies of a refined block quantize to fewer
// bytes than the first ones).  a then puts the model through the probe
// pair's centre.  In between probes the last fit is extrapolated to the
// current and the next iteration's n, which is how the model follows the
// frame growing with refinement.  c starts at 1, the conservative value
// (sizes never grow faster than proportionally to n), and is clamped to
// [0.25, 1]; b and c carry over from frame to frame.  Robustness:
//   - sizes are floored at 1 byte before the logarithm (zero sizes);
//   - b is clamped to [-4, 0]; equal alphas, a rising size (non-monotone
//     data) or a NaN slope use the last measured negative slope (initially
//     -1, a typical JPEG exponent);
//   - equal sizes (|log S_a - log S_b| < 1e-3) mean the size does not depend
//     on alpha (an empty or constant frame): b = 0;
//   - alpha_for(budget) solves log budget = a + b log alpha + c log n and
//     clamps to [0.02, 10]; with b = 0 it is 0.02 if the size fits and 10
//     if not; a budget <= 0 gives 10; before the first probe there is no
//     fit and it gives 1 (the controller probes in its first iteration).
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

ByteBudgets byte_budgets(double time_left_s, double next_iteration_s, double encode_s, const LinkEstimate &link,
                         double safety = 0.9);

class SizeModel {
 public:
  SizeModel() = default;

  // Two sizes of the same frame (frequencies = its frequency count).
  void observe(double alpha_a, double bytes_a, double alpha_b, double bytes_b, double frequencies);
  // One size of a frame (e.g. the final encode): keeps b, measures c against
  // the last probe of the frame if n grew, and re-anchors a at the point.
  void observe_point(double alpha, double bytes, double frequencies);

  bool valid() const { return valid_; }
  double slope() const { return b_; }
  double growth() const { return c_; }

  // Predicted size at alpha for a frame with the given frequency count.
  double predict(double alpha, double frequencies) const;
  double alpha_for(double budget_bytes, double frequencies) const;

  // The two alphas to probe with around a current alpha.
  static void probe_alphas(double alpha, double *lo, double *hi);

  // A new frame: its first probe must not be compared with the last frame's
  // for the growth exponent.  The fit itself stays usable until then.
  void new_frame() { have_point_ = false; }

 private:
  bool valid_ = false;
  double a_ = 0.0;       // log bytes at alpha = 1, n = 1
  double b_ = -1.0;      // d log S / d log alpha
  double prior_ = -1.0;  // the last measured (negative) slope
  double c_ = 1.0;       // d log S / d log n
  bool have_point_ = false;
  double point_ln_ = 0.0, point_ls_ = 0.0, point_la_ = 0.0;  // the last probe's centre
};

}  // namespace balance
