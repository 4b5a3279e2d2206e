// SPDX-License-Identifier: LGPL-2.1-or-later
// The one quality -> alpha mapping (codec/quant_tables.h) against libjpeg
// itself: jpeg_set_quality(q, force_baseline) gives the quantization steps
// jpegenc uses at quality q; quant_steps(alpha_from_quality(q)) must give the
// same steps for both tables at every quality the codec supports (5..99), and
// at the qualities outside it those of the nearest supported one (1..4 quantize
// as 5, 100 as 99: the bitstream's alpha range, the paper's 0.02..10).
#include <gtest/gtest.h>

#include <cstdio>
#include <jpeglib.h>

#include "codec/quant_tables.h"

using namespace balance;

namespace {

// libjpeg's steps at quality q (natural order; quantval[] is stored that way).
void libjpeg_steps(int quality, int luma[64], int chroma[64]) {
  jpeg_compress_struct cinfo;
  jpeg_error_mgr err;
  cinfo.err = jpeg_std_error(&err);
  jpeg_create_compress(&cinfo);
  cinfo.in_color_space = JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  for (int k = 0; k < 64; ++k) {
    luma[k] = cinfo.quant_tbl_ptrs[0]->quantval[k];
    chroma[k] = cinfo.quant_tbl_ptrs[1]->quantval[k];
  }
  jpeg_destroy_compress(&cinfo);
}

}  // namespace

TEST(QualityMapping, QuantizerStepsEqualLibjpegAtEveryQuality) {
  for (int q = 1; q <= 100; ++q) {
    const int supported = q < 5 ? 5 : (q > 99 ? 99 : q);
    int luma[64], chroma[64];
    libjpeg_steps(supported, luma, chroma);
    const QuantSteps s = quant_steps(alpha_from_quality(q));
    for (int k = 0; k < 64; ++k) {
      ASSERT_EQ(static_cast<int>(s.luma[k]), luma[k]) << "quality " << q << " luma step " << k;
      ASSERT_EQ(static_cast<int>(s.chroma[k]), chroma[k]) << "quality " << q << " chroma step " << k;
    }
  }
}

TEST(QualityMapping, QualityRoundTripsThroughAlpha) {
  for (int q = 5; q <= 99; ++q) EXPECT_EQ(quality_from_alpha(alpha_from_quality(q)), q) << q;
  EXPECT_EQ(alpha_from_quality(50), 1.0f);
  EXPECT_EQ(alpha_from_quality(30), 1.66f);  // libjpeg's 5000 / 30 = 166, not 50 / 30
}
