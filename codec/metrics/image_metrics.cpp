// SPDX-License-Identifier: LGPL-2.1-or-later
// PSNR, SSIM and MS-SSIM; the math and its sources are stated in image_metrics.h.
#include "codec/metrics/image_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace balance::metrics {
namespace {

constexpr double kPeak = 255.0;
constexpr double kC1 = (0.01 * kPeak) * (0.01 * kPeak);
constexpr double kC2 = (0.03 * kPeak) * (0.03 * kPeak);
constexpr int kWindow = 11;
constexpr double kSigma = 1.5;
constexpr std::array<double, 5> kScaleWeights = {0.0448, 0.2856, 0.3001, 0.2363, 0.1333};

void check_pair(const ImageView &a, const ImageView &b) {
  check_image(a);
  check_image(b);
  if (a.width != b.width || a.height != b.height)
    throw MetricError("metrics: image sizes differ (" + std::to_string(a.width) + "x" + std::to_string(a.height) +
                      " vs " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
  if ((a.channels == 1) != (b.channels == 1))
    throw MetricError("metrics: cannot compare a gray image with a colour image");
}

void check_planes(const Plane &a, const Plane &b) {
  if (a.width <= 0 || a.height <= 0 || a.v.size() != static_cast<std::size_t>(a.width) * a.height)
    throw MetricError("metrics: malformed plane");
  if (a.width != b.width || a.height != b.height || a.v.size() != b.v.size())
    throw MetricError("metrics: plane sizes differ");
}

// Normalized 1-D Gaussian of odd size n with sigma 1.5 (the 2-D window is its outer
// product, so filtering is separable).
std::vector<double> gaussian(int n) {
  std::vector<double> g(n);
  const int r = n / 2;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = i - r;
    g[i] = std::exp(-d * d / (2.0 * kSigma * kSigma));
    sum += g[i];
  }
  for (double &x : g) x /= sum;
  return g;
}

// "Valid" separable filtering: output (w - n + 1) x (h - n + 1).
std::vector<double> filter_valid(const std::vector<double> &in, int w, int h, const std::vector<double> &g) {
  const int n = static_cast<int>(g.size());
  const int ow = w - n + 1, oh = h - n + 1;
  std::vector<double> tmp(static_cast<std::size_t>(ow) * h);
  for (int y = 0; y < h; ++y) {
    const double *row = &in[static_cast<std::size_t>(y) * w];
    for (int x = 0; x < ow; ++x) {
      double s = 0.0;
      for (int k = 0; k < n; ++k) s += g[k] * row[x + k];
      tmp[static_cast<std::size_t>(y) * ow + x] = s;
    }
  }
  std::vector<double> out(static_cast<std::size_t>(ow) * oh, 0.0);
  for (int y = 0; y < oh; ++y)
    for (int k = 0; k < n; ++k) {
      const double gk = g[k];
      const double *src = &tmp[static_cast<std::size_t>(y + k) * ow];
      double *dst = &out[static_cast<std::size_t>(y) * ow];
      for (int x = 0; x < ow; ++x) dst[x] += gk * src[x];
    }
  return out;
}

double channel_value(const ImageView &img, int x, int y, int c) {
  return img.data[static_cast<std::ptrdiff_t>(y) * img.stride + static_cast<std::ptrdiff_t>(x) * img.channels + c];
}

}  // namespace

void check_image(const ImageView &img) {
  if (!img.data) throw MetricError("metrics: image has no data");
  if (img.width <= 0 || img.height <= 0) throw MetricError("metrics: empty image");
  if (img.channels != 1 && img.channels != 3 && img.channels != 4)
    throw MetricError("metrics: channels must be 1, 3 or 4, got " + std::to_string(img.channels));
  if (img.stride < static_cast<std::ptrdiff_t>(img.width) * img.channels)
    throw MetricError("metrics: stride smaller than a row");
}

Plane luma(const ImageView &img) {
  check_image(img);
  Plane p;
  p.width = img.width;
  p.height = img.height;
  p.v.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double l = img.channels == 1 ? channel_value(img, x, y, 0)
                                         : 0.299 * channel_value(img, x, y, 0) + 0.587 * channel_value(img, x, y, 1) +
                                               0.114 * channel_value(img, x, y, 2);
      p.v[static_cast<std::size_t>(y) * img.width + x] = l;
    }
  return p;
}

double psnr_from_mse(double mse, double peak) {
  if (!(mse >= 0.0) || !std::isfinite(mse)) throw MetricError("metrics: MSE must be finite and >= 0");
  if (mse == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(peak * peak / mse);
}

double mse_rgb(const ImageView &a, const ImageView &b) {
  check_pair(a, b);
  const int nc = a.channels == 1 ? 1 : 3;
  double sum = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < nc; ++c) {
        const double d = channel_value(a, x, y, c) - channel_value(b, x, y, c);
        sum += d * d;
      }
  return sum / (static_cast<double>(a.width) * a.height * nc);
}

double psnr_rgb(const ImageView &a, const ImageView &b) { return psnr_from_mse(mse_rgb(a, b)); }

double psnr_luma(const ImageView &a, const ImageView &b) {
  check_pair(a, b);
  const Plane la = luma(a), lb = luma(b);
  double sum = 0.0;
  for (std::size_t i = 0; i < la.v.size(); ++i) {
    const double d = la.v[i] - lb.v[i];
    sum += d * d;
  }
  return psnr_from_mse(sum / static_cast<double>(la.v.size()));
}

