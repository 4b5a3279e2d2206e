// SPDX-License-Identifier: LGPL-2.1-or-later
// Quantization: the JPEG Annex K tables and how alpha scales them.
//
// Source: ITU-T T.81 Annex K, Tables K.1 (luminance) and K.2 (chrominance), and
// libjpeg's jpeg_quality_scaling()/jpeg_add_quant_table():
//   JPEG quality q -> scale S = 5000 / q (q < 50), 200 - 2 q (q >= 50);
//   step Q_k = clamp(floor((T_k * S + 50) / 100), 1, 255)   (baseline).
// Here alpha = S / 100 (alpha 1 = quality 50, 0.02 = 99, 10 = 5) and
//   Q_k(alpha) = clamp(floor(alpha * T_k + 0.5), 1, 255),
// which equals libjpeg's step for every integer quality, so "equal quality" with
// jpegenc means identical quantization steps.  A coefficient F_k (orthonormal DCT,
// the same scale as JPEG's FDCT) is coded as round(F_k / Q_k(alpha)); away from the
// clamps that is round(F_k / (alpha T_k)), the paper's F_alpha = round(F / alpha)
// on the table-weighted frequency W_k = F_k / T_k.
#pragma once

#include <array>

namespace balance {

// The range of alpha, as the bitstream's float32 carries it: quality 99 to 5
// (the paper's alpha_0 and alpha_15).  The one set of these constants: the
// controller (control/alpha_grid.h) uses them too.
constexpr float kAlphaMin = 0.02f;  // quality 99
constexpr float kAlphaMax = 10.0f;  // quality 5

// Table K.1 / K.2 in natural (row-major, v * 8 + u) order.
extern const std::array<int, 64> kLumaTable;
extern const std::array<int, 64> kChromaTable;

// The mapping from JPEG quality to alpha, for everything that takes a quality
// (balanceenc's `quality`, the tools): libjpeg's integer scale S (alpha =
// S / 100, so q < 50 gives floor(5000 / q) / 100, which is 50 / q where q
// divides 5000), so that "quality q" quantizes with jpegenc's steps at q
// (tests/unit/codec/test_quant_libjpeg.cpp checks every quality against
// libjpeg itself).  quality is clamped to 1..100, alpha to [kAlphaMin,
// kAlphaMax]: qualities 1..4 quantize as 5, quality 100 as 99.
float alpha_from_quality(int quality);
int quality_from_alpha(float alpha);  // nearest quality with that scale (inverse)

// Quantization steps Q_k(alpha) for channel 0 (luma) or 1, 2 (chroma).
struct QuantSteps {
  std::array<float, 64> luma, chroma;
  const std::array<float, 64> &channel(int c) const { return c == 0 ? luma : chroma; }
};
QuantSteps quant_steps(float alpha);

// The steps of the luma quantizer on the table-weighted frequencies W_k = F_k /
// T_k (the error model's unit, control/block_deviation.h): Q_k(alpha) / T_k.
// The paper's quantizer F_alpha = round(W / alpha) has alpha there; the
// integer steps above differ from it where alpha T_k is small (at alpha 0.02
// the step is 1 or 2 where alpha T_k is 0.2 to 2.4, up to 5 times alpha) and
// where they clamp at 255 (at alpha 10, 255 / T_k wherever T_k > 25).  The
// error the decoder shows is that of these steps.
std::array<float, 64> luma_weighted_steps(float alpha);

}  // namespace balance
