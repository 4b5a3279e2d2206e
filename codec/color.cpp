// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/color.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "codec/simd_dispatch.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if BALANCE_HAVE_AVX2_PATH
#include <immintrin.h>
#endif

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

namespace {

// Columns [x0, x1) of the strip; x0 < width.  Without cb and cr, luma only.
void rgba_to_ycbcr_baseline(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width,
                            int x0, int x1, float *y, float *cb, float *cr) {
  const int end = std::min(x1, width);
  std::vector<uint32_t> &row = scratch_row(width);
  for (int r = 0; r < 8; ++r) {
    const int src_row = std::min(row0 + r, height - 1);
    std::memcpy(row.data() + x0, rgba + static_cast<size_t>(src_row) * stride + static_cast<size_t>(x0) * 4,
                static_cast<size_t>(end - x0) * 4);
    float *yr = y + r * padded_width;
    float *cbr = cb ? cb + r * padded_width : nullptr, *crr = cr ? cr + r * padded_width : nullptr;
    const uint32_t *px = row.data();
    int x = x0;
#ifdef __SSE2__
    // 4 pixels per step: the bytes of each 32-bit pixel masked out as int32 lanes.
    const __m128i byte = _mm_set1_epi32(0xFF);
    const __m128 yr_ = _mm_set1_ps(0.299f), yg = _mm_set1_ps(0.587f), yb = _mm_set1_ps(0.114f);
    const __m128 br = _mm_set1_ps(-0.168736f), bg = _mm_set1_ps(-0.331264f), half = _mm_set1_ps(0.5f);
    const __m128 cg = _mm_set1_ps(-0.418688f), cb_ = _mm_set1_ps(-0.081312f), shift = _mm_set1_ps(128.0f);
    for (; x + 4 <= end; x += 4) {
      const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i *>(px + x));
      const __m128 R = _mm_cvtepi32_ps(_mm_and_si128(p, byte));
      const __m128 G = _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(p, 8), byte));
      const __m128 B = _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(p, 16), byte));
      // Same operation order as the scalar loop below, so both give the same floats.
      _mm_storeu_ps(
          yr + x, _mm_sub_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(yr_, R), _mm_mul_ps(yg, G)), _mm_mul_ps(yb, B)), shift));
      if (!cbr) continue;  // luma only
      _mm_storeu_ps(cbr + x, _mm_add_ps(_mm_add_ps(_mm_mul_ps(br, R), _mm_mul_ps(bg, G)), _mm_mul_ps(half, B)));
      _mm_storeu_ps(crr + x, _mm_add_ps(_mm_add_ps(_mm_mul_ps(half, R), _mm_mul_ps(cg, G)), _mm_mul_ps(cb_, B)));
    }
#endif
    for (; x < end; ++x) {
      const float R = static_cast<float>(px[x] & 0xFF), G = static_cast<float>((px[x] >> 8) & 0xFF),
                  B = static_cast<float>((px[x] >> 16) & 0xFF);
      yr[x] = 0.299f * R + 0.587f * G + 0.114f * B - 128.0f;
      if (!cbr) continue;
      cbr[x] = -0.168736f * R - 0.331264f * G + 0.5f * B;
      crr[x] = 0.5f * R - 0.418688f * G - 0.081312f * B;
    }
    for (int x = width; x < x1; ++x) {
      yr[x] = yr[width - 1];
      if (!cbr) continue;
      cbr[x] = cbr[width - 1];
      crr[x] = crr[width - 1];
    }
  }
}

// +128.5 and truncation after the clamp: round half up, always in range.
inline uint32_t to_byte(float v) { return static_cast<uint32_t>(std::min(std::max(v + 128.5f, 0.0f), 255.0f)); }

