// SPDX-License-Identifier: LGPL-2.1-or-later
// The lossless residual's arithmetic (lossless_residual.h).
#include "codec/lossless_residual.h"

namespace balance {

void lossless_residual(const uint8_t *target, size_t target_stride, const uint8_t *base, size_t base_stride, int width,
                       int rows, uint8_t *planes) {
  const size_t plane = static_cast<size_t>(width) * rows;
  for (int y = 0; y < rows; ++y) {
    const uint8_t *t = target + y * target_stride, *b = base + y * base_stride;
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 4; ++c)
        planes[c * plane + static_cast<size_t>(y) * width + x] = static_cast<uint8_t>(t[x * 4 + c] - b[x * 4 + c]);
  }
}

namespace {

// Both directions of the predictor: the prediction of a sample is its left or
// upper neighbour in the residual planes (`inverse`: the planes being
// rebuilt, which hold that neighbour already), and `out` = `in` -/+ it.
void lossless_predict_pass(LosslessMode mode, bool inverse, const uint8_t *in, int width, int rows, uint8_t *out) {
  const size_t n = static_cast<size_t>(width) * rows;
  for (int c = 0; c < 4; ++c) {
    const uint8_t *src = in + c * n;
    uint8_t *dst = out + c * n;
    const uint8_t *planes = inverse ? dst : src;
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < width; ++x) {
        const size_t i = static_cast<size_t>(y) * width + x;
        uint8_t p = 0;
        if (mode == LosslessMode::kLeft && x > 0) p = planes[i - 1];
        if (mode == LosslessMode::kUp && y > 0) p = planes[i - width];
        dst[i] = static_cast<uint8_t>(inverse ? src[i] + p : src[i] - p);
      }
  }
}

}  // namespace

void lossless_predict(LosslessMode mode, const uint8_t *planes, int width, int rows, uint8_t *errors) {
  lossless_predict_pass(mode, false, planes, width, rows, errors);
}

void lossless_unpredict(LosslessMode mode, const uint8_t *errors, int width, int rows, uint8_t *planes) {
  lossless_predict_pass(mode, true, errors, width, rows, planes);
}

void lossless_apply(const uint8_t *planes, const uint8_t *base, size_t base_stride, int width, int rows, uint8_t *out,
                    size_t out_stride) {
  const size_t plane = static_cast<size_t>(width) * rows;
  for (int y = 0; y < rows; ++y) {
    const uint8_t *b = base + y * base_stride;
    uint8_t *o = out + y * out_stride;
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 4; ++c)
        o[x * 4 + c] = static_cast<uint8_t>(b[x * 4 + c] + planes[c * plane + static_cast<size_t>(y) * width + x]);
  }
}

uint32_t image_hash(const uint8_t *rgba, size_t stride, int width, int height) {
  uint32_t h = 2166136261u;  // FNV-1a offset basis and prime (32 bit)
  for (int y = 0; y < height; ++y) {
    const uint8_t *p = rgba + y * stride;
    for (size_t i = 0; i < static_cast<size_t>(width) * 4; ++i) h = (h ^ p[i]) * 16777619u;
  }
  return h;
}

}  // namespace balance
