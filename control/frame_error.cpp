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
  if (v.floor && v.levels[i] >= kMaxLevel) return floor_at(v.floor + i * kNumAlphas, alpha);
  return model.frame_term(f, target, alpha);
}

}  // namespace balance
