// SPDX-License-Identifier: LGPL-2.1-or-later
// The quantization floor as the model predicts it, against the measured one,
// per frame size and source (a volume with all its transfer functions), on
// the poses held out of the fit: control/training_set.h (add_floor_sums)
// states the ratio; this file prints it and writes it for the plot.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "control/error_model.h"
#include "control/training_set.h"

namespace balance {

// The levels a block is measured at whose floor prediction matters: the
// controller's last iterations take blocks from 5 and 6 to 7.
constexpr int kFloorFirstLevel = 4;

class FloorReport {
 public:
  // The samples of held-out frames of (size, source), with the model of
  // that frame size (ErrorModel::for_frame).
  void add(const std::string &size, const std::string &source, const ErrorModel &sized,
           const std::vector<BlockSample> &samples);
  // A markdown table on stdout: per size, source and level, the ratio at
  // alpha 0.02, 0.145, 0.271, 0.521, 1.023 and 10.
  void print() const;
  // JSON for tools/plots/plot_results.py series: the ratio against alpha,
  // one panel per size, one series per source and level 5..7, with
  // the +-30 % band.
  void write_series_json(const std::string &path, const std::string &title) const;

 private:
  std::map<std::pair<std::string, std::string>, FloorCalibration> cells_;
};

}  // namespace balance
