// SPDX-License-Identifier: LGPL-2.1-or-later
#include "control/alpha_grid.h"

#include <cmath>

namespace balance {

namespace {
// The continuous scale the grid samples (alpha_grid.h); not a user-facing mapping.
double grid_alpha(double quality) { return quality >= 50.0 ? (200.0 - 2.0 * quality) / 100.0 : 50.0 / quality; }
}  // namespace

const std::array<double, kNumAlphas> &alpha_grid() {
  static const std::array<double, kNumAlphas> grid = [] {
    std::array<double, kNumAlphas> g{};
    for (int k = 0; k < kNumAlphas; ++k) g[k] = grid_alpha(99.0 - k * (99.0 - 5.0) / (kNumAlphas - 1));
    // The paper's ends exactly (floating rounding of the formula); the range
    // clamp_alpha() keeps to is the codec's float32 one, which holds them.
    g[0] = 0.02;
    g[kNumAlphas - 1] = 10.0;
    return g;
  }();
  return grid;
}

double clamp_alpha(double alpha) {
  if (std::isnan(alpha)) return kAlphaMax;
  if (alpha < kAlphaMin) return kAlphaMin;
  if (alpha > kAlphaMax) return kAlphaMax;
  return alpha;
}

AlphaBracket alpha_bracket(double alpha) {
  alpha = clamp_alpha(alpha);
  const auto &g = alpha_grid();
  int k = 0;
  while (k + 2 < kNumAlphas && alpha >= g[k + 1]) ++k;
  const double t = (alpha - g[k]) / (g[k + 1] - g[k]);
  return {k, t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t)};
}

AlphaPoint alpha_point(double alpha) {
  const double a = clamp_alpha(alpha);
  return {a, alpha_bracket(a)};
}

}  // namespace balance
