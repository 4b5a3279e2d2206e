// SPDX-License-Identifier: LGPL-2.1-or-later
// A process's resident set size from /proc/PID/status (Linux), for the
// memory figures of volray-server, its test and rtsp-bench.  stdio, not
// iostreams: gstcheck.h's fail() macros break <fstream> included after them.
#pragma once

#include <cstdio>
#include <string>

namespace balance {

// VmRSS of `pid` ("self": this process) in KiB; -1 where it cannot be read.
inline long proc_rss_kib(const std::string &pid = "self") {
  std::FILE *f = std::fopen(("/proc/" + pid + "/status").c_str(), "r");
  if (!f) return -1;
  char line[256];
  long kib = -1;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "VmRSS: %ld kB", &kib) == 1) break;
  std::fclose(f);
  return kib;
}

}  // namespace balance