void ycbcr_to_rgba_baseline(const float *y, const float *cb, const float *cr, int padded_width, int width, int height,
                            int row0, uint8_t *rgba, size_t stride) {
  const int rows = std::min(8, height - row0);
  std::vector<uint32_t> &row = scratch_row(width);
  uint32_t *px = row.data();
  for (int r = 0; r < rows; ++r) {
    const float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    int x = 0;
#ifdef __SSE2__
    // 8 pixels per step.  cvtt(v + 128.5) with saturating packs to 16 and then 8
    // bits is exactly to_byte(): out-of-range values saturate instead of clamping.
    const __m128 off = _mm_set1_ps(128.5f), kr = _mm_set1_ps(1.402f), kgb = _mm_set1_ps(0.344136f),
                 kgr = _mm_set1_ps(0.714136f), kb = _mm_set1_ps(1.772f);
    const __m128i alpha = _mm_set1_epi16(255);
    for (; x + 8 <= width; x += 8) {
      __m128i r16, g16, b16;
      {
        const __m128 y0 = _mm_loadu_ps(yr + x), y1 = _mm_loadu_ps(yr + x + 4);
        const __m128 cb0 = _mm_loadu_ps(cbr + x), cb1 = _mm_loadu_ps(cbr + x + 4);
        const __m128 cr0 = _mm_loadu_ps(crr + x), cr1 = _mm_loadu_ps(crr + x + 4);
        auto conv = [&](__m128 a, __m128 b) {
          return _mm_packs_epi32(_mm_cvttps_epi32(_mm_add_ps(a, off)), _mm_cvttps_epi32(_mm_add_ps(b, off)));
        };
        r16 = conv(_mm_add_ps(y0, _mm_mul_ps(kr, cr0)), _mm_add_ps(y1, _mm_mul_ps(kr, cr1)));
        g16 = conv(_mm_sub_ps(_mm_sub_ps(y0, _mm_mul_ps(kgb, cb0)), _mm_mul_ps(kgr, cr0)),
                   _mm_sub_ps(_mm_sub_ps(y1, _mm_mul_ps(kgb, cb1)), _mm_mul_ps(kgr, cr1)));
        b16 = conv(_mm_add_ps(y0, _mm_mul_ps(kb, cb0)), _mm_add_ps(y1, _mm_mul_ps(kb, cb1)));
      }
      const __m128i rg = _mm_packus_epi16(r16, g16);                      // r0..r7 g0..g7
      const __m128i ba = _mm_packus_epi16(b16, alpha);                    // b0..b7 a0..a7
      const __m128i rg_i = _mm_unpacklo_epi8(rg, _mm_srli_si128(rg, 8));  // r0 g0 r1 g1 ...
      const __m128i ba_i = _mm_unpacklo_epi8(ba, _mm_srli_si128(ba, 8));
      _mm_storeu_si128(reinterpret_cast<__m128i *>(px + x), _mm_unpacklo_epi16(rg_i, ba_i));
      _mm_storeu_si128(reinterpret_cast<__m128i *>(px + x + 4), _mm_unpackhi_epi16(rg_i, ba_i));
    }
#endif
    for (; x < width; ++x) {
      const float Y = yr[x], Cb = cbr[x], Cr = crr[x];
      px[x] = to_byte(Y + 1.402f * Cr) | (to_byte(Y - 0.344136f * Cb - 0.714136f * Cr) << 8) |
              (to_byte(Y + 1.772f * Cb) << 16) | 0xFF000000u;
    }
    std::memcpy(rgba + static_cast<size_t>(row0 + r) * stride, px, static_cast<size_t>(width) * 4);
  }
}

#if BALANCE_HAVE_AVX2_PATH
// The AVX2 path: 8 pixels per step, straight from and to the image rows (no row
// copy; unaligned loads and stores), the same float expressions as above, and
// the same saturating packs (within 128-bit lanes, then one byte shuffle that
// interleaves R, G, B, A of each lane's 4 pixels).
#pragma GCC push_options
#pragma GCC target("avx2")

void rgba_to_ycbcr_avx2(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width, int x0,
                        int x1, float *y, float *cb, float *cr) {
  const int end = x1 < width ? x1 : width;
  const __m256i byte = _mm256_set1_epi32(0xFF);
  const __m256 yr_ = _mm256_set1_ps(0.299f), yg = _mm256_set1_ps(0.587f), yb = _mm256_set1_ps(0.114f);
  const __m256 br = _mm256_set1_ps(-0.168736f), bg = _mm256_set1_ps(-0.331264f), half = _mm256_set1_ps(0.5f);
  const __m256 cg = _mm256_set1_ps(-0.418688f), cb_ = _mm256_set1_ps(-0.081312f), shift = _mm256_set1_ps(128.0f);
  for (int r = 0; r < 8; ++r) {
    const int src_row = row0 + r < height ? row0 + r : height - 1;
    const uint8_t *px = rgba + static_cast<size_t>(src_row) * stride;
    float *yr = y + r * padded_width;
    // Without chroma planes, luma only (the branch is the same for the whole strip).
    float *cbr = cb ? cb + r * padded_width : nullptr, *crr = cr ? cr + r * padded_width : nullptr;
    int x = x0;
    for (; x + 8 <= end; x += 8) {
      const __m256i p = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(px + 4 * x));
      const __m256 R = _mm256_cvtepi32_ps(_mm256_and_si256(p, byte));
      const __m256 G = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(p, 8), byte));
      const __m256 B = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(p, 16), byte));
      _mm256_storeu_ps(yr + x, _mm256_sub_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(yr_, R), _mm256_mul_ps(yg, G)),
                                                           _mm256_mul_ps(yb, B)),
                                             shift));
      if (!cbr) continue;
      _mm256_storeu_ps(
          cbr + x, _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(br, R), _mm256_mul_ps(bg, G)), _mm256_mul_ps(half, B)));
      _mm256_storeu_ps(
          crr + x, _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(half, R), _mm256_mul_ps(cg, G)), _mm256_mul_ps(cb_, B)));
    }
    for (; x < end; ++x) {
      const float R = px[4 * x], G = px[4 * x + 1], B = px[4 * x + 2];
      yr[x] = 0.299f * R + 0.587f * G + 0.114f * B - 128.0f;
      if (!cbr) continue;
      cbr[x] = -0.168736f * R - 0.331264f * G + 0.5f * B;
      crr[x] = 0.5f * R - 0.418688f * G - 0.081312f * B;
    }
    for (x = width; x < x1; ++x) {
      yr[x] = yr[width - 1];
      if (!cbr) continue;
      cbr[x] = cbr[width - 1];
      crr[x] = crr[width - 1];
    }
  }
}

