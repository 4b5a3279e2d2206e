#include "codec/fast_dct.h"

#include <cmath>

#ifdef __SSE2__
#include <xmmintrin.h>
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

// Forward 1-D AAN of every column (jfdctflt.c).
inline void fdct_cols(const float *in, float *out) {
  for (int x = 0; x < 8; ++x) {
    const float d0 = in[x], d1 = in[8 + x], d2 = in[16 + x], d3 = in[24 + x];
    const float d4 = in[32 + x], d5 = in[40 + x], d6 = in[48 + x], d7 = in[56 + x];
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

}  // namespace balance
