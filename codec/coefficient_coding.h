// SPDX-License-Identifier: LGPL-2.1-or-later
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
//
// The kernels work as libjpeg-turbo's Huffman encoder and decoder do: the
// encoder quantizes all 64 coefficients with SIMD (AVX2 when the CPU has it,
// simd_dispatch.h; SSE2 otherwise), finds the nonzero values as a bit mask
// (compare + movemask) in natural order, maps the set bits to code positions
// and then touches only those values (ctz loop); a nonzero value's run and
// magnitude codes go out in one BitWriter::put.  The decoder writes straight
// into the block's int16 natural-order coefficients, touching only the coded
// values, and checks each value's range as it writes it.
#pragma once

#include <cstdint>

#include "codec/bit_io.h"

namespace balance {

// One block channel at `level` (0..7).  Quantizes the 64 coefficients F
// (natural order, zero where the level has no frequency) as
//   q_k = round(F_k * inv_k), half away from zero, clamped to +-32767,
// stores q into ref_out (64 values, natural order) unless it is null, and codes
// the level's values: q - R if the reference R (natural order) is given, else
// q with the DC coded as the difference to `pred`, which becomes q_0.
void encode_block(BitWriter &w, const float *F, const float *inv, int level, const int16_t *R, int16_t *ref_out,
                  int32_t &pred);

// The inverse into Q (64 values in TRANSPOSED order, u * 8 + v: the order
// inverse_dct_8x8() reads, fast_dct.h).  residual: the coded values
// are added to Q (the reference); otherwise Q is overwritten (zeros where
// nothing is coded) and the DC is pred + the coded difference, which becomes
// the new pred.  Returns false if the codes do not describe the level's values
// or a value leaves +-32767 (Q is then partly written).
bool decode_block(BitReader &r, int level, bool residual, int16_t *Q, int32_t &pred);

// Reads past one residual block channel without a reference to add it to (a
// decoder that lost the reference's slice): the same structure checks as
// decode_block, values only bounded by the largest residual, +-2 x 32767.
bool skip_block(BitReader &r, int level);

}  // namespace balance
