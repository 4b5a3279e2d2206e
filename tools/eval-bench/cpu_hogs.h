// SPDX-License-Identifier: LGPL-2.1-or-later
// --client-load: a client on a busy core, as a viewer's laptop with other work
// on it. N processes that spin at nice 0, each pinned to one CPU, for as long
// as the object lives; the netns client is pinned to the same CPU
// (NetnsLink::spawn's cpu). The server is left unpinned, so the scheduler
// moves its renderer off that CPU as it would on the viewer's own machine.
#pragma once

#include <sys/types.h>

#include <vector>

namespace balance::eval {

class CpuHogs {
 public:
  CpuHogs(int count, int cpu);  // count <= 0: none
  ~CpuHogs();                   // SIGKILLs and reaps them
  CpuHogs(const CpuHogs &) = delete;
  CpuHogs &operator=(const CpuHogs &) = delete;

 private:
  std::vector<pid_t> pids_;
};

// Pins the calling process to `cpu`; false where the kernel refuses.
bool pin_to_cpu(int cpu);

// The CPU the client and its hogs share: the last one this process may run on
// (-1 where there is only one, or the affinity cannot be read).
int client_load_cpu();

}  // namespace balance::eval
