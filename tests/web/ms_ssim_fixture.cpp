// SPDX-License-Identifier: LGPL-2.1-or-later
// Prints the MS-SSIM (codec/metrics/image_metrics.h, on luma) of two raw
// images of the same size, for web_bench.mjs: the page's canvas against the
// same view rendered to level 7.
//   web-ms-ssim WIDTH HEIGHT A.rgba B.rgb    (channels from each file's size: 3 or 4)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "codec/metrics/image_metrics.h"

namespace {
std::vector<unsigned char> read_all(const char *path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
}  // namespace

int main(int argc, char **argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s WIDTH HEIGHT A B\n", argv[0]);
    return 2;
  }
  const int w = std::atoi(argv[1]), h = std::atoi(argv[2]);
  const auto a = read_all(argv[3]), b = read_all(argv[4]);
  const size_t pixels = static_cast<size_t>(w) * h;
  const int ca = pixels ? static_cast<int>(a.size() / pixels) : 0,
            cb = pixels ? static_cast<int>(b.size() / pixels) : 0;
  if (pixels == 0 || a.size() != pixels * ca || b.size() != pixels * cb || (ca != 3 && ca != 4) ||
      (cb != 3 && cb != 4)) {
    std::fprintf(stderr, "web-ms-ssim: the files are not %dx%d RGB or RGBA images\n", w, h);
    return 1;
  }
  try {
    const balance::metrics::ImageView va{a.data(), w, h, static_cast<std::ptrdiff_t>(w) * ca, ca};
    const balance::metrics::ImageView vb{b.data(), w, h, static_cast<std::ptrdiff_t>(w) * cb, cb};
    std::printf("%.6f\n", balance::metrics::ms_ssim(va, vb));
  } catch (const std::exception &e) {
    std::fprintf(stderr, "web-ms-ssim: %s\n", e.what());
    return 1;
  }
  return 0;
}