SsimParts ssim_parts(const Plane &a, const Plane &b) {
  check_planes(a, b);
  int n = std::min({kWindow, a.width, a.height});
  if (n % 2 == 0) --n;
  const std::vector<double> g = gaussian(n);
  const std::size_t count = a.v.size();
  std::vector<double> aa(count), bb(count), ab(count);
  for (std::size_t i = 0; i < count; ++i) {
    aa[i] = a.v[i] * a.v[i];
    bb[i] = b.v[i] * b.v[i];
    ab[i] = a.v[i] * b.v[i];
  }
  const std::vector<double> mu_a = filter_valid(a.v, a.width, a.height, g);
  const std::vector<double> mu_b = filter_valid(b.v, a.width, a.height, g);
  const std::vector<double> e_aa = filter_valid(aa, a.width, a.height, g);
  const std::vector<double> e_bb = filter_valid(bb, a.width, a.height, g);
  const std::vector<double> e_ab = filter_valid(ab, a.width, a.height, g);
  double sum_ssim = 0.0, sum_cs = 0.0;
  for (std::size_t i = 0; i < mu_a.size(); ++i) {
    const double ma = mu_a[i], mb = mu_b[i];
    // Variances can come out a hair below 0 from cancellation; they are >= 0.
    const double va = std::max(0.0, e_aa[i] - ma * ma);
    const double vb = std::max(0.0, e_bb[i] - mb * mb);
    const double cov = e_ab[i] - ma * mb;
    const double l = (2.0 * ma * mb + kC1) / (ma * ma + mb * mb + kC1);
    const double cs = (2.0 * cov + kC2) / (va + vb + kC2);
    sum_ssim += l * cs;
    sum_cs += cs;
  }
  const double windows = static_cast<double>(mu_a.size());
  return {sum_ssim / windows, sum_cs / windows};
}

double ssim(const Plane &a, const Plane &b) { return ssim_parts(a, b).ssim; }

Plane downsample2(const Plane &p) {
  if (p.width <= 0 || p.height <= 0) throw MetricError("metrics: malformed plane");
  Plane o;
  o.width = std::max(1, p.width / 2);
  o.height = std::max(1, p.height / 2);
  o.v.resize(static_cast<std::size_t>(o.width) * o.height);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      double s = 0.0;
      int n = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = 2 * x + dx, sy = 2 * y + dy;
          if (sx < p.width && sy < p.height) {
            s += p.at(sx, sy);
            ++n;
          }
        }
      o.v[static_cast<std::size_t>(y) * o.width + x] = s / n;
    }
  return o;
}

double ms_ssim(const Plane &a, const Plane &b) {
  check_planes(a, b);
  Plane pa = a, pb = b;
  double result = 1.0;
  for (std::size_t j = 0; j < kScaleWeights.size(); ++j) {
    const SsimParts parts = ssim_parts(pa, pb);
    const bool last = j + 1 == kScaleWeights.size();
    const double factor = std::max(0.0, last ? parts.ssim : parts.cs);
    result *= std::pow(factor, kScaleWeights[j]);
    if (!last) {
      pa = downsample2(pa);
      pb = downsample2(pb);
    }
  }
  return result;
}

double ssim_blockwise(const Plane &a, const Plane &b) {
  check_planes(a, b);
  if (a.width < 8 || a.height < 8) throw MetricError("metrics: blockwise SSIM needs >= 8x8");
  const int bw = a.width / 4, bh = a.height / 4;
  // Sums over each 4x4 block: s1, s2, ss (= sum a^2 + b^2), s12.
  std::vector<std::array<double, 4>> sums(static_cast<std::size_t>(bw) * bh);
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      std::array<double, 4> s{0, 0, 0, 0};
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
          const double va = a.at(4 * bx + x, 4 * by + y), vb = b.at(4 * bx + x, 4 * by + y);
          s[0] += va;
          s[1] += vb;
          s[2] += va * va + vb * vb;
          s[3] += va * vb;
        }
      sums[static_cast<std::size_t>(by) * bw + bx] = s;
    }
  // ffmpeg's constants on the 64-pixel sums (rounded to integers as there).
  const double c1 = std::floor(0.01 * 0.01 * kPeak * kPeak * 64 + 0.5);
  const double c2 = std::floor(0.03 * 0.03 * kPeak * kPeak * 64 * 63 + 0.5);
  double total = 0.0;
  for (int by = 0; by + 1 < bh; ++by)
    for (int bx = 0; bx + 1 < bw; ++bx) {
      std::array<double, 4> s{0, 0, 0, 0};
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          for (int k = 0; k < 4; ++k) s[k] += sums[static_cast<std::size_t>(by + dy) * bw + bx + dx][k];
      const double vars = s[2] * 64 - s[0] * s[0] - s[1] * s[1];
      const double covar = s[3] * 64 - s[0] * s[1];
      total += (2 * s[0] * s[1] + c1) * (2 * covar + c2) / ((s[0] * s[0] + s[1] * s[1] + c1) * (vars + c2));
    }
  return total / (static_cast<double>(bw - 1) * (bh - 1));
}

double ssim(const ImageView &a, const ImageView &b) {
  check_pair(a, b);
  return ssim(luma(a), luma(b));
}

double ms_ssim(const ImageView &a, const ImageView &b) {
  check_pair(a, b);
  return ms_ssim(luma(a), luma(b));
}

}  // namespace balance::metrics
