// SPDX-License-Identifier: LGPL-2.1-or-later
// Metrics against definitions and against ffmpeg's psnr and ssim filters on the same
// images (ffmpeg reads them as raw video).  Required: PSNR within 0.01 dB, SSIM within
// 0.001; identical images give PSNR +inf and MS-SSIM 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "codec/metrics/image_metrics.h"

namespace bm = balance::metrics;

namespace {

struct Image {
  int w, h, c;
  std::vector<std::uint8_t> px;
  bm::ImageView view() const { return {px.data(), w, h, static_cast<std::ptrdiff_t>(w) * c, c}; }
};

std::uint8_t clamp8(double v) { return static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v)))); }

// A volume-rendering-like picture: smooth shapes, an edge, some texture.
Image make_image(int w, int h, int c, unsigned seed) {
  Image img{w, h, c, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * c)};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-8, 8);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        double v =
            40 + 150 * std::exp(-((x - w * 0.4) * (x - w * 0.4) + (y - h * 0.5) * (y - h * 0.5)) / (0.05 * w * w));
        v += 30 * std::sin(0.3 * x + k) * std::cos(0.2 * y);
        if (x > w * 0.7) v += 50;
        img.px[(static_cast<std::size_t>(y) * w + x) * c + k] = clamp8(v + noise(rng));
      }
  return img;
}

// The same picture with distortions a codec makes: noise and blockiness.
Image distort(const Image &src, double amount, unsigned seed) {
  Image out = src;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, amount);
  for (int y = 0; y < src.h; ++y)
    for (int x = 0; x < src.w; ++x)
      for (int k = 0; k < src.c; ++k) {
        const std::size_t i = (static_cast<std::size_t>(y) * src.w + x) * src.c + k;
        const std::size_t blk = (static_cast<std::size_t>(y / 8 * 8) * src.w + x / 8 * 8) * src.c + k;
        out.px[i] = clamp8(0.7 * src.px[i] + 0.3 * src.px[blk] + noise(rng));
      }
  return out;
}

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/metrics-test-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  const std::string &path() const { return path_; }

 private:
  std::string path_;
};

void write_raw(const std::string &path, const Image &img) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char *>(img.px.data()), static_cast<std::streamsize>(img.px.size()));
}

bool have_ffmpeg() { return std::system("ffmpeg -hide_banner -version > /dev/null 2>&1") == 0; }

