// SPDX-License-Identifier: LGPL-2.1-or-later
// A shown frame against its level-7 reference: PSNR over RGB, MS-SSIM of the
// luma (codec/metrics/) and sigma_r, the RMS difference of the JPEG-weighted DCT
// frequencies (the error model's unit, codec/level_deviation.h).
#pragma once

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// Over the Y, Cb and Cr frequencies of every block; with luma_only over Y
// alone, the controller's E (control/frame_error.h) in the same unit.
double sigma_r(const Image &shown, const Image &ref, bool luma_only = false);

// Fills r.psnr (capped at 100 dB: identical frames have infinite PSNR and the
// averages would be too), r.msssim, r.sigma and r.sigma_luma.
void score(FrameRecord &r, const Image &shown, const Image &ref);

}  // namespace balance::eval
