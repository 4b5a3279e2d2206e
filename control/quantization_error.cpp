// SPDX-License-Identifier: LGPL-2.1-or-later
// See quantization_error.h.
#include "control/quantization_error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "codec/encoder.h"
#include "codec/quant_tables.h"
#include "control/alpha_grid.h"

namespace balance {

double sampled_quantization_error(const Encoder &enc, double alpha, size_t max_blocks) {
  const size_t n = enc.block_count();
  if (n == 0 || !(alpha > 0.0) || !std::isfinite(alpha)) return 0.0;  // no quantizer to measure
  const size_t stride = std::max<size_t>(1, n / std::max<size_t>(1, max_blocks));
  double sum = 0.0;
  size_t used = 0;
  // The steps the codec takes at alpha: it clamps alpha to its range first.
  const std::array<float, 64> step = luma_weighted_steps(static_cast<float>(clamp_alpha(alpha)));
  std::array<float, 64> inv;
  for (int k = 0; k < 64; ++k) inv[k] = 1.0f / step[k];
  float w[64];
  for (size_t b = 0; b < n; b += stride, ++used) {
    enc.weighted_frequencies(b, 0, w);
    for (int k = 0; k < 64; ++k) {
      const float x = w[k] * inv[k];
      const float e = (static_cast<float>(static_cast<int32_t>(x + (x >= 0.0f ? 0.5f : -0.5f))) - x) * step[k];
      sum += static_cast<double>(e) * e;
    }
  }
  const double r = std::sqrt(sum / (64.0 * static_cast<double>(used)));
  return std::isfinite(r) ? r : 0.0;
}

}  // namespace balance
