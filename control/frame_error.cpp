// See frame_error.h.
#include "control/frame_error.h"

#include <cmath>

#include "codec/block_levels.h"
#include "control/alpha_grid.h"

namespace balance {

double floor_at(const float *floor, double alpha) {
  const double v = at_grid(floor, alpha_bracket(clamp_alpha(alpha)));
  return std::isfinite(v) && v > 0.0 ? v : 0.0;
}

double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        double alpha) {
  return block_frame_term(model, v, f, i, target, alpha_point(alpha));
}

double block_frame_term(const ErrorModel &model, const BlockView &v, const BlockFeatures &f, size_t i, int target,
                        const AlphaPoint &alpha) {
  if (v.floor && v.levels[i] >= kMaxLevel) {
    const double x = at_grid(v.floor + i * kNumAlphas, alpha.grid);  // floor_at, the bracket found once
    return std::isfinite(x) && x > 0.0 ? x : 0.0;
  }
  return model.frame_term(f, target, alpha);
}

}  // namespace balance
