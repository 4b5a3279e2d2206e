// SPDX-License-Identifier: LGPL-2.1-or-later
// codec-bench: per-frame encode/decode time and bytes of balanceenc/balancedec
// against jpegenc/jpegdec at equal quality, in the same run, on one thread.
//
// Each element runs in a GstHarness, whose push executes the element's chain
// function in the calling thread, so the time of a push is the element's work
// on that frame plus a few microseconds of pad traffic.  Inputs are prepared
// beforehand: balanceenc gets RGBA (its time includes RGB -> YCbCr), jpegenc
// gets Y444 full range (converted before timing; libjpeg-turbo then does no
// colour conversion), so the comparison is, if anything, tilted toward JPEG.
// jpegdec outputs I420 for YCbCr JPEGs (its only mode for them); balancedec
// outputs RGBA.  balanceenc runs with key-int-max=1 (every frame intra, like
// JPEG).  Reported: medians over the frames and ratios balance / jpeg, for the
// elements and for the codec library alone (direct calls on the same frames:
// encode = analyze (colour + DCT) + emit (quantize, code, LZ4), each shown too,
// and Decoder::decode with its LZ4 share).  The elements' time above the
// library's is GStreamer and, for balanceenc, its controller.  BALANCE_SIMD=
// baseline in the environment times the SSE2 kernels instead of AVX2.
//
//   usage: codec-bench [frames] [WxH ...]      (default: 30 1024x600 640x360 320x240)
//   env:   without GST_PLUGIN_PATH the build's plugin is found (tools/common/plugin_find.h).
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <lz4.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/quant_tables.h"
#include "codec/simd_dispatch.h"
#include "control/quantile.h"
#include "tests/unit/codec/test_images.h"
#include "tools/common/cli.h"
#include "tools/common/plugin_find.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// (Timings: finite, never empty.)
double median(std::vector<double> v) { return balance::finite_median(std::move(v)); }

GstBuffer *wrap(const std::vector<uint8_t> &bytes, int i) {
  GstBuffer *b = gst_buffer_new_memdup(bytes.data(), bytes.size());
  GST_BUFFER_PTS(b) = i * (GST_SECOND / 30);
  GST_BUFFER_DURATION(b) = GST_SECOND / 30;
  return b;
}

std::vector<uint8_t> bytes_of(GstBuffer *b) {
  GstMapInfo m;
  gst_buffer_map(b, &m, GST_MAP_READ);
  std::vector<uint8_t> v(m.data, m.data + m.size);
  gst_buffer_unmap(b, &m);
  return v;
}

struct Timing {
  double enc_ms = 0, dec_ms = 0, bytes = 0;
};

// Pushes every input through `desc` and times each push; returns the outputs.
std::vector<std::vector<uint8_t>> run_element(const char *desc, const std::string &caps,
                                              const std::vector<std::vector<uint8_t>> &inputs,
                                              std::vector<double> &times) {
  GstHarness *h = gst_harness_new_parse(desc);
  gst_harness_set_src_caps_str(h, caps.c_str());
  std::vector<std::vector<uint8_t>> out;
  // One untimed warm-up push (negotiation, allocation).
  gst_harness_push(h, wrap(inputs[0], 0));
  gst_buffer_unref(gst_harness_pull(h));
  for (size_t i = 0; i < inputs.size(); ++i) {
    GstBuffer *b = wrap(inputs[i], static_cast<int>(i) + 1);
    const auto t0 = Clock::now();
    const GstFlowReturn r = gst_harness_push(h, b);
    times.push_back(ms_since(t0));
    if (r != GST_FLOW_OK) {
      std::fprintf(stderr, "%s: flow %s\n", desc, gst_flow_get_name(r));
      std::exit(1);
    }
    GstBuffer *o = gst_harness_pull(h);
    out.push_back(bytes_of(o));
    gst_buffer_unref(o);
  }
  gst_harness_teardown(h);
  return out;
}

// RGBA -> Y444 (JPEG full range) with videoconvert, outside any timing.
std::vector<std::vector<uint8_t>> to_y444(const std::vector<std::vector<uint8_t>> &rgba, const std::string &caps) {
  std::vector<double> unused;
  return run_element("videoconvert ! capsfilter caps=\"video/x-raw,format=Y444,colorimetry=1:4:0:0\"", caps, rgba,
                     unused);
}

}  // namespace

