// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/block_levels.h"

namespace balance {

namespace {

// Pixels by the level that first samples them.  l0: (5,5); l1: {1,5}^2, a
// stride-4 grid; l2: {1,3,5,7} x {1,5}, the grid refined horizontally; l3:
// {1,3,5,7}^2, a stride-2 grid; l4: the checkerboard x + y even; l5: the rest.
// (A quincunx at l2 looked natural but its symmetry aliases every symmetric
// frequency pair: only lopsided, aliasing-prone sets are invertible on it, and
// its blocks came out no closer to the reference than at l1.)
int first_level_of(int x, int y) {
  auto in = [](int v, int a, int b) { return v == a || v == b; };
  if (x == 5 && y == 5) return 0;
  if (in(x, 1, 5) && in(y, 1, 5)) return 1;
  if (in(x, 3, 7) && in(y, 1, 5)) return 2;
  if ((x & 1) && (y & 1)) return 3;
  if (((x + y) & 1) == 0) return 4;
  return 5;
}

std::array<uint8_t, kBlockPixels> make_pixel_order() {
  std::array<uint8_t, kBlockPixels> order{};
  int k = 0;
  for (int l = 0; l <= kFirstFullLevel; ++l)
    for (int y = 0; y < kBlockSize; ++y)
      for (int x = 0; x < kBlockSize; ++x)
        if (first_level_of(x, y) == l) order[k++] = static_cast<uint8_t>(y * 8 + x);
  return order;
}

#define F(u, v) static_cast<uint8_t>((v)*8 + (u))
// See the header: grid frequencies for levels 1 and 2, the zig-zag rule for 3 and 4.
const uint8_t kFreq0[] = {F(0, 0)};
const uint8_t kFreq1[] = {F(0, 0), F(1, 0), F(0, 1), F(1, 1)};
const uint8_t kFreq2[] = {F(0, 0), F(1, 0), F(0, 1), F(1, 1), F(2, 0), F(3, 0), F(2, 1), F(3, 1)};
const uint8_t kFreq3[] = {F(0, 0), F(1, 0), F(0, 1), F(0, 2), F(1, 1), F(2, 0), F(3, 0), F(2, 1),
                          F(1, 2), F(0, 3), F(1, 3), F(2, 2), F(3, 1), F(3, 2), F(2, 3), F(4, 3)};
const uint8_t kFreq4[] = {F(0, 0), F(1, 0), F(0, 1), F(0, 2), F(1, 1), F(2, 0), F(3, 0), F(2, 1),
                          F(1, 2), F(0, 3), F(0, 4), F(1, 3), F(2, 2), F(3, 1), F(4, 0), F(5, 0),
                          F(4, 1), F(3, 2), F(2, 3), F(1, 4), F(0, 5), F(0, 6), F(1, 5), F(2, 4),
                          F(3, 3), F(4, 2), F(5, 1), F(6, 0), F(7, 0), F(6, 1), F(5, 2), F(4, 3)};
#undef F

}  // namespace

const std::array<uint8_t, kBlockPixels> kZigzag = {0,  1,  8,  16, 9,  2,  3,  10, 17, 24, 32, 25, 18, 11, 4,  5,
                                                   12, 19, 26, 33, 40, 48, 41, 34, 27, 20, 13, 6,  7,  14, 21, 28,
                                                   35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51,
                                                   58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63};

const std::array<uint8_t, kBlockPixels> &level_pixel_order() {
  static const std::array<uint8_t, kBlockPixels> order = make_pixel_order();
  return order;
}

int pixel_first_level(int x, int y) { return first_level_of(x, y); }

const uint8_t *level_frequencies(int level) {
  switch (level) {
    case 0:
      return kFreq0;
    case 1:
      return kFreq1;
    case 2:
      return kFreq2;
    case 3:
      return kFreq3;
    case 4:
      return kFreq4;
    default:
      return kZigzag.data();
  }
}

unsigned level_pass_mask(int level) {
  if (level < 0) return 0u;
  if (level <= kFirstFullLevel) return 0x1u;
  if (level == 6) return 0x5u;
  return 0xFu;
}

}  // namespace balance
