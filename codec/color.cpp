#include "codec/color.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace balance {

namespace {
// One row of packed pixels per thread (encoder and decoder may run in parallel).
std::vector<uint32_t> &scratch_row(int width) {
  thread_local std::vector<uint32_t> row;
  if (row.size() < static_cast<size_t>(width)) row.resize(static_cast<size_t>(width));
  return row;
}
}  // namespace

// Pixels are handled as 32-bit words (R in the low byte on little-endian
// machines, the only byte order this file is built for) so that the loops
// vectorize; row buffers keep the image stride free of alignment demands.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "RGBA word packing assumes little endian");

void rgba_to_ycbcr_strip(const uint8_t *rgba, size_t stride, int width, int height, int row0,
                         int padded_width, float *y, float *cb, float *cr) {
  std::vector<uint32_t> &row = scratch_row(width);
  for (int r = 0; r < 8; ++r) {
    const int src_row = std::min(row0 + r, height - 1);
    std::memcpy(row.data(), rgba + static_cast<size_t>(src_row) * stride, static_cast<size_t>(width) * 4);
    float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    const uint32_t *px = row.data();
    for (int x = 0; x < width; ++x) {
      const float R = static_cast<float>(px[x] & 0xFF), G = static_cast<float>((px[x] >> 8) & 0xFF),
                  B = static_cast<float>((px[x] >> 16) & 0xFF);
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
// +128.5 and truncation after the clamp: round half up, always in range.
inline uint32_t to_byte(float v) { return static_cast<uint32_t>(std::min(std::max(v + 128.5f, 0.0f), 255.0f)); }
}  // namespace

void ycbcr_strip_to_rgba(const float *y, const float *cb, const float *cr, int padded_width,
                         int width, int height, int row0, uint8_t *rgba, size_t stride) {
  const int rows = std::min(8, height - row0);
  std::vector<uint32_t> &row = scratch_row(width);
  uint32_t *px = row.data();
  for (int r = 0; r < rows; ++r) {
    const float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    for (int x = 0; x < width; ++x) {
      const float Y = yr[x], Cb = cbr[x], Cr = crr[x];
      px[x] = to_byte(Y + 1.402f * Cr) | (to_byte(Y - 0.344136f * Cb - 0.714136f * Cr) << 8) |
              (to_byte(Y + 1.772f * Cb) << 16) | 0xFF000000u;
    }
    std::memcpy(rgba + static_cast<size_t>(row0 + r) * stride, px, static_cast<size_t>(width) * 4);
  }
}

}  // namespace balance
