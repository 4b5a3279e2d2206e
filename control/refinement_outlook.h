// SPDX-License-Identifier: LGPL-2.1-or-later
// The refinement outlook: what more refinement of the frame could still buy
// within the time left.  An extension of the paper's interrupt rule (sec. 3,
// Alg. 1 line 10), which compares sending now (E_now) with sending after the
// next iteration only (E_next).  That one-step view is a hill climb: it stops
// at the first plateau.  At large frame sizes the image-space levels 1..5 are
// such a plateau (a block's error falls little from level 1 to 5 and most at
// the ray-step levels 6 and 7, docs/design/control.md section 6), so a frame with
// seconds of budget stopped after 2 iterations at 1024x600.  The outlook
// extends the lookahead to the end of the budget; the controller consults it
// when the one-step rule would stop (interrupt_control.h), and refinement
// ends only where no reachable state is predicted to be better than sending
// now.
//
// Method.  From the blocks' current features (error_model.h: one set of
// monomials per block, level-ahead fits for every level it can reach), the
// sampling policy is simulated step by step: the block with the highest
// predicted unquantized sigma_r at its simulated level advances one level,
// at advance_cost_rays() (sampling_control.h); the criteria that rank by
// measured sigmas (level-error, error-gradient) are simulated by the
// predicted error, the only thing known of a level not yet rendered;
// level-only by the level.  Horizons R_0 = the next iteration's plan, then
// doubling, up to every block at level 7.  For each horizon reached with the
// steps taken so far:
//   iterations i = ceil(R / rays per iteration),
//   time t = (R / throughput + i x overhead per iteration) x timing margin,
//   bytes = the byte budget after t (compression_control.h),
//   alpha = the size model's alpha for bytes at the frame's frequency count
//           then (or the fixed alpha),
//   E     = sqrt(mean_b term_b(simulated level_b, alpha)^2) (frame_error.h:
//           a block at level 7 now counts its measured floor, if the view
//           has one; a block that only reaches 7 in the simulation, the model).
// A horizon whose frame would not fit even at alpha 10 (or the fixed alpha)
// ends the outlook: later ones are later still.  Cost: one priority-queue
// pass over at most 7 steps per block, and one prediction per block and
// horizon (O(N log N + N H); about 2 ms for the 9600 blocks of a 1024x600
// frame), only when the one-step rule would stop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "control/compression_control.h"
#include "control/error_model.h"
#include "control/sampling_control.h"

namespace balance {

struct OutlookInput {
  BlockView blocks;
  const BlockFeatures *features = nullptr;  // blocks.count entries
  const ErrorModel *model = nullptr;
  SamplingCriterion criterion = SamplingCriterion::PredictedError;
  uint64_t first_rays = 0;          // rays of the next iteration's plan
  uint64_t rays_per_iteration = 0;  // the ray budget of an iteration
  double rays_per_s = 1e6;          // throughput
  double overhead_per_iteration_s = 0.0;
  double timing_margin = 1.0;
  double time_left_s = 0.0;  // of the latency target
  double encode_s = 0.0;
  LinkEstimate link;
  double safety = 0.9;
  const SizeModel *sizes = nullptr;  // null or invalid: sizes unknown
  double fixed_alpha = 0.0;          // > 0: the fixed-quality baseline
};

struct OutlookPoint {
  uint64_t rays = 0;  // refinement beyond the current state
  int iterations = 0;
  double seconds = 0.0;  // time it takes (margin included)
  double alpha = 0.0;
  double bytes = 0.0;  // the byte budget then
  double error = 0.0;  // predicted E of the frame sent then
};

struct Outlook {
  std::vector<OutlookPoint> points;  // in order of increasing rays
  // The point with the lowest error (index into points), or -1 without points.
  int best = -1;
  double best_error() const;
};

// Throws std::invalid_argument for null arrays, features or model.
Outlook refinement_outlook(const OutlookInput &in);

}  // namespace balance
