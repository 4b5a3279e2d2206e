// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/fast_dct.h"

#include <cmath>
#include <cstring>

#include "codec/simd_dispatch.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if BALANCE_HAVE_AVX2_PATH
#include <immintrin.h>
#endif

namespace balance {

namespace {

// Both passes are written as one 1-D AAN butterfly applied to the 8 columns of
// a block at once (lane x = column x), so the compiler vectorizes each
// statement; the row pass is the column pass between two transposes.

inline void transpose(const float *in, float *out) {
#ifdef __SSE2__
  // Four 4x4 transposes (SSE shuffles) instead of 64 scalar moves.
  for (int by = 0; by < 8; by += 4)
    for (int bx = 0; bx < 8; bx += 4) {
      __m128 r0 = _mm_loadu_ps(in + (by + 0) * 8 + bx), r1 = _mm_loadu_ps(in + (by + 1) * 8 + bx);
      __m128 r2 = _mm_loadu_ps(in + (by + 2) * 8 + bx), r3 = _mm_loadu_ps(in + (by + 3) * 8 + bx);
      _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
      _mm_storeu_ps(out + (bx + 0) * 8 + by, r0);
      _mm_storeu_ps(out + (bx + 1) * 8 + by, r1);
      _mm_storeu_ps(out + (bx + 2) * 8 + by, r2);
      _mm_storeu_ps(out + (bx + 3) * 8 + by, r3);
    }
#else
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) out[x * 8 + y] = in[y * 8 + x];
#endif
}

// Forward 1-D AAN of every column (jfdctflt.c); input rows `stride` apart.
inline void fdct_cols_strided(const float *in, int stride, float *out) {
  for (int x = 0; x < 8; ++x) {
    const float d0 = in[x], d1 = in[stride + x], d2 = in[2 * stride + x], d3 = in[3 * stride + x];
    const float d4 = in[4 * stride + x], d5 = in[5 * stride + x], d6 = in[6 * stride + x], d7 = in[7 * stride + x];
    const float tmp0 = d0 + d7, tmp7 = d0 - d7;
    const float tmp1 = d1 + d6, tmp6 = d1 - d6;
    const float tmp2 = d2 + d5, tmp5 = d2 - d5;
    const float tmp3 = d3 + d4, tmp4 = d3 - d4;

    // Even part.
    const float tmp10 = tmp0 + tmp3, tmp13 = tmp0 - tmp3;
    const float tmp11 = tmp1 + tmp2, tmp12 = tmp1 - tmp2;
    out[x] = tmp10 + tmp11;
    out[32 + x] = tmp10 - tmp11;
    const float z1 = (tmp12 + tmp13) * 0.707106781f;
    out[16 + x] = tmp13 + z1;
    out[48 + x] = tmp13 - z1;

    // Odd part.
    const float o10 = tmp4 + tmp5, o11 = tmp5 + tmp6, o12 = tmp6 + tmp7;
    const float z5 = (o10 - o12) * 0.382683433f;
    const float z2 = 0.541196100f * o10 + z5;
    const float z4 = 1.306562965f * o12 + z5;
    const float z3 = o11 * 0.707106781f;
    const float z11 = tmp7 + z3, z13 = tmp7 - z3;
    out[40 + x] = z13 + z2;
    out[24 + x] = z13 - z2;
    out[8 + x] = z11 + z4;
    out[56 + x] = z11 - z4;
  }
}

inline void fdct_cols(const float *in, float *out) { fdct_cols_strided(in, 8, out); }

// Inverse 1-D AAN of every column (jidctflt.c).
inline void idct_cols(const float *in, float *out) {
  for (int x = 0; x < 8; ++x) {
    const float d0 = in[x], d1 = in[8 + x], d2 = in[16 + x], d3 = in[24 + x];
    const float d4 = in[32 + x], d5 = in[40 + x], d6 = in[48 + x], d7 = in[56 + x];

    // Even part.
    const float tmp10 = d0 + d4, tmp11 = d0 - d4;
    const float tmp13 = d2 + d6;
    const float tmp12 = (d2 - d6) * 1.414213562f - tmp13;
    const float tmp0 = tmp10 + tmp13, tmp3 = tmp10 - tmp13;
    const float tmp1 = tmp11 + tmp12, tmp2 = tmp11 - tmp12;

    // Odd part.
    const float z13 = d5 + d3, z10 = d5 - d3;
    const float z11 = d1 + d7, z12 = d1 - d7;
    const float tmp7 = z11 + z13;
    const float o11 = (z11 - z13) * 1.414213562f;
    const float z5 = (z10 + z12) * 1.847759065f;
    const float o10 = 1.082392200f * z12 - z5;
    const float o12 = -2.613125930f * z10 + z5;
    const float tmp6 = o12 - tmp7;
    const float tmp5 = o11 - tmp6;
    const float tmp4 = o10 + tmp5;

    out[x] = tmp0 + tmp7;
    out[56 + x] = tmp0 - tmp7;
    out[8 + x] = tmp1 + tmp6;
    out[48 + x] = tmp1 - tmp6;
    out[16 + x] = tmp2 + tmp5;
    out[40 + x] = tmp2 - tmp5;
    out[32 + x] = tmp3 + tmp4;
    out[24 + x] = tmp3 - tmp4;
  }
}

std::array<float, 64> make_scale() {
  double s[8];
  s[0] = 1.0;
  for (int k = 1; k < 8; ++k) s[k] = std::sqrt(2.0) * std::cos(k * M_PI / 16.0);
  std::array<float, 64> out{};
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u) out[v * 8 + u] = static_cast<float>(s[u] * s[v]);
  return out;
}

}  // namespace

