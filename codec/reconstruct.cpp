// SPDX-License-Identifier: LGPL-2.1-or-later
// The decoder's reconstruction (reconstruct.h).
#include "codec/reconstruct.h"

#include <vector>

#include "codec/color.h"
#include "codec/fast_dct.h"
#include "codec/quant_tables.h"

namespace balance {

void dequant_multipliers(float alpha, float *out) {
  const QuantSteps steps = quant_steps(alpha);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 64; ++k) out[c * 64 + (k % 8) * 8 + k / 8] = steps.channel(c)[k] * aan_scale()[k] / 8.0f;
}

void reconstruct_frame(int width, int height, const int16_t *coef, float alpha, uint8_t *rgba, size_t stride) {
  const int bx = (width + 7) / 8, by = (height + 7) / 8, pw = bx * 8;
  float mult[3 * 64];
  dequant_multipliers(alpha, mult);
  std::vector<float> strip(static_cast<size_t>(3) * pw * 8);
  float *planes[3] = {strip.data(), strip.data() + pw * 8, strip.data() + 2 * pw * 8};
  int16_t t[64];
  for (int byi = 0; byi < by; ++byi) {
    for (int bxi = 0; bxi < bx; ++bxi) {
      const size_t b = static_cast<size_t>(byi) * bx + bxi;
      for (int c = 0; c < 3; ++c) {
        const int16_t *q = coef + (b * 3 + c) * 64;
        for (int k = 0; k < 64; ++k) t[(k % 8) * 8 + k / 8] = q[k];
        inverse_dct_8x8(t, mult + c * 64, planes[c] + bxi * 8, pw);
      }
    }
    ycbcr_strip_to_rgba(planes[0], planes[1], planes[2], pw, width, height, byi * 8, rgba, stride);
  }
}

}  // namespace balance
