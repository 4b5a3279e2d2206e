// SPDX-License-Identifier: LGPL-2.1-or-later
// See scoring.h.
#include "tools/eval-bench/scoring.h"

#include <algorithm>
#include <cmath>

#include "codec/encoder.h"
#include "codec/metrics/image_metrics.h"

namespace balance::eval {

double sigma_r(const Image &shown, const Image &ref, bool luma_only) {
  balance::Encoder a(shown.w, shown.h), b(ref.w, ref.h);
  a.analyze(shown.rgba.data(), shown.w * 4, nullptr);
  b.analyze(ref.rgba.data(), ref.w * 4, nullptr);
  double sum = 0;
  float fa[64], fb[64];
  const int comps = luma_only ? 1 : 3;
  for (size_t blk = 0; blk < a.block_count(); ++blk)
    for (int c = 0; c < comps; ++c) {
      a.weighted_frequencies(blk, c, fa);
      b.weighted_frequencies(blk, c, fb);
      for (int k = 0; k < 64; ++k) sum += double(fa[k] - fb[k]) * (fa[k] - fb[k]);
    }
  return std::sqrt(sum / (a.block_count() * comps * 64.0));
}

void score(FrameRecord &r, const Image &shown, const Image &ref) {
  namespace bm = balance::metrics;
  const bm::ImageView a{shown.rgba.data(), shown.w, shown.h, shown.w * 4, 4};
  const bm::ImageView b{ref.rgba.data(), ref.w, ref.h, ref.w * 4, 4};
  r.psnr = std::min(100.0, bm::psnr_rgb(a, b));
  r.msssim = bm::ms_ssim(a, b);
  r.sigma = sigma_r(shown, ref);
  r.sigma_luma = sigma_r(shown, ref, true);
}

}  // namespace balance::eval
