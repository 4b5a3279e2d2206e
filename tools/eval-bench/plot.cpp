// Rasterizes the series of plot.h into an RGB image (Bresenham lines, 5x5 markers).
#include "tools/eval-bench/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "tools/common/png_write.h"

namespace balance::eval {
namespace {

struct Canvas {
  int w, h;
  std::vector<uint8_t> px;
  void set(int x, int y, unsigned rgb) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    uint8_t *p = &px[(static_cast<size_t>(y) * w + x) * 3];
    p[0] = rgb >> 16 & 255, p[1] = rgb >> 8 & 255, p[2] = rgb & 255;
  }
  void line(int x0, int y0, int x1, int y1, unsigned rgb) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      set(x0, y0, rgb);
      set(x0, y0 + 1, rgb);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x0 += sx;
      if (e2 <= dx) err += dx, y0 += sy;
    }
  }
};

}  // namespace

std::string write_plot(const std::string &path, const std::vector<Series> &series, bool x_log,
                       int width, int height) {
  Canvas c{width, height, std::vector<uint8_t>(static_cast<size_t>(width) * height * 3, 255)};
  auto fx = [&](double x) { return x_log ? std::log2(x) : x; };
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const Series &s : series)
    for (auto [x, y] : s.xy)
      if (std::isfinite(fx(x)) && std::isfinite(y)) {
        xlo = std::min(xlo, fx(x)), xhi = std::max(xhi, fx(x));
        ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  if (xhi - xlo < 1e-12) xlo -= 0.5, xhi += 0.5;
  if (yhi - ylo < 1e-12) ylo -= 0.5, yhi += 0.5;
  const double ypad = 0.08 * (yhi - ylo);
  ylo -= ypad, yhi += ypad;
  const int l = 40, r = width - 15, t = 15, b = height - 30;
  auto px = [&](double x) { return l + static_cast<int>(std::lround((fx(x) - xlo) / (xhi - xlo) * (r - l))); };
  auto py = [&](double y) { return b - static_cast<int>(std::lround((y - ylo) / (yhi - ylo) * (b - t))); };
  // Frame and ten ticks per axis.
  c.line(l, b, r, b, 0x000000), c.line(l, t, l, b, 0x000000);
  for (int i = 0; i <= 10; ++i) {
    const int x = l + (r - l) * i / 10, y = b - (b - t) * i / 10;
    c.line(x, b, x, b + 4, 0x000000), c.line(l - 4, y, l, y, 0x000000);
    for (int k = t; k < b; k += 4) c.set(x, k, 0xdddddd);
    for (int k = l; k < r; k += 4) c.set(k, y, 0xdddddd);
  }
  std::string legend;
  for (const Series &s : series) {
    int lx = -1, ly = -1;
    for (auto [x, y] : s.xy) {
      if (!std::isfinite(fx(x)) || !std::isfinite(y)) continue;
      const int X = px(x), Y = py(y);
      if (lx >= 0) c.line(lx, ly, X, Y, s.rgb);
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) c.set(X + dx, Y + dy, s.rgb);
      lx = X, ly = Y;
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s=#%06x ", s.name.c_str(), s.rgb);
    legend += buf;
  }
  char range[160];
  std::snprintf(range, sizeof range, "x%s:[%g,%g] y:[%g,%g]", x_log ? "(log2)" : "",
                x_log ? std::exp2(xlo) : xlo, x_log ? std::exp2(xhi) : xhi, ylo + ypad, yhi - ypad);
  write_png(path, c.px.data(), width, height, 3);
  return legend + range;
}

}  // namespace balance::eval
