#include "control/block_deviation.h"

#include <cmath>

#include "codec/block_levels.h"
#include "control/alpha_grid.h"

namespace balance {

double block_deviation(const float *a, const float *b) {
  double s = 0.0;
  for (int k = 0; k < kBlockPixels; ++k) {
    const double d = static_cast<double>(a[k]) - b[k];
    s += d * d;
  }
  return std::sqrt(s / kBlockPixels);
}

double quantized_block_deviation(const float *a, const float *b, double alpha) {
  alpha = clamp_alpha(alpha);
  double s = 0.0;
  for (int k = 0; k < kBlockPixels; ++k) {
    const double q = alpha * std::round(a[k] / alpha);
    const double d = q - b[k];
    s += d * d;
  }
  return std::sqrt(s / kBlockPixels);
}

}  // namespace balance
