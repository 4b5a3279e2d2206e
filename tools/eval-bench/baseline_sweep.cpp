// SPDX-License-Identifier: LGPL-2.1-or-later
// See baseline_sweep.h.
#include "tools/eval-bench/baseline_sweep.h"

#include <cmath>

namespace balance::eval {
namespace {

// a > b with NaN below everything.
bool better(double a, double b) {
  if (std::isnan(a)) return false;
  if (std::isnan(b)) return true;
  return a > b;
}

}  // namespace

BestSplit choose_best_split(const std::vector<SplitScore> &scores, double min_share) {
  BestSplit best;
  for (size_t i = 0; i < scores.size(); ++i) {
    const SplitScore &s = scores[i];
    // NaN >= x is false: a split without requests never meets the share.
    if (!(s.within_target >= min_share)) continue;
    if (best.index < 0 || better(s.ms_ssim, scores[best.index].ms_ssim)) best.index = static_cast<int>(i);
  }
  if (best.index >= 0) {
    best.meets_share = true;
    return best;
  }
  for (size_t i = 0; i < scores.size(); ++i) {
    const SplitScore &s = scores[i];
    if (best.index < 0) {
      best.index = static_cast<int>(i);
      continue;
    }
    const SplitScore &b = scores[best.index];
    const bool tie = s.within_target == b.within_target || (std::isnan(s.within_target) && std::isnan(b.within_target));
    if (better(s.within_target, b.within_target) || (tie && better(s.ms_ssim, b.ms_ssim)))
      best.index = static_cast<int>(i);
  }
  return best;
}

}  // namespace balance::eval
