// SPDX-License-Identifier: LGPL-2.1-or-later
// Small helpers shared by the command-line tools.
#pragma once

#include <cctype>
#include <sstream>
#include <string>
#include <vector>

namespace balance {

// -h or --help among the arguments (before a "--"): for the tools that read
// their command line by hand, which then print their usage on stdout and exit
// 0, as the GOption tools do.
inline bool help_asked(int argc, char **argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") return false;
    if (a == "-h" || a == "--help") return true;
  }
  return false;
}

// `s` without the blanks (isspace) at either end.
inline std::string trim(const std::string &s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// "a,b,,c" -> {"a", "b", "c"} (empty items dropped).
inline std::vector<std::string> split_list(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace balance
