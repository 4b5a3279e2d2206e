// SPDX-License-Identifier: LGPL-2.1-or-later
// The -best baseline rows: per bandwidth, volraysrc's frame-time swept over
// fractions of T, and the split reported is the best one that keeps enough
// frames within T (a baseline given the whole T for rendering would win in
// quality and lose every frame's deadline).
#pragma once

#include <vector>

namespace balance::eval {

// The share of requests that must be shown within T for a split to count.
constexpr double kTargetShare = 0.95;

struct SplitScore {
  double ms_ssim = 0;        // mean MS-SSIM of the split (NaN: nothing shown)
  double within_target = 0;  // share of requests shown within T (NaN: none requested)
};

struct BestSplit {
  int index = -1;            // into the scores; -1 if there were none
  bool meets_share = false;  // false: no split kept min_share, index has the most frames within T
};

// Highest MS-SSIM among the splits with within_target >= min_share; if none
// has, the one with the most frames within T (ties: higher MS-SSIM, then the
// earlier split).  NaN counts as worst in either comparison.
BestSplit choose_best_split(const std::vector<SplitScore> &scores, double min_share = kTargetShare);

}  // namespace balance::eval
