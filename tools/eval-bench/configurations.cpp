// SPDX-License-Identifier: LGPL-2.1-or-later
// See configurations.h.
#include "tools/eval-bench/configurations.h"

#include <cstdio>
#include <sstream>
#include <utility>

namespace balance::eval {

const char *const kBandwidthNames[3] = {"low", "mid", "high"};

std::vector<double> default_frame_time_fractions() { return {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}; }

std::vector<Config> configurations(const std::vector<double> &fractions, bool ablations) {
  std::vector<Config> c;
  // (a) sampling criteria, adaptive alpha, standard interrupt, middle bandwidth.
  for (const char *s : {"predicted-error", "level-error", "error-gradient", "level-only"}) {
    if (!ablations) break;
    Config k;
    k.name = std::string("a:") + s, k.group = "a", k.method = "balance", k.sampling = s;
    c.push_back(k);
  }
  // (b) fixed quality 10, 20, 90 against adaptive, three bandwidths.
  for (int b = 0; b < 3; ++b)
    for (int q : {0, 10, 20, 90}) {
      Config k;
      k.name = std::string("b:") + (q ? "q" + std::to_string(q) : "adaptive") + "@" + kBandwidthNames[b];
      k.group = "b", k.method = "balance", k.quality = q, k.bw = b;
      c.push_back(k);
    }
  // (c) interrupt variants at the middle bandwidth.
  for (const char *i : {"standard", "bias-0.5", "bias-2", "half-time"}) {
    if (!ablations) break;
    Config k;
    k.name = std::string("c:") + i, k.group = "c", k.method = "balance", k.interrupt = i;
    c.push_back(k);
  }
  // (d) ablations of the method's extensions, three bandwidths each: what each
  // buys.  full-iterations: balanceenc shorter-iterations=false (every
  // iteration planned for delta-t, as in the paper); model-floor:
  // measured-floor=false (the model's level-7 fits in place of the measured
  // quantization floor, control/frame_error.h).
  const std::pair<const char *, bool Config::*> extensions[] = {{"full-iterations", &Config::shorter_iterations},
                                                                {"model-floor", &Config::measured_floor}};
  for (const auto &[name, on] : extensions)
    for (int b = 0; b < 3; ++b) {
      if (!ablations) break;
      Config k;
      k.name = std::string("d:") + name + "@" + kBandwidthNames[b];
      k.group = "d", k.method = "balance", k.bw = b;
      k.*on = false;
      c.push_back(k);
    }
  // Baselines over the same link, volraysrc rendering for T/2.
  for (int b = 0; b < 3; ++b) {
    Config x;
    x.name = std::string("x264@") + kBandwidthNames[b], x.group = "baseline", x.method = "x264", x.bw = b;
    x.needs_controller = false;
    c.push_back(x);
    Config j = x;
    j.name = std::string("jpeg-q50@") + kBandwidthNames[b], j.method = "jpeg", j.quality = 50;
    c.push_back(j);
  }
  // The same baselines at their best split of T between rendering and transfer.
  for (int b = 0; b < 3; ++b)
    for (const char *m : {"x264", "jpeg"}) {
      const std::string row = std::string(m) + "-best@" + kBandwidthNames[b];
      for (double f : fractions) {
        Config k;
        char ft[16];
        std::snprintf(ft, sizeof ft, "/ft%.2f", f);
        k.name = row + ft, k.sweep = row, k.group = "baseline-best", k.method = m, k.bw = b;
        k.quality = k.method == "jpeg" ? 50 : 0;
        k.needs_controller = false, k.frame_time_fraction = f;
        c.push_back(k);
      }
    }
  // Quality against the latency budget (adaptive, middle bandwidth).
  for (double f : {0.5, 2.0}) {
    if (!ablations) break;
    Config k;
    char n[32];
    std::snprintf(n, sizeof n, "budget:x%.1f", f);
    k.name = n, k.group = "budget", k.method = "balance", k.latency_factor = f;
    c.push_back(k);
  }
  return c;
}

std::vector<Config> with_start_guesses(const std::vector<Config> &configs, const std::vector<double> &factors) {
  std::vector<Config> out;
  for (const Config &c : configs) {
    if (c.method != "balance") {
      out.push_back(c);
      continue;
    }
    for (double f : factors) {
      Config k = c;
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "/start%gx", f);
      k.name += suffix, k.start_factor = f;
      out.push_back(k);
    }
  }
  return out;
}

bool selected(const std::string &name, const std::string &only) {
  if (only.empty()) return true;
  std::istringstream in(only);
  for (std::string part; std::getline(in, part, ',');)
    if (!part.empty() && name.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace balance::eval