// Runs ffmpeg's filter on two raw images and returns its log (stderr).
std::string run_ffmpeg(const Image &a, const Image &b, const std::string &filter) {
  TempDir dir;
  const std::string fa = dir.path() + "/a.raw", fb = dir.path() + "/b.raw";
  write_raw(fa, a);
  write_raw(fb, b);
  const std::string fmt = a.c == 1 ? "gray" : "rgb24";
  const std::string size = std::to_string(a.w) + "x" + std::to_string(a.h);
  const std::string in = " -f rawvideo -pix_fmt " + fmt + " -s " + size + " -i ";
  const std::string cmd = "ffmpeg -hide_banner -nostats -loglevel info" + in + fa + in + fb + " -lavfi '[0:v][1:v]" +
                          filter + "' -f null - 2>&1";
  std::string out;
  FILE *p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

// The number after `key` in ffmpeg's summary line (e.g. "All:" or "average:").
double parse_after(const std::string &log, const std::string &line_tag, const std::string &key) {
  const std::size_t line = log.rfind(line_tag);
  if (line == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t k = log.find(key, line);
  if (k == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  const std::string rest = log.substr(k + key.size(), 32);
  if (rest.rfind("inf", 0) == 0) return std::numeric_limits<double>::infinity();
  return std::strtod(rest.c_str(), nullptr);
}

}  // namespace

TEST(Psnr, IdenticalIsInfiniteNotNan) {
  const Image a = make_image(32, 24, 3, 1);
  EXPECT_TRUE(std::isinf(bm::psnr_rgb(a.view(), a.view())));
  EXPECT_GT(bm::psnr_rgb(a.view(), a.view()), 0);
  EXPECT_TRUE(std::isinf(bm::psnr_luma(a.view(), a.view())));
  EXPECT_FALSE(std::isnan(bm::psnr_rgb(a.view(), a.view())));
}

TEST(Psnr, KnownValue) {
  // Every sample off by exactly 5: MSE 25, PSNR = 10 log10(65025 / 25) = 34.1514 dB.
  Image a{8, 8, 3, std::vector<std::uint8_t>(192, 100)};
  Image b{8, 8, 3, std::vector<std::uint8_t>(192, 105)};
  EXPECT_NEAR(bm::mse_rgb(a.view(), b.view()), 25.0, 1e-12);
  EXPECT_NEAR(bm::psnr_rgb(a.view(), b.view()), 10 * std::log10(65025.0 / 25), 1e-9);
  EXPECT_NEAR(bm::psnr_luma(a.view(), b.view()), 10 * std::log10(65025.0 / 25), 1e-9);
}

TEST(Psnr, RgbaIgnoresAlphaAndHonoursStride) {
  Image a = make_image(10, 6, 4, 3), b = distort(a, 5, 4);
  for (std::size_t i = 3; i < b.px.size(); i += 4) b.px[i] = 0;  // alpha differs: ignored
  Image a3{10, 6, 3, {}}, b3{10, 6, 3, {}};
  for (std::size_t i = 0; i < a.px.size(); ++i)
    if (i % 4 != 3) {
      a3.px.push_back(a.px[i]);
      b3.px.push_back(b.px[i]);
    }
  EXPECT_DOUBLE_EQ(bm::psnr_rgb(a.view(), b.view()), bm::psnr_rgb(a3.view(), b3.view()));
  // A padded stride reads the same pixels.
  std::vector<std::uint8_t> pad(static_cast<std::size_t>(6) * 50, 7);
  for (int y = 0; y < 6; ++y) std::copy(a.px.begin() + y * 40, a.px.begin() + (y + 1) * 40, pad.begin() + y * 50);
  bm::ImageView padded{pad.data(), 10, 6, 50, 4};
  EXPECT_TRUE(std::isinf(bm::psnr_rgb(padded, a.view())));
}

TEST(Metrics, BadInputThrows) {
  const Image a = make_image(16, 16, 3, 1), b = make_image(16, 8, 3, 1), g = make_image(16, 16, 1, 1);
  EXPECT_THROW(bm::psnr_rgb(a.view(), b.view()), bm::MetricError);
  EXPECT_THROW(bm::psnr_rgb(a.view(), g.view()), bm::MetricError);
  bm::ImageView null_view{nullptr, 4, 4, 12, 3};
  EXPECT_THROW(bm::psnr_rgb(null_view, null_view), bm::MetricError);
  bm::ImageView bad_ch{a.px.data(), 16, 16, 48, 2};
  EXPECT_THROW(bm::ms_ssim(bad_ch, bad_ch), bm::MetricError);
  bm::ImageView bad_stride{a.px.data(), 16, 16, 10, 3};
  EXPECT_THROW(bm::ssim(bad_stride, bad_stride), bm::MetricError);
  EXPECT_THROW(bm::psnr_from_mse(std::nan("")), bm::MetricError);
  const bm::Plane small = bm::luma(make_image(6, 6, 1, 1).view());
  EXPECT_THROW(bm::ssim_blockwise(small, small), bm::MetricError);
}

TEST(Ssim, IdenticalIsOneAtEveryScaleAndSize) {
  for (int s : {1, 3, 11, 40, 200}) {
    const Image a = make_image(s, s == 200 ? 180 : s, 3, 5);
    EXPECT_DOUBLE_EQ(bm::ssim(a.view(), a.view()), 1.0) << s;
    EXPECT_NEAR(bm::ms_ssim(a.view(), a.view()), 1.0, 1e-12) << s;
  }
}

TEST(Ssim, FlatAndDegenerateImagesAreFinite) {
  Image black{24, 24, 3, std::vector<std::uint8_t>(24 * 24 * 3, 0)};
  Image white{24, 24, 3, std::vector<std::uint8_t>(24 * 24 * 3, 255)};
  const double s = bm::ssim(black.view(), white.view());
  // Flat: cs = 1, l = C1 / (255^2 + C1) = 1e-4 / 1.0001.
  EXPECT_NEAR(s, 6.5025 / (65025 + 6.5025), 1e-12);
  const double m = bm::ms_ssim(black.view(), white.view());
  EXPECT_TRUE(std::isfinite(m));
  EXPECT_GE(m, 0.0);
  // Anti-correlated images: cs < 0 is clamped, MS-SSIM stays a number in [0, 1].
  Image a = make_image(64, 64, 1, 9), inv = a;
  for (auto &p : inv.px) p = static_cast<std::uint8_t>(255 - p);
  const double mi = bm::ms_ssim(a.view(), inv.view());
  EXPECT_TRUE(std::isfinite(mi));
  EXPECT_GE(mi, 0.0);
  EXPECT_LE(mi, 1.0);
}

TEST(Ssim, GaussianWindowMatchesDirectDefinition) {
  // Direct per-window evaluation of the 11x11 Gaussian SSIM on a small image.
  const Image a = make_image(20, 16, 1, 11), b = distort(a, 6, 12);
  const bm::Plane pa = bm::luma(a.view()), pb = bm::luma(b.view());
  double g[11], gs = 0;
  for (int i = 0; i < 11; ++i) gs += g[i] = std::exp(-(i - 5) * (i - 5) / 4.5);
  const double c1 = 6.5025, c2 = 58.5225;
  double sum = 0;
  int n = 0;
  for (int y = 0; y + 11 <= 16; ++y)
    for (int x = 0; x + 11 <= 20; ++x) {
      double ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 11; ++i) {
          const double w = g[i] * g[j] / (gs * gs), va = pa.at(x + i, y + j), vb = pb.at(x + i, y + j);
          ma += w * va, mb += w * vb, aa += w * va * va, bb += w * vb * vb, ab += w * va * vb;
        }
      const double sa = aa - ma * ma, sb = bb - mb * mb, sab = ab - ma * mb;
      sum += (2 * ma * mb + c1) * (2 * sab + c2) / ((ma * ma + mb * mb + c1) * (sa + sb + c2));
      ++n;
    }
  EXPECT_NEAR(bm::ssim(pa, pb), sum / n, 1e-9);
}

TEST(MsSsim, MonotoneInDistortionAndDownsampleAverages) {
  const Image a = make_image(192, 176, 3, 21);
  const double m1 = bm::ms_ssim(a.view(), distort(a, 2, 1).view());
  const double m2 = bm::ms_ssim(a.view(), distort(a, 10, 1).view());
  const double m3 = bm::ms_ssim(a.view(), distort(a, 30, 1).view());
  EXPECT_LT(m1, 1.0);
  EXPECT_GT(m1, m2);
  EXPECT_GT(m2, m3);
  bm::Plane p{3, 2, {1, 3, 5, 7, 9, 11}};
  const bm::Plane d = bm::downsample2(p);
  ASSERT_EQ(d.width, 1);
  ASSERT_EQ(d.height, 1);
  EXPECT_DOUBLE_EQ(d.v[0], (1 + 3 + 7 + 9) / 4.0);
}

class FfmpegReference : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed (tools/deps.sh installs it)";
  }
};

