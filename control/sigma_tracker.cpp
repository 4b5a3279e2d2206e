// SPDX-License-Identifier: LGPL-2.1-or-later
#include "control/sigma_tracker.h"

#include <cmath>

#include "codec/block_levels.h"
#include "control/alpha_grid.h"
#include "control/block_deviation.h"

namespace balance {

void SigmaTracker::reset(size_t blocks) {
  levels_.assign(blocks, 0);
  current_.assign(blocks, -1);
  sigma_l_.assign(blocks, 0.0f);
  sigma_lm1_.assign(blocks, 0.0f);
  freqs_.assign(blocks * kBlockPixels, 0.0f);
  floors_.assign(blocks * kNumAlphas, 0.0f);
}

bool SigmaTracker::update(size_t block, int level, const float *freqs) {
  if (!freqs || block >= levels_.size() || level < 0 || level > kMaxLevel || level <= current_[block]) return false;
  float clean[kBlockPixels];
  for (int k = 0; k < kBlockPixels; ++k) clean[k] = std::isfinite(freqs[k]) ? freqs[k] : 0.0f;
  float *prev = &freqs_[block * kBlockPixels];
  sigma_lm1_[block] = sigma_l_[block];
  sigma_l_[block] = static_cast<float>(block_deviation(clean, prev));
  for (int k = 0; k < kBlockPixels; ++k) prev[k] = clean[k];
  if (level == kMaxLevel) quantization_floor(clean, &floors_[block * kNumAlphas]);
  current_[block] = static_cast<int8_t>(level);
  levels_[block] = static_cast<uint8_t>(level);
  return true;
}

BlockView SigmaTracker::view() const {
  return {levels_.size(), levels_.data(), sigma_l_.data(), sigma_lm1_.data(), floors_.data()};
}

}  // namespace balance
