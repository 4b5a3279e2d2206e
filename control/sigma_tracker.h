// SPDX-License-Identifier: LGPL-2.1-or-later
// Per-block sigma_l and sigma_{l-1} of a progressive frame, as the encoder
// computes them (block_deviation.h): it keeps, per block, the weighted
// frequencies of the block's last level and its last sigma_l, so that each
// new level costs one 64-term deviation.
//
//   tracker.reset(blocks);                       // a new frame request
//   for each block the iteration refined:        // levels increase by one
//     tracker.update(b, level, weighted_freqs);  // 64 floats, 0 beyond the level's count
//   ctl.iterate({..., tracker.view(), ...});
//
// Conventions (the training set's, training_set.h): before its first update
// a block is "level -1" with all-zero frequencies, so at level 0 sigma_l is
// the deviation from an empty block and sigma_{l-1} = 0.  A block reaching
// level 7 also gets its measured quantization floor (16 deviations,
// block_deviation.h; BlockView::floor), once per block and frame.  Memory:
// 328 bytes per block (9600 blocks of a 1024x600 frame: 3.1 MB).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "control/sampling_control.h"

namespace balance {

class SigmaTracker {
 public:
  // All blocks back to "level -1".
  void reset(size_t blocks);

  // Block `block` now has `level` (0..7) with these 64 weighted frequencies.
  // Returns false (and changes nothing) for a block index out of range, a
  // level outside 0..7, a level not above the block's current one, or a
  // null pointer.  Non-finite frequencies count as 0.
  bool update(size_t block, int level, const float *freqs);

  size_t size() const { return levels_.size(); }
  // Level of each block; a block never updated reports 0 (volraysrc renders
  // level 0 first) with both sigmas 0.
  BlockView view() const;

 private:
  std::vector<uint8_t> levels_;
  std::vector<int8_t> current_;  // -1 before the first update
  std::vector<float> sigma_l_, sigma_lm1_;
  std::vector<float> freqs_;   // 64 per block
  std::vector<float> floors_;  // kNumAlphas per block, set at level 7
};

}  // namespace balance
