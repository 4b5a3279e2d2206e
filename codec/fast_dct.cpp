#include "codec/fast_dct.h"

#include <cmath>

namespace balance {

namespace {

// One forward 1-D AAN pass over 8 values spaced `step` apart (jfdctflt.c).
inline void fdct_1d(float *d, int step) {
  float *p0 = d, *p1 = d + step, *p2 = d + 2 * step, *p3 = d + 3 * step;
  float *p4 = d + 4 * step, *p5 = d + 5 * step, *p6 = d + 6 * step, *p7 = d + 7 * step;
  const float tmp0 = *p0 + *p7, tmp7 = *p0 - *p7;
  const float tmp1 = *p1 + *p6, tmp6 = *p1 - *p6;
  const float tmp2 = *p2 + *p5, tmp5 = *p2 - *p5;
  const float tmp3 = *p3 + *p4, tmp4 = *p3 - *p4;

  // Even part.
  float tmp10 = tmp0 + tmp3, tmp13 = tmp0 - tmp3;
  float tmp11 = tmp1 + tmp2, tmp12 = tmp1 - tmp2;
  *p0 = tmp10 + tmp11;
  *p4 = tmp10 - tmp11;
  const float z1 = (tmp12 + tmp13) * 0.707106781f;
  *p2 = tmp13 + z1;
  *p6 = tmp13 - z1;

  // Odd part.
  tmp10 = tmp4 + tmp5;
  tmp11 = tmp5 + tmp6;
  tmp12 = tmp6 + tmp7;
  const float z5 = (tmp10 - tmp12) * 0.382683433f;
  const float z2 = 0.541196100f * tmp10 + z5;
  const float z4 = 1.306562965f * tmp12 + z5;
  const float z3 = tmp11 * 0.707106781f;
  const float z11 = tmp7 + z3, z13 = tmp7 - z3;
  *p5 = z13 + z2;
  *p3 = z13 - z2;
  *p1 = z11 + z4;
  *p7 = z11 - z4;
}

// One inverse 1-D AAN pass (jidctflt.c).
inline void idct_1d(float *d, int step) {
  float *p0 = d, *p1 = d + step, *p2 = d + 2 * step, *p3 = d + 3 * step;
  float *p4 = d + 4 * step, *p5 = d + 5 * step, *p6 = d + 6 * step, *p7 = d + 7 * step;

  // Even part.
  float tmp10 = *p0 + *p4, tmp11 = *p0 - *p4;
  const float tmp13 = *p2 + *p6;
  const float tmp12 = (*p2 - *p6) * 1.414213562f - tmp13;
  const float tmp0 = tmp10 + tmp13, tmp3 = tmp10 - tmp13;
  const float tmp1 = tmp11 + tmp12, tmp2 = tmp11 - tmp12;

  // Odd part.
  const float z13 = *p5 + *p3, z10 = *p5 - *p3;
  const float z11 = *p1 + *p7, z12 = *p1 - *p7;
  const float tmp7 = z11 + z13;
  tmp11 = (z11 - z13) * 1.414213562f;
  const float z5 = (z10 + z12) * 1.847759065f;
  tmp10 = 1.082392200f * z12 - z5;
  const float tmp12o = -2.613125930f * z10 + z5;
  const float tmp6 = tmp12o - tmp7;
  const float tmp5 = tmp11 - tmp6;
  const float tmp4 = tmp10 + tmp5;

  *p0 = tmp0 + tmp7;
  *p7 = tmp0 - tmp7;
  *p1 = tmp1 + tmp6;
  *p6 = tmp1 - tmp6;
  *p2 = tmp2 + tmp5;
  *p5 = tmp2 - tmp5;
  *p4 = tmp3 + tmp4;
  *p3 = tmp3 - tmp4;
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
  for (int y = 0; y < 8; ++y) fdct_1d(block + 8 * y, 1);
  for (int x = 0; x < 8; ++x) fdct_1d(block + x, 8);
}

void inverse_aan(float *block) {
  for (int x = 0; x < 8; ++x) idct_1d(block + x, 8);
  for (int y = 0; y < 8; ++y) idct_1d(block + 8 * y, 1);
}

const std::array<float, 64> &aan_scale() {
  static const std::array<float, 64> scale = make_scale();
  return scale;
}

}  // namespace balance
