// Minimal line plots as PNG (no text: axes, ticks, one colour per series; the
// legend and the axis ranges go to the bench's text output and docs/results.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace balance::eval {

struct Series {
  std::string name;
  unsigned rgb;                                // 0xRRGGBB
  std::vector<std::pair<double, double>> xy;   // non-finite points are skipped
};

// Writes `path`; x_log plots x on a log2 axis.  Returns a one-line legend
// ("name=colour ... x:[lo,hi] y:[lo,hi]") for the text output.
std::string write_plot(const std::string &path, const std::vector<Series> &series, bool x_log,
                       int width = 480, int height = 320);

}  // namespace balance::eval