const char *kUsage =
    "usage: codec-bench [FRAMES] [WxH ...]   (default: 30 1024x600 640x360 320x240)\n"
    "  balanceenc/balancedec against jpegenc/jpegdec, ms per frame; BALANCE_SIMD=baseline: the SSE2 kernels\n";

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return std::fputs(kUsage, stdout), 0;
  gst_init(&argc, &argv);
  int frames = 30;
  std::vector<std::pair<int, int>> sizes;
  for (int i = 1; i < argc; ++i) {
    int w, h;
    char *end = nullptr;
    const long n = std::strtol(argv[i], &end, 10);
    if (std::sscanf(argv[i], "%dx%d", &w, &h) == 2)
      sizes.emplace_back(w, h);
    else if (*argv[i] && *end == 0)
      frames = std::max(3, static_cast<int>(n));
    else
      return std::fputs(kUsage, stderr), 2;
  }
  if (!balance::find_project_plugin("codec-bench", "balanceenc")) return 1;
  if (sizes.empty()) sizes = {{1024, 600}, {640, 360}, {320, 240}};
  const int qualities[] = {25, 50, 75, 90};

  std::printf("codec-bench: %d frames per case, medians in ms per frame, one thread, %s kernels\n", frames,
              balance::simd_avx2() ? "AVX2" : "baseline (SSE2)");
  std::printf("%-9s %3s | %7s %7s %6s | %7s %6s %6s %6s | %7s %7s %6s | %7s %6s %6s | %7s %7s %6s\n", "size", "q",
              "jpegenc", "bal.enc", "ratio", "lib.enc", "ratio", "analyz", "emit", "jpegdec", "bal.dec", "ratio",
              "lib.dec", "ratio", "lz4dec", "jpeg B", "bal. B", "ratio");
  for (auto [w, h] : sizes) {
    const std::string raw =
        "video/x-raw,format=RGBA,width=" + std::to_string(w) + ",height=" + std::to_string(h) + ",framerate=30/1";
    const std::string y444 = "video/x-raw,format=Y444,colorimetry=1:4:0:0,width=" + std::to_string(w) +
                             ",height=" + std::to_string(h) + ",framerate=30/1";
    const std::string dims = ",width=" + std::to_string(w) + ",height=" + std::to_string(h) + ",framerate=30/1";
    std::vector<std::vector<uint8_t>> rgba;
    for (int i = 0; i < frames; ++i) rgba.push_back(balance::test::smooth_frame(w, h, 4 * i));
    const auto yuv = to_y444(rgba, raw);
    for (int q : qualities) {
      std::vector<double> je, jd, be, bd, js, bs;
      const std::string jdesc = "jpegenc quality=" + std::to_string(q);
      const std::string bdesc = "balanceenc key-int-max=1 quality=" + std::to_string(q);
      const auto jpgs = run_element(jdesc.c_str(), y444, yuv, je);
      const auto bals = run_element(bdesc.c_str(), raw, rgba, be);
      run_element("jpegdec", "image/jpeg" + dims, jpgs, jd);
      run_element("balancedec", "video/x-balance,stream-version=4" + dims, bals, bd);
      for (auto &j : jpgs) js.push_back(static_cast<double>(j.size()));
      for (auto &b : bals) bs.push_back(static_cast<double>(b.size()));

      // The library alone (same frames): encoder split, decoder with its LZ4 share.
      std::vector<double> an, em, de, lz;
      balance::Encoder enc(w, h);
      balance::Decoder dec;
      std::vector<uint8_t> bits, raw_payload, pixels(static_cast<size_t>(w) * h * 4);
      for (int i = 0; i < frames; ++i) {
        auto t0 = Clock::now();
        enc.analyze(rgba[i].data(), static_cast<size_t>(w) * 4, nullptr);
        an.push_back(ms_since(t0));
        t0 = Clock::now();
        enc.emit(balance::alpha_from_quality(q), true, bits);
        em.push_back(ms_since(t0));
        t0 = Clock::now();
        dec.decode(bits.data(), bits.size(), pixels.data(), static_cast<size_t>(w) * 4);
        de.push_back(ms_since(t0));
        const balance::FrameHeader hd = balance::parse_header(bits.data(), bits.size());
        t0 = Clock::now();
        const uint8_t *slice = bits.data() + hd.header_size();
        for (const balance::SliceEntry &s : hd.slices) {  // one LZ4 block per slice (bitstream v3)
          raw_payload.resize(s.raw_size);
          LZ4_decompress_safe(reinterpret_cast<const char *>(slice), reinterpret_cast<char *>(raw_payload.data()),
                              static_cast<int>(s.packed_size), static_cast<int>(s.raw_size));
          slice += s.packed_size;
        }
        lz.push_back(ms_since(t0));
      }
      const double mje = median(je), mbe = median(be), mjd = median(jd), mbd = median(bd);
      const double mjs = median(js), mbs = median(bs);
      std::vector<double> le(an.size());
      for (size_t i = 0; i < an.size(); ++i) le[i] = an[i] + em[i];
      const double mle = median(le), mld = median(de);
      std::printf(
          "%4dx%-4d %3d | %7.3f %7.3f %6.2f | %7.3f %6.2f %6.3f %6.3f | %7.3f %7.3f %6.2f | %7.3f %6.2f "
          "%6.3f | %7.0f %7.0f %6.2f\n",
          w, h, q, mje, mbe, mbe / mje, mle, mle / mje, median(an), median(em), mjd, mbd, mbd / mjd, mld, mld / mjd,
          median(lz), mjs, mbs, mbs / mjs);
      std::fflush(stdout);
    }
  }
  return 0;
}
