// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/level_deviation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codec/block_levels.h"
#include "codec/fast_dct.h"
#include "codec/quant_tables.h"
#include "codec/sparse_dct.h"

namespace balance {

void block_weighted_frequencies(const ImageView &image, int bx, int by, int level, float *out192) {
  if (image.rgba == nullptr || image.width < 1 || image.height < 1 || bx < 0 || by < 0 || bx * 8 >= image.width ||
      by * 8 >= image.height)
    throw std::invalid_argument("block outside the image");
  level = std::clamp(level, 0, kMaxLevel);
  float plane[3][64];  // level-shifted YCbCr, edge pixels repeated
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const int sx = std::min(bx * 8 + x, image.width - 1), sy = std::min(by * 8 + y, image.height - 1);
      const uint8_t *p = image.rgba + static_cast<size_t>(sy) * image.stride + 4 * sx;
      const float R = p[0], G = p[1], B = p[2];
      plane[0][y * 8 + x] = 0.299f * R + 0.587f * G + 0.114f * B - 128.0f;
      plane[1][y * 8 + x] = -0.168736f * R - 0.331264f * G + 0.5f * B;
      plane[2][y * 8 + x] = 0.5f * R - 0.418688f * G - 0.081312f * B;
    }
  const auto &order = level_pixel_order();
  for (int c = 0; c < 3; ++c) {
    float *W = out192 + 64 * c;
    const auto &t = c == 0 ? kLumaTable : kChromaTable;
    if (level >= kFirstFullLevel) {
      std::copy(plane[c], plane[c] + 64, W);
      forward_aan(W);
      for (int k = 0; k < 64; ++k) W[k] /= 8.0f * aan_scale()[k] * static_cast<float>(t[k]);
      continue;
    }
    const int n = level_sample_count(level);
    float samples[64], coded[64];
    for (int i = 0; i < n; ++i) samples[i] = plane[c][order[i]];
    SparseDct::get().forward(level, samples, coded);
    std::fill(W, W + 64, 0.0f);
    const uint8_t *freq = level_frequencies(level);
    for (int k = 0; k < n; ++k) W[freq[k]] = coded[k] / static_cast<float>(t[freq[k]]);
  }
}

double block_level_deviation(const ImageView &image, int bx, int by, int level, const ImageView *lower) {
  level = std::clamp(level, 0, kMaxLevel);
  float hi[192], lo[192];
  block_weighted_frequencies(image, bx, by, level, hi);
  if (level == 0) {
    std::fill(lo, lo + 192, 0.0f);
  } else if (level > kFirstFullLevel) {
    if (lower == nullptr) throw std::invalid_argument("levels 6 and 7 need the image at level l-1");
    block_weighted_frequencies(*lower, bx, by, level - 1, lo);
  } else {
    block_weighted_frequencies(image, bx, by, level - 1, lo);
  }
  double sum = 0.0;
  for (int k = 0; k < 192; ++k) sum += static_cast<double>(hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(sum / 192.0);
}

}  // namespace balance