void forward_aan(float *block) {
  alignas(32) float a[64], b[64];
  fdct_cols(block, a);  // along y: G[v][x]
  transpose(a, b);      // [x][v]
  fdct_cols(b, a);      // along x: [u][v]
  transpose(a, block);  // [v][u]
}

void inverse_aan(float *block) {
  alignas(32) float a[64], b[64];
  idct_cols(block, a);
  transpose(a, b);
  idct_cols(b, a);
  transpose(a, block);
}

const std::array<float, 64> &aan_scale() {
  static const std::array<float, 64> scale = make_scale();
  return scale;
}

namespace {

// 1 / (8 s_u s_v): undoes the AAN output scaling.
const std::array<float, 64> &aan_descale() {
  static const std::array<float, 64> d = [] {
    std::array<float, 64> out{};
    for (int k = 0; k < 64; ++k) out[k] = 1.0f / (8.0f * aan_scale()[k]);
    return out;
  }();
  return d;
}

void forward_dct_baseline(const float *origin, int stride, float *F, const float *descale) {
  alignas(32) float a[64], b[64];
  fdct_cols_strided(origin, stride, a);
  transpose(a, b);
  fdct_cols(b, a);
  transpose(a, b);
  for (int k = 0; k < 64; ++k) F[k] = b[k] * descale[k];
}

bool has_ac(const int16_t *Q) {
  int32_t ac = 0;
  for (int k = 1; k < 64; ++k) ac |= Q[k];
  return ac != 0;
}

void inverse_dct_baseline(const int16_t *Q, const float *mult, float *dst, int stride) {
  if (!has_ac(Q)) {
    const float value = static_cast<float>(Q[0]) * mult[0];
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) dst[y * stride + x] = value;
    return;
  }
  alignas(32) float a[64], b[64];
  for (int k = 0; k < 64; ++k) a[k] = static_cast<float>(Q[k]) * mult[k];
  idct_cols(a, b);  // along u: [x][v]
  transpose(b, a);  // [v][x]
  idct_cols(a, b);  // along v: [y][x]
  for (int y = 0; y < 8; ++y) std::memcpy(dst + y * stride, b + 8 * y, 8 * sizeof(float));
}

