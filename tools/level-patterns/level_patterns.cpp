// SPDX-License-Identifier: LGPL-2.1-or-later
// Draws the block sampling levels of codec/block_levels.h as a PNG for the docs:
// one 8x8 block per level, the pixels it has sampled coloured by the level that
// first sampled them; under each, the ray passes its pixels have composited.
//
//   level-patterns OUT.png
#include <cstdio>
#include <string>
#include <vector>

#include "codec/block_levels.h"
#include "tools/common/png_write.h"

using namespace balance;

int main(int argc, char **argv) {
  if (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
    std::printf("usage: %s OUT.png\n", argv[0]);
    return 0;
  }
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.png\n", argv[0]);
    return 2;
  }
  const int cell = 14, gap = 12, bar = 12;
  const int w = kNumLevels * (8 * cell + gap) + gap, h = 8 * cell + 2 * gap + 2 * bar + 8;
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 3, 255);
  const uint8_t colours[6][3] = {{200, 30, 30}, {230, 130, 20}, {210, 200, 30},
                                 {40, 160, 60}, {40, 110, 200}, {120, 60, 170}};
  auto fill = [&](int x0, int y0, int x1, int y1, const uint8_t *c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        for (int k = 0; k < 3; ++k) img[(static_cast<size_t>(y) * w + x) * 3 + k] = c[k];
  };
  const uint8_t grey[3] = {225, 225, 225}, dark[3] = {40, 40, 40};
  for (int l = 0; l < kNumLevels; ++l) {
    const int bx = gap + l * (8 * cell + gap), by = gap;
    const int n = level_sample_count(l);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const int first = pixel_first_level(x, y);
        const bool sampled = first <= l && (l >= kFirstFullLevel || first <= l);
        const uint8_t *c = sampled ? colours[first] : grey;
        fill(bx + x * cell + 1, by + y * cell + 1, bx + (x + 1) * cell - 1, by + (y + 1) * cell - 1, c);
      }
    (void)n;
    // Ray passes: four segments, dark where composited.
    const unsigned mask = level_pass_mask(l);
    const int seg = 8 * cell / 4;
    for (int p = 0; p < kRayPasses; ++p)
      fill(bx + p * seg + 1, by + 8 * cell + gap / 2, bx + (p + 1) * seg - 1, by + 8 * cell + gap / 2 + bar,
           (mask >> p) & 1 ? dark : grey);
  }
  try {
    write_png(argv[1], img.data(), w, h, 3);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "level-patterns: %s\n", e.what());
    return 1;
  }
  return 0;
}
