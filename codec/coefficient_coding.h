// Coding of one block channel's quantized values (the step between zig-zag order
// and LZ4).  LZ4 alone finds repeats but spends 8 bits on every literal, so the
// values are packed first with static Exp-Golomb codes in the spirit of JPEG's
// run/level coding (no tables to transmit, no adaptation):
//
//   se(v_0)                         DC (intra: difference to the previous intra
//                                   block's DC of the channel; delta: residual)
//   ue(m)                           m = number of nonzero v_k, 1 <= k < n
//   m times: ue(r) ue(|v| - 1) s    r = zeros skipped, s = sign bit (1: negative)
//
// v_k are in the level's frequency order (level_frequencies(), zig-zag order for
// the full levels), so the nonzero values cluster at small k.  An all-zero
// residual block channel costs 2 bits, and LZ4 squeezes runs of those to almost
// nothing.
#pragma once

#include <cstdint>
#include <cstdlib>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "codec/bit_io.h"

namespace balance {

// Bit k set where v[k] != 0, k < n (n <= 64).  With SSE2 (x86-64 baseline):
// saturating packs to bytes (a nonzero int32 never packs to 0), compare, movemask,
// 16 values per step as libjpeg-turbo's Huffman encoder does.
inline uint64_t nonzero_mask(const int32_t *v, int n) {
#ifdef __SSE2__
  if (n == 64) {
    uint64_t mask = 0;
    const __m128i zero = _mm_setzero_si128();
    for (int k = 0; k < 64; k += 16) {
      const __m128i *p = reinterpret_cast<const __m128i *>(v + k);
      const __m128i a = _mm_packs_epi32(_mm_loadu_si128(p), _mm_loadu_si128(p + 1));
      const __m128i b = _mm_packs_epi32(_mm_loadu_si128(p + 2), _mm_loadu_si128(p + 3));
      const __m128i bytes = _mm_packs_epi16(a, b);
      const uint32_t zeros = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, zero)));
      mask |= static_cast<uint64_t>(~zeros & 0xFFFFu) << k;
    }
    return mask;
  }
#endif
  uint64_t mask = 0;
  for (int k = 0; k < n; ++k) mask |= static_cast<uint64_t>(v[k] != 0) << k;
  return mask;
}

inline void encode_values(BitWriter &w, const int32_t *v, int n) {
  w.put_se(v[0]);
  uint64_t nonzero = nonzero_mask(v, n) & ~1ull;  // bit k: v[k] != 0, k >= 1
  w.put_ue(static_cast<uint32_t>(__builtin_popcountll(nonzero)));
  int last = 0;
  while (nonzero) {
    const int k = __builtin_ctzll(nonzero);
    nonzero &= nonzero - 1;
    w.put_ue(static_cast<uint32_t>(k - last - 1));
    last = k;
    const uint32_t a = static_cast<uint32_t>(std::abs(v[k]));  // ue(a - 1) then the sign
    const int len = 32 - __builtin_clz(a);
    const uint32_t sign = v[k] < 0 ? 1u : 0u;
    if (len <= 15) {
      w.put((a << 1) | sign, 2 * len);
    } else {
      w.put_ue(a - 1);
      w.put(sign, 1);
    }
  }
}

// Decodes one block channel straight into natural order: value k goes to
// nat[freq[k]], added to what is there if `add` (residual), else stored (the
// caller zeroed nat).  Only the DC and the nonzero values are touched, as in
// libjpeg's Huffman decoder.  Returns false if the codes do not describe n
// values.
inline bool decode_values(BitReader &r, int32_t *nat, const uint8_t *freq, int n, bool add) {
  const int32_t dc = r.get_se();
  nat[freq[0]] = add ? nat[freq[0]] + dc : dc;
  const uint32_t m = r.get_ue();
  if (m > static_cast<uint32_t>(n - 1)) return false;
  int k = 1;
  for (uint32_t i = 0; i < m; ++i) {
    if (k >= n) return false;
    const uint32_t run = r.get_ue();
    if (run > static_cast<uint32_t>(n - 1 - k)) return false;
    k += static_cast<int>(run);
    const uint32_t mag = r.get_ue() + 1u;
    if (mag > 65535u) return false;
    const int32_t value = r.get(1) ? -static_cast<int32_t>(mag) : static_cast<int32_t>(mag);
    const int idx = freq[k++];
    nat[idx] = add ? nat[idx] + value : value;
  }
  return !r.failed();
}

}  // namespace balance
