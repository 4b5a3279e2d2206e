// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/coefficient_coding.h"

#include <array>
#include <cstdlib>
#include <cstring>

#include "codec/block_levels.h"
#include "codec/simd_dispatch.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if BALANCE_HAVE_AVX2_PATH
#include <immintrin.h>
#endif

namespace balance {

namespace {

// Per level: the code position k of each natural index (level_frequencies()
// inverted), the natural indices the level codes as a bit mask, and the
// frequencies as transposed indices (u * 8 + v; the decoder's order).
struct LevelMaps {
  std::array<std::array<uint8_t, 64>, kNumLevels> position{}, transposed{};
  std::array<uint64_t, kNumLevels> natural_mask{};
  LevelMaps() {
    for (int l = 0; l < kNumLevels; ++l) {
      const uint8_t *freq = level_frequencies(l);
      for (int k = 0; k < level_sample_count(l); ++k) {
        position[l][freq[k]] = static_cast<uint8_t>(k);
        natural_mask[l] |= 1ull << freq[k];
        transposed[l][k] = static_cast<uint8_t>((freq[k] % 8) * 8 + freq[k] / 8);
      }
    }
  }
};
const LevelMaps kMaps;

// ---- quantize all 64, and the mask of the values to code ----
//
// q_k = round(F_k * inv_k) (half away from zero, clamped) into q; returns the
// mask with bit k set where q_k != R_k (natural order).

const int16_t kZeroReference[64] = {};

#ifdef __SSE2__
uint64_t quantize_sse2(const float *F, const float *inv, const int16_t *R, int16_t *q) {
  const __m128 sign = _mm_set1_ps(-0.0f), half = _mm_set1_ps(0.5f);
  const __m128 lo = _mm_set1_ps(-32767.0f), hi = _mm_set1_ps(32767.0f);
  auto one = [&](int k) {
    const __m128 x = _mm_mul_ps(_mm_loadu_ps(F + k), _mm_loadu_ps(inv + k));
    const __m128 r = _mm_add_ps(x, _mm_or_ps(_mm_and_ps(x, sign), half));
    return _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(r, lo), hi));
  };
  uint64_t mask = 0;
  for (int k = 0; k < 64; k += 16) {
    const __m128i a = _mm_packs_epi32(one(k), one(k + 4)), b = _mm_packs_epi32(one(k + 8), one(k + 12));
    _mm_storeu_si128(reinterpret_cast<__m128i *>(q + k), a);
    _mm_storeu_si128(reinterpret_cast<__m128i *>(q + k + 8), b);
    const __m128i ra = _mm_loadu_si128(reinterpret_cast<const __m128i *>(R + k));
    const __m128i rb = _mm_loadu_si128(reinterpret_cast<const __m128i *>(R + k + 8));
    const __m128i eq = _mm_packs_epi16(_mm_cmpeq_epi16(a, ra), _mm_cmpeq_epi16(b, rb));
    mask |= static_cast<uint64_t>(~static_cast<uint32_t>(_mm_movemask_epi8(eq)) & 0xFFFFu) << k;
  }
  return mask;
}
#else
uint64_t quantize_scalar(const float *F, const float *inv, const int16_t *R, int16_t *q) {
  uint64_t mask = 0;
  for (int k = 0; k < 64; ++k) {
    const float x = F[k] * inv[k];
    const float r = x + (x >= 0.0f ? 0.5f : -0.5f);
    q[k] = static_cast<int16_t>(r < -32767.0f ? -32767.0f : r > 32767.0f ? 32767.0f : r);
    mask |= static_cast<uint64_t>(q[k] != R[k]) << k;
  }
  return mask;
}
#endif

#if BALANCE_HAVE_AVX2_PATH
#pragma GCC push_options
#pragma GCC target("avx2")

// The SSE2 arithmetic 8 lanes wide; packs work within 128-bit lanes, so a
// 64-bit permute restores the order.
uint64_t quantize_avx2(const float *F, const float *inv, const int16_t *R, int16_t *q) {
  const __m256 sign = _mm256_set1_ps(-0.0f), half = _mm256_set1_ps(0.5f);
  const __m256 lo = _mm256_set1_ps(-32767.0f), hi = _mm256_set1_ps(32767.0f);
  __m256i eq[4];
  for (int j = 0; j < 4; ++j) {
    const int k = 16 * j;
    __m256i i[2];
    for (int h = 0; h < 2; ++h) {
      const __m256 x = _mm256_mul_ps(_mm256_loadu_ps(F + k + 8 * h), _mm256_loadu_ps(inv + k + 8 * h));
      const __m256 r = _mm256_add_ps(x, _mm256_or_ps(_mm256_and_ps(x, sign), half));
      i[h] = _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(r, lo), hi));
    }
    const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi32(i[0], i[1]), 0xD8);
    _mm256_storeu_si256(reinterpret_cast<__m256i *>(q + k), packed);
    eq[j] = _mm256_cmpeq_epi16(packed, _mm256_loadu_si256(reinterpret_cast<const __m256i *>(R + k)));
  }
  const __m256i lo32 = _mm256_permute4x64_epi64(_mm256_packs_epi16(eq[0], eq[1]), 0xD8);
  const __m256i hi32 = _mm256_permute4x64_epi64(_mm256_packs_epi16(eq[2], eq[3]), 0xD8);
  const uint64_t same = static_cast<uint32_t>(_mm256_movemask_epi8(lo32)) |
                        static_cast<uint64_t>(static_cast<uint32_t>(_mm256_movemask_epi8(hi32))) << 32;
  return ~same;
}