#if BALANCE_HAVE_AVX2_PATH
// The AVX2 path: row r of a block is one register (lane x = column x), so the
// column pass is the butterfly of fdct_cols()/idct_cols() on 8 registers and the
// row pass is the same between 8x8 transposes.  GCC vector types keep the
// butterflies in the same notation; without FMA in the target, every product
// and sum rounds exactly as in the baseline.
#pragma GCC push_options
#pragma GCC target("avx2")

typedef float v8sf __attribute__((vector_size(32)));

inline __m256 m(v8sf v) { return reinterpret_cast<__m256>(v); }
inline v8sf v(__m256 x) { return reinterpret_cast<v8sf>(x); }

inline void transpose8(v8sf *r) {
  const __m256 t0 = _mm256_unpacklo_ps(m(r[0]), m(r[1])), t1 = _mm256_unpackhi_ps(m(r[0]), m(r[1]));
  const __m256 t2 = _mm256_unpacklo_ps(m(r[2]), m(r[3])), t3 = _mm256_unpackhi_ps(m(r[2]), m(r[3]));
  const __m256 t4 = _mm256_unpacklo_ps(m(r[4]), m(r[5])), t5 = _mm256_unpackhi_ps(m(r[4]), m(r[5]));
  const __m256 t6 = _mm256_unpacklo_ps(m(r[6]), m(r[7])), t7 = _mm256_unpackhi_ps(m(r[6]), m(r[7]));
  const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  r[0] = v(_mm256_permute2f128_ps(s0, s4, 0x20));
  r[1] = v(_mm256_permute2f128_ps(s1, s5, 0x20));
  r[2] = v(_mm256_permute2f128_ps(s2, s6, 0x20));
  r[3] = v(_mm256_permute2f128_ps(s3, s7, 0x20));
  r[4] = v(_mm256_permute2f128_ps(s0, s4, 0x31));
  r[5] = v(_mm256_permute2f128_ps(s1, s5, 0x31));
  r[6] = v(_mm256_permute2f128_ps(s2, s6, 0x31));
  r[7] = v(_mm256_permute2f128_ps(s3, s7, 0x31));
}

// fdct_cols() on registers, in place.
inline void fdct8(v8sf *d) {
  const v8sf tmp0 = d[0] + d[7], tmp7 = d[0] - d[7];
  const v8sf tmp1 = d[1] + d[6], tmp6 = d[1] - d[6];
  const v8sf tmp2 = d[2] + d[5], tmp5 = d[2] - d[5];
  const v8sf tmp3 = d[3] + d[4], tmp4 = d[3] - d[4];
  const v8sf tmp10 = tmp0 + tmp3, tmp13 = tmp0 - tmp3;
  const v8sf tmp11 = tmp1 + tmp2, tmp12 = tmp1 - tmp2;
  d[0] = tmp10 + tmp11;
  d[4] = tmp10 - tmp11;
  const v8sf z1 = (tmp12 + tmp13) * 0.707106781f;
  d[2] = tmp13 + z1;
  d[6] = tmp13 - z1;
  const v8sf o10 = tmp4 + tmp5, o11 = tmp5 + tmp6, o12 = tmp6 + tmp7;
  const v8sf z5 = (o10 - o12) * 0.382683433f;
  const v8sf z2 = 0.541196100f * o10 + z5;
  const v8sf z4 = 1.306562965f * o12 + z5;
  const v8sf z3 = o11 * 0.707106781f;
  const v8sf z11 = tmp7 + z3, z13 = tmp7 - z3;
  d[5] = z13 + z2;
  d[3] = z13 - z2;
  d[1] = z11 + z4;
  d[7] = z11 - z4;
}