TEST_F(FfmpegReference, PsnrRgbAndLumaWithin001dB) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const double amount = 2.0 + 6.0 * seed;
    const Image a = make_image(48, 40, 3, seed), b = distort(a, amount, seed + 10);
    const double ours = bm::psnr_rgb(a.view(), b.view());
    const double ref = parse_after(run_ffmpeg(a, b, "psnr"), "PSNR r:", "average:");
    ASSERT_TRUE(std::isfinite(ref));
    EXPECT_NEAR(ours, ref, 0.01) << "seed " << seed;

    const Image ga = make_image(48, 40, 1, seed), gb = distort(ga, amount, seed + 10);
    const double ours_y = bm::psnr_luma(ga.view(), gb.view());
    const double ref_y = parse_after(run_ffmpeg(ga, gb, "psnr"), "PSNR y:", "average:");
    ASSERT_TRUE(std::isfinite(ref_y));
    EXPECT_NEAR(ours_y, ref_y, 0.01) << "seed " << seed;
  }
  const Image a = make_image(16, 16, 3, 4);
  EXPECT_TRUE(std::isinf(parse_after(run_ffmpeg(a, a, "psnr"), "PSNR r:", "average:")));
  EXPECT_TRUE(std::isinf(bm::psnr_rgb(a.view(), a.view())));
}

TEST_F(FfmpegReference, SsimWithin0001) {
  std::vector<double> gauss, box;
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const double amount = 1.0 + 8.0 * seed;
    const Image a = make_image(64, 48, 1, seed), b = distort(a, amount, seed + 20);
    const bm::Plane pa = bm::luma(a.view()), pb = bm::luma(b.view());
    const double ref = parse_after(run_ffmpeg(a, b, "ssim"), "SSIM Y:", "All:");
    ASSERT_TRUE(std::isfinite(ref));
    // ffmpeg's window approximation, same formula and constants: must agree.
    EXPECT_NEAR(bm::ssim_blockwise(pa, pb), ref, 0.001) << "seed " << seed;
    gauss.push_back(bm::ssim(pa, pb));
    box.push_back(ref);
  }
  // Wang's Gaussian window (fewer effective samples than 8x8 boxes, so lower on white
  // noise by up to ~0.08 here) ranks the distortions the same way.
  for (std::size_t i = 1; i < gauss.size(); ++i) {
    EXPECT_LT(box[i], box[i - 1]);
    EXPECT_LT(gauss[i], gauss[i - 1]);
  }
}