#pragma GCC pop_options
#endif

inline uint64_t quantize(const float *F, const float *inv, const int16_t *R, int16_t *q) {
#if BALANCE_HAVE_AVX2_PATH
  if (simd_avx2()) return quantize_avx2(F, inv, R, q);
#endif
#ifdef __SSE2__
  return quantize_sse2(F, inv, R, q);
#else
  return quantize_scalar(F, inv, R, q);
#endif
}

inline int bit_length(uint32_t x) { return 32 - __builtin_clz(x); }  // x > 0

}  // namespace

void encode_block(BitWriter &w, const float *F, const float *inv, int level, const int16_t *R, int16_t *ref_out,
                  int32_t &pred) {
  alignas(32) int16_t scratch[64];
  int16_t *q = ref_out ? ref_out : scratch;
  const int16_t *ref = R ? R : kZeroReference;  // intra values are q - 0
  // Nonzero AC values, moved from natural order to code order.
  uint64_t natural = quantize(F, inv, ref, q) & kMaps.natural_mask[level] & ~1ull;

  int32_t dc;
  if (R) {
    dc = q[0] - R[0];
  } else {
    dc = q[0] - pred;
    pred = q[0];
  }
  const uint8_t *position = kMaps.position[level].data();
  uint64_t coded = 0;
  uint32_t m = 0;
  while (natural) {
    coded |= 1ull << position[__builtin_ctzll(natural)];
    natural &= natural - 1;
    ++m;
  }
  w.put_se(dc);
  w.put_ue(m);

  const uint8_t *freq = level_frequencies(level);
  int last = 0;
  while (coded) {
    const int k = __builtin_ctzll(coded);
    coded &= coded - 1;
    const int i = freq[k];
    const int32_t value = q[i] - ref[i];
    const uint32_t run1 = static_cast<uint32_t>(k - last);  // ue(run) is run + 1 in 2 len - 1 bits
    last = k;
    // ue(a - 1) then the sign is a and the sign bit in 2 len(a) <= 32 bits
    // (|value| <= 65534).
    const uint32_t a = static_cast<uint32_t>(std::abs(value));
    const uint32_t sign = value < 0 ? 1u : 0u;
    const int run_bits = 2 * bit_length(run1) - 1, mag_bits = 2 * bit_length(a);
    if (run_bits + mag_bits <= 32) {
      w.put((run1 << mag_bits) | (a << 1) | sign, run_bits + mag_bits);
    } else {
      w.put_ue(run1 - 1u);
      w.put((a << 1) | sign, mag_bits);
    }
  }
}

bool decode_block(BitReader &r, int level, bool residual, int16_t *Q, int32_t &pred) {
  const int n = level_sample_count(level);
  const uint8_t *freq = kMaps.transposed[level].data();  // freq[0] = 0, the DC, at every level
  if (!residual) std::memset(Q, 0, 64 * sizeof(int16_t));
  const int32_t dc = r.get_se();
  const int32_t v0 = residual ? Q[0] + dc : pred + dc;
  if (!residual) pred = v0;
  if (v0 < -32767 || v0 > 32767) return false;
  Q[0] = static_cast<int16_t>(v0);
  const uint32_t m = r.get_ue();
  if (m > static_cast<uint32_t>(n - 1)) return false;
  int k = 1;
  for (uint32_t j = 0; j < m; ++j) {
    if (k >= n) return false;
    const uint32_t run = r.get_ue();
    if (run > static_cast<uint32_t>(n - 1 - k)) return false;
    k += static_cast<int>(run);
    const uint32_t mag = r.get_ue() + 1u;
    if (mag > 32767u + 32767u) return false;
    const int32_t value = r.get(1) ? -static_cast<int32_t>(mag) : static_cast<int32_t>(mag);
    const int i = freq[k++];
    const int32_t out = residual ? Q[i] + value : value;
    if (out < -32767 || out > 32767) return false;
    Q[i] = static_cast<int16_t>(out);
  }
  return !r.failed();
}

bool skip_block(BitReader &r, int level) {
  const int n = level_sample_count(level);
  const int32_t dc = r.get_se();
  if (dc < -2 * 32767 || dc > 2 * 32767) return false;
  const uint32_t m = r.get_ue();
  if (m > static_cast<uint32_t>(n - 1)) return false;
  int k = 1;
  for (uint32_t j = 0; j < m; ++j) {
    if (k >= n) return false;
    const uint32_t run = r.get_ue();
    if (run > static_cast<uint32_t>(n - 1 - k)) return false;
    k += static_cast<int>(run) + 1;
    const uint32_t mag = r.get_ue() + 1u;
    if (mag > 32767u + 32767u) return false;
    r.get(1);
  }
  return !r.failed();
}

}  // namespace balance
