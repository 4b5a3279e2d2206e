// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/quant_tables.h"

#include <algorithm>
#include <cmath>

namespace balance {

const std::array<int, 64> kLumaTable = {16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
                                        14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
                                        18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
                                        49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};

const std::array<int, 64> kChromaTable = {17, 18, 24, 47, 99, 99, 99, 99, 18, 21, 26, 66, 99, 99, 99, 99,
                                          24, 26, 56, 99, 99, 99, 99, 99, 47, 66, 99, 99, 99, 99, 99, 99,
                                          99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99,
                                          99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99};

float alpha_from_quality(int quality) {
  quality = std::clamp(quality, 1, 100);
  // libjpeg's integer scale (5000 / q truncates), so that a quality means the
  // same steps here as in jpegenc; equals 50 / q wherever q divides 5000.
  const int scale = quality < 50 ? 5000 / quality : 200 - 2 * quality;
  const float a = static_cast<float>(scale) / 100.0f;
  return std::clamp(a, kAlphaMin, kAlphaMax);
}

int quality_from_alpha(float alpha) {
  alpha = std::clamp(alpha, kAlphaMin, kAlphaMax);
  const double q = alpha >= 1.0f ? 50.0 / alpha : (200.0 - 100.0 * alpha) / 2.0;
  return std::clamp(static_cast<int>(std::lround(q)), 1, 100);
}

QuantSteps quant_steps(float alpha) {
  QuantSteps s;
  // alpha arrives as float32 (it is in the bitstream): 0.3f is 0.30000001, 0.62f
  // is 0.61999999.  The 1e-4 nudge makes products that are exactly x.5 in decimal
  // round up as libjpeg's integer arithmetic does; it is far below any step.
  const double a = alpha;
  auto step = [a](int t) { return static_cast<float>(std::clamp(std::floor(a * t + 0.5 + 1e-4), 1.0, 255.0)); };
  for (int k = 0; k < 64; ++k) {
    s.luma[k] = step(kLumaTable[k]);
    s.chroma[k] = step(kChromaTable[k]);
  }
  return s;
}

std::array<float, 64> luma_weighted_steps(float alpha) {
  const QuantSteps q = quant_steps(alpha);
  std::array<float, 64> w;
  for (int k = 0; k < 64; ++k) w[k] = q.luma[k] / static_cast<float>(kLumaTable[k]);
  return w;
}

}  // namespace balance
