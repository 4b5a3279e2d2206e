// SPDX-License-Identifier: LGPL-2.1-or-later
#include "control/block_deviation.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "codec/block_levels.h"
#include "codec/quant_tables.h"
#include "control/alpha_grid.h"

namespace balance {

// Four partial sums (frequencies k = j mod 4), so that the compiler can keep
// four additions in flight instead of waiting on one chain of 64: the sum is
// the same up to the rounding of a double, far below the float sigma the
// tracker keeps.
double block_deviation(const float *a, const float *b) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < kBlockPixels; k += 4)
    for (int j = 0; j < 4; ++j) {
      const double d = static_cast<double>(a[k + j]) - b[k + j];
      s[j] += d * d;
    }
  return std::sqrt(((s[0] + s[1]) + (s[2] + s[3])) / kBlockPixels);
}

double quantized_block_deviation(const float *a, const float *b, double alpha) {
  const std::array<float, kBlockPixels> step = luma_weighted_steps(static_cast<float>(clamp_alpha(alpha)));
  double s = 0.0;
  for (int k = 0; k < kBlockPixels; ++k) {
    const double st = step[k];
    const double q = st * std::round(a[k] / st);
    const double d = q - b[k];
    s += d * d;
  }
  return std::sqrt(s / kBlockPixels);
}

namespace {

// The codec's steps at the grid alphas, frequency-major (step[i][k]: frequency
// i at alpha_k) so that the floor's inner loop runs over the 16 alphas, with
// their inverses and the finest step of all.
struct GridSteps {
  float step[kBlockPixels][kNumAlphas], inv[kBlockPixels][kNumAlphas];
  float finest;
};

const GridSteps &grid_steps() {
  static const GridSteps g = [] {
    GridSteps s{};
    s.finest = 1e30f;
    for (int k = 0; k < kNumAlphas; ++k) {
      const std::array<float, kBlockPixels> st = luma_weighted_steps(static_cast<float>(alpha_grid()[k]));
      for (int i = 0; i < kBlockPixels; ++i) {
        s.step[i][k] = st[i];
        s.inv[i][k] = 1.0f / st[i];
        s.finest = std::min(s.finest, st[i]);
      }
    }
    return s;
  }();
  return g;
}

}  // namespace

// The same quantization as quantized_block_deviation, in float and without
// a libm call or a branch, so that the compiler vectorizes it: with
// s = |a| / step (the magnitude in steps), the error is (rint(s) - s) step,
// rint by the 2^23 trick (exact for 0 <= s <= 2^22).  Rounding ties to even
// instead of away from zero changes no error: at a tie both neighbours are
// half a step away.  Magnitudes beyond 2^22 of the finest step (1/72 of a
// weighted unit, at alpha 0.02: 58254; 8-bit pixels give weighted
// frequencies of a few hundred at most) are taken as that bound.  The scalar
// libm version took 80 ms for the 9600 blocks of a 1024x600 frame, this one
// 2.6 ms.
void quantization_floor(const float *a, float *out) {
  constexpr float kMaxSteps = 4194304.0f;  // 2^22
  constexpr float kRound = 8388608.0f;     // 2^23
  const GridSteps &g = grid_steps();
  float acc[kNumAlphas] = {};
  // Frequencies outer, the 16 alphas inner: 16 independent sums, which the
  // compiler vectorizes (a reduction over frequencies it must keep in order).
  // Magnitudes are bounded here, once, so that no step count exceeds 2^22
  // at any alpha and the inner loop is pure arithmetic.
  const float bound = kMaxSteps * g.finest;
  for (int i = 0; i < kBlockPixels; ++i) {
    const float v = std::fabs(a[i]);
    const float m = std::isfinite(v) ? std::min(v, bound) : 0.0f;
    for (int k = 0; k < kNumAlphas; ++k) {
      const float steps = m * g.inv[i][k];
      const float d = (((steps + kRound) - kRound) - steps) * g.step[i][k];
      acc[k] += d * d;
    }
  }
  for (int k = 0; k < kNumAlphas; ++k) out[k] = std::sqrt(acc[k] / kBlockPixels);
}

}  // namespace balance
