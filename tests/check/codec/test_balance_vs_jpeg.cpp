// SPDX-License-Identifier: LGPL-2.1-or-later
// Our full-level intra frame against jpegenc at equal quality on the same frames,
// both at 4:4:4: jpegenc is fed Y444 with JPEG full-range colorimetry (its SOF
// then has 1x1 sampling for all components, checked below).  jpegdec in 1.22
// always outputs I420 for YCbCr JPEGs, which would halve the chroma and charge
// that to JPEG, so the JPEG is decoded here with libjpeg itself (the library
// jpegdec wraps) straight to RGB.  Asserted: PSNR within 1 dB, size at most
// 1.5x.  The figures are printed (docs/design/codec.md quotes them).
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include <jpeglib.h>

#include "tests/check/codec/check_util.h"

using namespace balance::test;

static const int W = 256, H = 192;

struct Result {
  double psnr;
  size_t bytes;
};

// Decodes a baseline JPEG to RGBA with libjpeg; checks 4:4:4 sampling.
static std::vector<uint8_t> decode_jpeg(const std::vector<uint8_t> &jpg) {
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr jerr;
  cinfo.err = jpeg_std_error(&jerr);
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, jpg.data(), jpg.size());
  fail_unless_equals_int(jpeg_read_header(&cinfo, TRUE), JPEG_HEADER_OK);
  fail_unless_equals_int(cinfo.num_components, 3);
  for (int c = 0; c < 3; ++c)
    fail_unless(cinfo.comp_info[c].h_samp_factor == 1 && cinfo.comp_info[c].v_samp_factor == 1, "JPEG is not 4:4:4");
  cinfo.out_color_space = JCS_EXT_RGBA;
  jpeg_start_decompress(&cinfo);
  std::vector<uint8_t> out(static_cast<size_t>(W) * H * 4);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = &out[static_cast<size_t>(cinfo.output_scanline) * W * 4];
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return out;
}

static Result run_jpeg(int quality, const std::vector<uint8_t> &img) {
  gchar *caps = g_strdup_printf("video/x-raw,format=RGBA,width=%d,height=%d,framerate=30/1", W, H);
  gchar *desc = g_strdup_printf(
      "videoconvert ! capsfilter caps=\"video/x-raw,format=Y444,colorimetry=1:4:0:0\" ! jpegenc quality=%d", quality);
  GstHarness *enc = gst_harness_new_parse(desc);
  gst_harness_set_src_caps_str(enc, caps);
  fail_unless_equals_int(gst_harness_push(enc, rgba_buffer(img, 0, GST_SECOND / 30)), GST_FLOW_OK);
  GstBuffer *coded = gst_harness_pull(enc);
  const auto bytes = buffer_bytes(coded);
  gst_buffer_unref(coded);
  gst_harness_teardown(enc);
  g_free(desc);
  g_free(caps);
  return {psnr_rgb(img, decode_jpeg(bytes)), bytes.size()};
}

static Result run(const char *enc_desc, const char *dec_desc, const char *coded_caps, const std::vector<uint8_t> &img) {
  gchar *caps = g_strdup_printf("video/x-raw,format=RGBA,width=%d,height=%d,framerate=30/1", W, H);
  GstHarness *enc = gst_harness_new_parse(enc_desc);
  gst_harness_set_src_caps_str(enc, caps);
  fail_unless_equals_int(gst_harness_push(enc, rgba_buffer(img, 0, GST_SECOND / 30)), GST_FLOW_OK);
  GstBuffer *coded = gst_harness_pull(enc);
  const size_t bytes = gst_buffer_get_size(coded);

  GstHarness *dec = gst_harness_new_parse(dec_desc);
  gchar *ccaps = g_strdup_printf("%s,width=%d,height=%d,framerate=30/1", coded_caps, W, H);
  gst_harness_set_src_caps_str(dec, ccaps);
  fail_unless_equals_int(gst_harness_push(dec, coded), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(dec);
  const double p = psnr_rgb(img, rgba_pixels(out, W, H));
  gst_buffer_unref(out);
  gst_harness_teardown(dec);
  gst_harness_teardown(enc);
  g_free(ccaps);
  g_free(caps);
  return {p, bytes};
}

static std::vector<uint8_t> textured_frame() {
  auto img = smooth_frame(W, H);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> d(-6, 6);
  for (size_t i = 0; i < img.size(); ++i)
    if (i % 4 != 3) img[i] = static_cast<uint8_t>(std::clamp(img[i] + d(rng), 0, 255));
  return img;
}

GST_START_TEST(test_against_jpeg) {
  const struct {
    const char *name;
    std::vector<uint8_t> img;
  } frames[] = {{"smooth", smooth_frame(W, H)}, {"textured", textured_frame()}};
  for (const auto &f : frames)
    for (int q : {25, 50, 75, 90}) {
      gchar *be = g_strdup_printf("balanceenc quality=%d", q);
      const Result j = run_jpeg(q, f.img);
      const Result b = run(be, "balancedec", "video/x-balance,stream-version=4", f.img);
      g_free(be);
      const double size_ratio = static_cast<double>(b.bytes) / j.bytes;
      std::printf("%-8s q=%2d  jpeg %6zu B %6.2f dB | balance %6zu B %6.2f dB | size x%.3f, %+.2f dB\n", f.name, q,
                  j.bytes, j.psnr, b.bytes, b.psnr, size_ratio, b.psnr - j.psnr);
      fail_unless(b.psnr >= j.psnr - 1.0, "%s q=%d: %.2f dB vs jpeg %.2f dB", f.name, q, b.psnr, j.psnr);
      fail_unless(size_ratio <= 1.5, "%s q=%d: %zu B vs jpeg %zu B", f.name, q, b.bytes, j.bytes);
    }
}
GST_END_TEST;

static Suite *balance_vs_jpeg_suite(void) {
  Suite *s = suite_create("balance_vs_jpeg");
  TCase *tc = tcase_create("general");
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_against_jpeg);
  return s;
}

GST_CHECK_MAIN(balance_vs_jpeg);
