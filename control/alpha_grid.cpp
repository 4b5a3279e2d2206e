#include "control/alpha_grid.h"

#include <cmath>

namespace balance {

double quality_to_alpha(double quality) {
  if (std::isnan(quality)) return kAlphaMax;
  if (quality < 1.0) quality = 1.0;
  if (quality > 100.0) quality = 100.0;
  return quality >= 50.0 ? (200.0 - 2.0 * quality) / 100.0 : 50.0 / quality;
}

double alpha_to_quality(double alpha) {
  alpha = clamp_alpha(alpha);
  return alpha <= 1.0 ? (200.0 - 100.0 * alpha) / 2.0 : 50.0 / alpha;
}

const std::array<double, kNumAlphas>& alpha_grid() {
  static const std::array<double, kNumAlphas> grid = [] {
    std::array<double, kNumAlphas> g{};
    for (int k = 0; k < kNumAlphas; ++k)
      g[k] = quality_to_alpha(99.0 - k * (99.0 - 5.0) / (kNumAlphas - 1));
    // Pin the ends exactly (floating rounding of the formula).
    g[0] = kAlphaMin;
    g[kNumAlphas - 1] = kAlphaMax;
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
  const auto& g = alpha_grid();
  int k = 0;
  while (k + 2 < kNumAlphas && alpha >= g[k + 1]) ++k;
  const double t = (alpha - g[k]) / (g[k + 1] - g[k]);
  return {k, t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t)};
}

}  // namespace balance
