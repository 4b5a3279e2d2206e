// SPDX-License-Identifier: LGPL-2.1-or-later
// Block resolution levels: the one definition of which samples a block holds at
// each level, shared by the renderer (what to cast) and the codec (which sparse
// DCT to apply).  See docs/design/codec.md for the picture and the rationale.
//
// An image is cut into 8x8 blocks.  A block at level l holds:
//   l = 0..4  image-space subsets of the block's pixels, all cast with ray pass 0
//             (1, 4, 8, 16, 32 pixels; each level contains the previous one);
//   l = 5     every pixel, ray pass 0;
//   l = 6     every pixel, ray passes 0 and 2;
//   l = 7     every pixel, ray passes 0..3 (the reference quality).
// A ray pass p marches at 4 h (h = the reference step) starting at offset p h, so
// the four passes together visit exactly the sample positions of a ray at step h:
// no sample, in image or in ray space, is ever cast twice, and progressive
// refinement to level 7 costs the samples of one direct level-7 render.
// The pixel value at levels 5..7 is the mean of the composited passes it has.
//
// A block at level l with n samples yields n DCT frequencies (Bolin & Meyer 1995).
// Levels 1 and 2 sample tensor grids ({1,5}^2, {1,3,5,7} x {1,5}) and take the
// frequencies those grids resolve ({0,1}^2, {0..3} x {0,1}); levels 3 and 4 take
// the frequencies in zig-zag order, skipping any that would raise the condition
// number of the level's sample matrix above 3.25.  test_block_levels checks the
// bound with an SVD for every level; docs/design/codec.md has the picture.
#pragma once

#include <array>
#include <cstdint>

namespace balance {

constexpr int kBlockSize = 8;
constexpr int kBlockPixels = 64;
constexpr int kNumLevels = 8;
constexpr int kMaxLevel = 7;
constexpr int kFirstFullLevel = 5;  // first level at which every pixel is sampled
constexpr int kRayPasses = 4;       // interleaved ray passes (levels 5..7)

// Number of image-space samples (= frequencies) of a block at level l (0 below
// level 0, 64 above 7).  Inline: the planner and the frame-error sums ask it
// per block and iteration (a call each was 1.6 % of the controller's time).
inline constexpr int kLevelSampleCount[kNumLevels] = {1, 4, 8, 16, 32, 64, 64, 64};
inline int level_sample_count(int level) {
  return level < 0 ? 0 : kLevelSampleCount[level > kMaxLevel ? kMaxLevel : level];
}

// Pixel index (y * 8 + x) of the i-th sample of a block.  The first
// level_sample_count(l) entries are the pixels sampled at level l (l <= 5).
const std::array<uint8_t, kBlockPixels> &level_pixel_order();

// First level at which pixel (x, y) of a block is sampled (0..5).
int pixel_first_level(int x, int y);

// Frequency index (v * 8 + u; u horizontal) of the k-th frequency of level l,
// k < level_sample_count(l).  Levels >= 5 use all 64 in zig-zag order.
const uint8_t *level_frequencies(int level);

// Ray passes that a block at level l has composited, as a bit mask (bit p = pass p).
unsigned level_pass_mask(int level);

// Standard JPEG zig-zag order: zigzag[k] = natural index of the k-th coefficient.
extern const std::array<uint8_t, kBlockPixels> kZigzag;

}  // namespace balance