void ycbcr_to_rgba_avx2(const float *y, const float *cb, const float *cr, int padded_width, int width, int height,
                        int row0, uint8_t *rgba, size_t stride) {
  const int rows = height - row0 < 8 ? height - row0 : 8;
  const __m256 off = _mm256_set1_ps(128.5f), kr = _mm256_set1_ps(1.402f), kgb = _mm256_set1_ps(0.344136f),
               kgr = _mm256_set1_ps(0.714136f), kb = _mm256_set1_ps(1.772f);
  const __m256i alpha = _mm256_set1_epi32(255);
  // Per lane: bytes r0..r3 g0..g3 b0..b3 a0..a3 -> r0 g0 b0 a0 r1 ...
  const __m256i interleave = _mm256_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15, 0, 4, 8, 12, 1, 5,
                                              9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  for (int r = 0; r < rows; ++r) {
    const float *yr = y + r * padded_width, *cbr = cb + r * padded_width, *crr = cr + r * padded_width;
    uint8_t *px = rgba + static_cast<size_t>(row0 + r) * stride;
    int x = 0;
    for (; x + 8 <= width; x += 8) {
      const __m256 Y = _mm256_loadu_ps(yr + x), Cb = _mm256_loadu_ps(cbr + x), Cr = _mm256_loadu_ps(crr + x);
      const __m256i R = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_add_ps(Y, _mm256_mul_ps(kr, Cr)), off));
      const __m256i G = _mm256_cvttps_epi32(
          _mm256_add_ps(_mm256_sub_ps(_mm256_sub_ps(Y, _mm256_mul_ps(kgb, Cb)), _mm256_mul_ps(kgr, Cr)), off));
      const __m256i B = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_add_ps(Y, _mm256_mul_ps(kb, Cb)), off));
      const __m256i rg = _mm256_packs_epi32(R, G);        // lane: r0..3 g0..3 (int16)
      const __m256i ba = _mm256_packs_epi32(B, alpha);    // lane: b0..3 a0..3
      const __m256i bytes = _mm256_packus_epi16(rg, ba);  // lane: r g b a, 4 each
      _mm256_storeu_si256(reinterpret_cast<__m256i *>(px + 4 * x), _mm256_shuffle_epi8(bytes, interleave));
    }
    for (; x < width; ++x) {
      const float Y = yr[x], Cb = cbr[x], Cr = crr[x];
      px[4 * x] = static_cast<uint8_t>(to_byte(Y + 1.402f * Cr));
      px[4 * x + 1] = static_cast<uint8_t>(to_byte(Y - 0.344136f * Cb - 0.714136f * Cr));
      px[4 * x + 2] = static_cast<uint8_t>(to_byte(Y + 1.772f * Cb));
      px[4 * x + 3] = 255;
    }
  }
}

#pragma GCC pop_options
#endif

}  // namespace

void rgba_to_ycbcr_strip(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width,
                         float *y, float *cb, float *cr) {
  rgba_to_ycbcr_columns(rgba, stride, width, height, row0, padded_width, 0, padded_width, y, cb, cr);
}

void rgba_to_ycbcr_columns(const uint8_t *rgba, size_t stride, int width, int height, int row0, int padded_width,
                           int x0, int x1, float *y, float *cb, float *cr) {
  x1 = std::min(x1, padded_width);
  if (x0 < 0 || x0 >= width || x1 <= x0 || (cb == nullptr) != (cr == nullptr)) return;
#if BALANCE_HAVE_AVX2_PATH
  if (simd_avx2()) return rgba_to_ycbcr_avx2(rgba, stride, width, height, row0, padded_width, x0, x1, y, cb, cr);
#endif
  rgba_to_ycbcr_baseline(rgba, stride, width, height, row0, padded_width, x0, x1, y, cb, cr);
}

void ycbcr_strip_to_rgba(const float *y, const float *cb, const float *cr, int padded_width, int width, int height,
                         int row0, uint8_t *rgba, size_t stride) {
#if BALANCE_HAVE_AVX2_PATH
  if (simd_avx2()) return ycbcr_to_rgba_avx2(y, cb, cr, padded_width, width, height, row0, rgba, stride);
#endif
  ycbcr_to_rgba_baseline(y, cb, cr, padded_width, width, height, row0, rgba, stride);
}

}  // namespace balance
