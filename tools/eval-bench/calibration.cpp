// SPDX-License-Identifier: LGPL-2.1-or-later
// See calibration.h.
#include "tools/eval-bench/calibration.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace balance::eval {

std::string calibration_key(const std::string &dataset, int width, int height) {
  return dataset + "@" + std::to_string(width) + "x" + std::to_string(height);
}

Calibration read_calibration(const std::string &path) {
  Calibration m;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string name;
    double v;
    if (!(in >> name >> v) || !std::isfinite(v) || v <= 0 || v >= 60)
      throw std::runtime_error("calibration file " + path + ": bad line '" + line + "'");
    m[name.find('@') == std::string::npos ? calibration_key(name, 256, 150) : name] = v;
  }
  return m;
}

bool write_calibration(const std::string &path, const Calibration &c) {
  std::ofstream f(path);
  f << "# eval-bench calibration: dataset@frame size, full level-7 render time in seconds\n";
  char v[32];
  for (const auto &kv : c) {
    std::snprintf(v, sizeof v, "%.6f", kv.second);
    f << kv.first << " " << v << "\n";
  }
  return static_cast<bool>(f);
}

}  // namespace balance::eval
