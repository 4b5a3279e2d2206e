// The rows of Table 5 that eval-bench runs (docs/results.md, "Configurations"):
//   (a) sampling criteria, (b) fixed quality against adaptive at three
//   bandwidths, (c) interrupt rules, the baselines x264 / JPEG with volraysrc's
//   own budget at T/2, and adaptive at 0.5 T and 2 T.
#pragma once

#include <string>
#include <vector>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// The bandwidth names, index = Config::bw.
extern const char *const kBandwidthNames[3];

// Every configuration.
std::vector<Config> configurations();

// --only A,B: true if `only` is empty or `name` contains A or B.
bool selected(const std::string &name, const std::string &only);

}  // namespace balance::eval
