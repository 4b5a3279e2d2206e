// SPDX-License-Identifier: LGPL-2.1-or-later
// Image quality metrics for the evaluation: PSNR (RGB and luma), SSIM and MS-SSIM.
//
// Math and sources:
//   MSE over N samples: (1/N) sum (a - b)^2; PSNR = 10 log10(255^2 / MSE) dB.
//   Identical images have MSE 0: PSNR is +infinity (never NaN).
//   Luma: Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601 weights, full range, no
//   rounding); a one-channel image is its own luma.
//   SSIM (Wang, Bovik, Sheikh, Simoncelli 2004; as used by Wang, Simoncelli, Bovik
//   2003 for MS-SSIM): per window with weights w (sum 1),
//       mu_x = sum w x,  s_xx = sum w x^2 - mu_x^2,  s_xy = sum w x y - mu_x mu_y,
//       l  = (2 mu_x mu_y + C1) / (mu_x^2 + mu_y^2 + C1),
//       cs = (2 s_xy + C2) / (s_xx + s_yy + C2),   SSIM = l cs,
//   C1 = (0.01 L)^2, C2 = (0.03 L)^2, L = 255, window 11x11 Gaussian sigma 1.5,
//   windows entirely inside the image ("valid"), SSIM = mean over windows.
//   MS-SSIM (Wang, Simoncelli, Bovik 2003): 5 scales, weights 0.0448, 0.2856,
//   0.3001, 0.2363, 0.1333, 2x2 average downsampling between scales,
//       MS-SSIM = prod_{j<5} cs_j^{w_j} * SSIM_5^{w_5}.
//   Conditioning: C1, C2 > 0 keep every ratio finite (flat images give 1).
//   cs and SSIM can be negative for anti-correlated images; a fractional power of a
//   negative number is undefined, so each factor is clamped to >= 0 before the
//   power (as pytorch-msssim's "relu" option), which keeps MS-SSIM in [0, 1].
//   Small images: a scale smaller than 11 pixels uses the largest odd window that
//   fits (the same sigma, renormalized); a dimension of 1 is not halved further.
//   ssim_blockwise() is ffmpeg's/x264's approximation (overlapping 8x8 box windows
//   on a 4-pixel grid, unbiased-variance constant 64*63 C2 and 64 C1 on the sums,
//   exactly as libavfilter/vf_ssim.c); it exists to check the SSIM formula against
//   ffmpeg's ssim filter and is not used for results.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace balance::metrics {

class MetricError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A borrowed 8-bit image: channels 1 (gray), 3 (RGB) or 4 (RGBA, alpha ignored).
struct ImageView {
  const std::uint8_t *data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // bytes per row, >= width * channels
  int channels = 0;
};

// A plane of doubles, row major, no padding.
struct Plane {
  int width = 0;
  int height = 0;
  std::vector<double> v;
  double at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
};

// Throws MetricError when the view is not a valid image.
void check_image(const ImageView &img);

Plane luma(const ImageView &img);

double psnr_from_mse(double mse, double peak = 255.0);
double mse_rgb(const ImageView &a, const ImageView &b);  // over R, G, B (gray: the one channel)
double psnr_rgb(const ImageView &a, const ImageView &b);
double psnr_luma(const ImageView &a, const ImageView &b);

struct SsimParts {
  double ssim = 1.0;  // mean of l * cs
  double cs = 1.0;    // mean of cs
};

SsimParts ssim_parts(const Plane &a, const Plane &b);  // Gaussian window, valid region
double ssim(const Plane &a, const Plane &b);
double ms_ssim(const Plane &a, const Plane &b);
double ssim_blockwise(const Plane &a, const Plane &b);  // ffmpeg's approximation; >= 8x8

// Luma-based convenience forms for RGB(A) images.
double ssim(const ImageView &a, const ImageView &b);
double ms_ssim(const ImageView &a, const ImageView &b);

Plane downsample2(const Plane &p);

}  // namespace balance::metrics
