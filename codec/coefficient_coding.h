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

#include "codec/bit_io.h"

namespace balance {

inline void encode_values(BitWriter &w, const int32_t *v, int n) {
  w.put_se(v[0]);
  int m = 0;
  for (int k = 1; k < n; ++k) m += v[k] != 0;
  w.put_ue(static_cast<uint32_t>(m));
  int run = 0;
  for (int k = 1; k < n && m > 0; ++k) {
    if (v[k] == 0) {
      ++run;
      continue;
    }
    w.put_ue(static_cast<uint32_t>(run));
    const int32_t a = std::abs(v[k]);
    w.put_ue(static_cast<uint32_t>(a - 1));
    w.put(v[k] < 0 ? 1u : 0u, 1);
    run = 0;
    --m;
  }
}

// Fills v[0..n); returns false if the codes do not describe n values.
inline bool decode_values(BitReader &r, int32_t *v, int n) {
  v[0] = r.get_se();
  for (int k = 1; k < n; ++k) v[k] = 0;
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
    v[k++] = r.get(1) ? -static_cast<int32_t>(mag) : static_cast<int32_t>(mag);
  }
  return !r.failed();
}

}  // namespace balance
