// SPDX-License-Identifier: LGPL-2.1-or-later
// Synthetic test frames for the codec tests: smooth shaded blobs on a dark
// background with a few hard edges, like a volume rendering, and plain noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace balance::test {

inline std::vector<uint8_t> smooth_frame(int w, int h, int phase = 0) {
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5 * phase) / w, v = static_cast<double>(y) / h;
      const double b1 = std::exp(-((u - 0.35) * (u - 0.35) + (v - 0.4) * (v - 0.4)) * 18.0);
      const double b2 = std::exp(-((u - 0.7) * (u - 0.7) + (v - 0.6) * (v - 0.6)) * 30.0);
      const double ring = (std::fabs(std::hypot(u - 0.5, v - 0.5) - 0.3) < 0.01) ? 0.6 : 0.0;
      uint8_t *p = &img[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = static_cast<uint8_t>(std::lround(std::min(255.0, 20 + 220 * b1 + 60 * b2 + 150 * ring)));
      p[1] = static_cast<uint8_t>(std::lround(std::min(255.0, 15 + 120 * b1 + 200 * b2 + 100 * ring)));
      p[2] = static_cast<uint8_t>(std::lround(std::min(255.0, 30 + 60 * b1 + 180 * b2 * v + 40 * ring)));
      p[3] = 255;
    }
  return img;
}

inline std::vector<uint8_t> noise_frame(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
  for (size_t i = 0; i < img.size(); ++i) img[i] = (i % 4 == 3) ? 255 : static_cast<uint8_t>(rng());
  return img;
}

// PSNR over R, G, B of two RGBA images (stride w * 4); 99 dB when identical.
inline double psnr_rgb(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  double se = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = static_cast<double>(a[i]) - b[i];
    se += d * d;
    ++n;
  }
  if (se == 0.0) return 99.0;
  return 10.0 * std::log10(255.0 * 255.0 / (se / n));
}

}  // namespace balance::test
