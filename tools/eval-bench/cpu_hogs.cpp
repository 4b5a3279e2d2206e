// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/eval-bench/cpu_hogs.h"

#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace balance::eval {

int client_load_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0 || CPU_COUNT(&set) < 2) return -1;
  for (int c = CPU_SETSIZE - 1; c >= 0; --c)
    if (CPU_ISSET(c, &set)) return c;
  return -1;
}

bool pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
}

CpuHogs::CpuHogs(int count, int cpu) {
  const pid_t parent = getpid();
  for (int i = 0; i < count; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(1);
      if (cpu >= 0) pin_to_cpu(cpu);
      for (volatile unsigned long n = 0;; n = n + 1) {
      }
    }
    if (pid < 0) break;  // fewer hogs: the fork's limit, not the bench's
    pids_.push_back(pid);
  }
}

CpuHogs::~CpuHogs() {
  for (pid_t p : pids_) kill(p, SIGKILL);
  for (pid_t p : pids_) waitpid(p, nullptr, 0);
}

}  // namespace balance::eval
