// SPDX-License-Identifier: LGPL-2.1-or-later
// See frame_error.h.
#include "control/frame_error.h"

#include <cmath>

#include "codec/block_levels.h"
#include "control/alpha_grid.h"

namespace balance {

double floor_at(const float *floor, double alpha) { return floor_at(floor, alpha_point(alpha).grid); }

double floor_at(const float *floor, const AlphaBracket &alpha) {
  const double v = at_grid(floor, alpha);
  return std::isfinite(v) && v > 0.0 ? v : 0.0;
}

double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        double alpha) {
  return block_frame_term(model, v, f, i, target, alpha_point(alpha));
}

double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        const AlphaPoint &alpha) {
  if (v.floor && v.levels[i] >= kMaxLevel) return floor_at(v.floor + i * kNumAlphas, alpha.grid);
  return model.frame_term(f, target, alpha);
}

}  // namespace balance