// idct_cols() on registers, in place.
inline void idct8(v8sf *d) {
  const v8sf tmp10 = d[0] + d[4], tmp11 = d[0] - d[4];
  const v8sf tmp13 = d[2] + d[6];
  const v8sf tmp12 = (d[2] - d[6]) * 1.414213562f - tmp13;
  const v8sf tmp0 = tmp10 + tmp13, tmp3 = tmp10 - tmp13;
  const v8sf tmp1 = tmp11 + tmp12, tmp2 = tmp11 - tmp12;
  const v8sf z13 = d[5] + d[3], z10 = d[5] - d[3];
  const v8sf z11 = d[1] + d[7], z12 = d[1] - d[7];
  const v8sf tmp7 = z11 + z13;
  const v8sf o11 = (z11 - z13) * 1.414213562f;
  const v8sf z5 = (z10 + z12) * 1.847759065f;
  const v8sf o10 = 1.082392200f * z12 - z5;
  const v8sf o12 = -2.613125930f * z10 + z5;
  const v8sf tmp6 = o12 - tmp7;
  const v8sf tmp5 = o11 - tmp6;
  const v8sf tmp4 = o10 + tmp5;
  d[0] = tmp0 + tmp7;
  d[7] = tmp0 - tmp7;
  d[1] = tmp1 + tmp6;
  d[6] = tmp1 - tmp6;
  d[2] = tmp2 + tmp5;
  d[5] = tmp2 - tmp5;
  d[4] = tmp3 + tmp4;
  d[3] = tmp3 - tmp4;
}

void forward_dct_avx2(const float *origin, int stride, float *F, const float *descale) {
  v8sf r[8];
  for (int y = 0; y < 8; ++y) r[y] = v(_mm256_loadu_ps(origin + y * stride));
  fdct8(r);
  transpose8(r);
  fdct8(r);
  transpose8(r);
  for (int k = 0; k < 8; ++k) _mm256_storeu_ps(F + 8 * k, m(r[k] * v(_mm256_loadu_ps(descale + 8 * k))));
}

void inverse_dct_avx2(const int16_t *Q, const float *mult, float *dst, int stride) {
  const __m256i q0 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(Q));
  const __m256i q1 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(Q + 16));
  const __m256i q2 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(Q + 32));
  const __m256i q3 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(Q + 48));
  const __m256i not_dc = _mm256_setr_epi16(0, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m256i any = _mm256_or_si256(_mm256_and_si256(q0, not_dc), _mm256_or_si256(q1, _mm256_or_si256(q2, q3)));
  if (_mm256_testz_si256(any, any)) {
    const __m256 value = _mm256_set1_ps(static_cast<float>(Q[0]) * mult[0]);
    for (int y = 0; y < 8; ++y) _mm256_storeu_ps(dst + y * stride, value);
    return;
  }
  v8sf r[8];
  for (int k = 0; k < 8; ++k) {
    const __m256i q = _mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i *>(Q + 8 * k)));
    r[k] = v(_mm256_cvtepi32_ps(q)) * v(_mm256_loadu_ps(mult + 8 * k));
  }
  idct8(r);  // along u: [x][v]
  transpose8(r);
  idct8(r);  // along v: [y][x]
  for (int y = 0; y < 8; ++y) _mm256_storeu_ps(dst + y * stride, m(r[y]));
}

#pragma GCC pop_options
#endif

}  // namespace

void forward_dct_8x8(const float *origin, int stride, float *F) {
#if BALANCE_HAVE_AVX2_PATH
  if (simd_avx2()) return forward_dct_avx2(origin, stride, F, aan_descale().data());
#endif
  forward_dct_baseline(origin, stride, F, aan_descale().data());
}

void inverse_dct_8x8(const int16_t *Q, const float *mult, float *dst, int stride) {
#if BALANCE_HAVE_AVX2_PATH
  if (simd_avx2()) return inverse_dct_avx2(Q, mult, dst, stride);
#endif
  inverse_dct_baseline(Q, mult, dst, stride);
}

}  // namespace balance
