#include "codec/color.h"

#include <algorithm>

namespace balance {

void rgba_to_ycbcr_strip(const uint8_t *rgba, size_t stride, int width, int height, int row0,
                         int padded_width, float *y, float *cb, float *cr) {
  for (int r = 0; r < 8; ++r) {
    const int src_row = std::min(row0 + r, height - 1);
    const uint8_t *p = rgba + static_cast<size_t>(src_row) * stride;
    float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    for (int x = 0; x < width; ++x) {
      const float R = p[4 * x], G = p[4 * x + 1], B = p[4 * x + 2];
      yr[x] = 0.299f * R + 0.587f * G + 0.114f * B - 128.0f;
      cbr[x] = -0.168736f * R - 0.331264f * G + 0.5f * B;
      crr[x] = 0.5f * R - 0.418688f * G - 0.081312f * B;
    }
    for (int x = width; x < padded_width; ++x) {
      yr[x] = yr[width - 1];
      cbr[x] = cbr[width - 1];
      crr[x] = crr[width - 1];
    }
  }
}

namespace {
inline uint8_t clamp_byte(float v) {
  // +0.5 and truncation: round half up; the clamp keeps the conversion defined.
  v = std::min(std::max(v + 128.5f, 0.0f), 255.0f);
  return static_cast<uint8_t>(v);
}
}  // namespace

void ycbcr_strip_to_rgba(const float *y, const float *cb, const float *cr, int padded_width,
                         int width, int height, int row0, uint8_t *rgba, size_t stride) {
  const int rows = std::min(8, height - row0);
  for (int r = 0; r < rows; ++r) {
    uint8_t *p = rgba + static_cast<size_t>(row0 + r) * stride;
    const float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    for (int x = 0; x < width; ++x) {
      const float Y = yr[x], Cb = cbr[x], Cr = crr[x];
      p[4 * x] = clamp_byte(Y + 1.402f * Cr);
      p[4 * x + 1] = clamp_byte(Y - 0.344136f * Cb - 0.714136f * Cr);
      p[4 * x + 2] = clamp_byte(Y + 1.772f * Cb);
      p[4 * x + 3] = 255;
    }
  }
}

}  // namespace balance
