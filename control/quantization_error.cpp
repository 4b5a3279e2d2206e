// SPDX-License-Identifier: LGPL-2.1-or-later
// See quantization_error.h.
#include "control/quantization_error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "codec/encoder.h"

namespace balance {

double sampled_quantization_error(const Encoder &enc, double alpha, size_t max_blocks) {
  const size_t n = enc.block_count();
  if (n == 0 || !(alpha > 0.0) || !std::isfinite(alpha)) return 0.0;  // no quantizer to measure
  const size_t stride = std::max<size_t>(1, n / std::max<size_t>(1, max_blocks));
  double sum = 0.0;
  size_t used = 0;
  const float inv = static_cast<float>(1.0 / alpha);
  float w[64];
  for (size_t b = 0; b < n; b += stride, ++used) {
    enc.weighted_frequencies(b, 0, w);
    for (float v : w) {
      const float x = v * inv;
      const float e = static_cast<float>(static_cast<int32_t>(x + (x >= 0.0f ? 0.5f : -0.5f))) - x;
      sum += static_cast<double>(e) * e;
    }
  }
  const double r = alpha * std::sqrt(sum / (64.0 * static_cast<double>(used)));
  return std::isfinite(r) ? r : 0.0;
}

}  // namespace balance
