// SPDX-License-Identifier: LGPL-2.1-or-later
// See netns_link.h.  The ip/tc commands (iproute2) are run as child processes;
// the cleanup that may run in a signal handler uses only fork/execvp/waitpid/kill
// on names kept in fixed buffers.
#include "tools/eval-bench/netns_link.h"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "tools/eval-bench/cpu_hogs.h"

namespace balance::eval {
namespace {

constexpr int kMaxNs = 2, kMaxChildren = 8;
char g_ns[kMaxNs][32];  // namespaces to delete at exit / on a signal ("" = none)
volatile pid_t g_children[kMaxChildren];

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Async-signal-safe: `ip netns del NAME`, waited for.
void delete_ns(const char *name) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, 2);
    execlp("ip", "ip", "netns", "del", name, static_cast<char *>(nullptr));
    _exit(127);
  }
  if (pid > 0) {
    int st;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
  }
}

void cleanup_all() {
  for (volatile pid_t &c : g_children)
    if (c > 0) kill(c, SIGKILL), c = 0;
  for (char *ns : g_ns)
    if (ns[0]) delete_ns(ns), ns[0] = 0;
}

void on_signal(int sig) {
  cleanup_all();
  signal(sig, SIG_DFL);
  raise(sig);
}

void install_cleanup() {
  static bool done = false;
  if (done) return;
  done = true;
  std::atexit(cleanup_all);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) signal(sig, on_signal);
}

// Runs a command (PATH lookup); false with its stderr in `err` unless it exits 0.
bool run(const std::vector<std::string> &argv, std::string &err) {
  int errp[2];
  if (pipe2(errp, O_CLOEXEC) != 0) return err = "pipe: " + std::string(strerror(errno)), false;
  std::vector<char *> args;
  for (const std::string &a : argv) args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(errp[1], 2);
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) dup2(null, 0), dup2(null, 1);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(errp[1]);
  std::string text;
  char buf[512];
  for (ssize_t n; (n = read(errp[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  close(errp[0]);
  int st = 0;
  if (pid < 0) return err = "fork: " + std::string(strerror(errno)), false;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) return true;
  std::string cmd;
  for (const std::string &a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  err = "`" + cmd + "` failed" + (WIFEXITED(st) && WEXITSTATUS(st) == 127 ? " (not found)" : "") +
        (text.empty() ? "" : ": " + text);
  return false;
}

// A process that is gone or a zombie (killed, not yet reaped).
bool dead(int pid) {
  if (kill(pid, 0) != 0) return errno == ESRCH;
  char path[64], state = 0;
  std::snprintf(path, sizeof path, "/proc/%d/stat", pid);
  FILE *f = std::fopen(path, "r");
  if (!f) return false;
  const bool ok = std::fscanf(f, "%*d (%*[^)]) %c", &state) == 1;
  std::fclose(f);
  return ok && state == 'Z';
}

// Namespaces of earlier benches that died without cleaning up (SIGKILL).
void remove_stale() {
  DIR *d = opendir("/run/netns");
  if (!d) return;
  std::vector<std::string> stale;
  while (dirent *e = readdir(d)) {
    int pid = 0;
    char side = 0;
    if (std::sscanf(e->d_name, "evb-%c-%d", &side, &pid) == 2 && pid > 0 && pid != getpid() && dead(pid))
      stale.push_back(e->d_name);
  }
  closedir(d);
  for (const std::string &n : stale) delete_ns(n.c_str());
}

}  // namespace

std::unique_ptr<NetnsLink> NetnsLink::create(std::string &why_not) {
  if (geteuid() != 0) return why_not = "not running as root", nullptr;
  install_cleanup();
  remove_stale();
  std::unique_ptr<NetnsLink> l(new NetnsLink);
  const std::string pid = std::to_string(getpid());
  l->server_ns_ = "evb-s-" + pid, l->client_ns_ = "evb-c-" + pid, l->dev_ = "evb0";
  const std::string &S = l->server_ns_, &C = l->client_ns_;
  std::string err;
  if (!run({"ip", "netns", "add", S}, err)) return why_not = err, nullptr;
  std::snprintf(g_ns[0], sizeof g_ns[0], "%s", S.c_str());
  if (!run({"ip", "netns", "add", C}, err)) return why_not = err, nullptr;
  std::snprintf(g_ns[1], sizeof g_ns[1], "%s", C.c_str());
  const std::vector<std::vector<std::string>> setup = {
      {"ip", "-n", S, "link", "add", "evb0", "type", "veth", "peer", "name", "evb1", "netns", C},
      {"ip", "-n", S, "addr", "add", std::string(kServerAddress) + "/30", "dev", "evb0"},
      {"ip", "-n", C, "addr", "add", std::string(kClientAddress) + "/30", "dev", "evb1"},
      {"ip", "-n", S, "link", "set", "lo", "up"},
      {"ip", "-n", C, "link", "set", "lo", "up"},
      // Small packets: tbf passes up to `burst` bytes (at least one packet) at
      // once, so a small MTU keeps each frame's time on the link near bytes / rate.
      {"ip", "-n", S, "link", "set", "evb0", "mtu", std::to_string(kMtu), "up"},
      {"ip", "-n", C, "link", "set", "evb1", "mtu", std::to_string(kMtu), "up"}};
  for (const auto &cmd : setup)
    if (!run(cmd, err)) return why_not = err, nullptr;  // the destructor deletes both namespaces
  if (!l->shape(1e6, err)) return why_not = err, nullptr;
  return l;
}

NetnsLink::~NetnsLink() {
  for (char *ns : g_ns)
    if (ns[0] && (server_ns_ == ns || client_ns_ == ns)) delete_ns(ns), ns[0] = 0;
}

bool NetnsLink::shape(double bytes_per_s, std::string &err) {
  if (!(bytes_per_s >= 1000) || !std::isfinite(bytes_per_s))
    return err = "link rate " + std::to_string(bytes_per_s) + " B/s out of range", false;
  // A frame finds the rate bucket full (burst: two packets, or 0.2 ms at the rate
  // where that is more: the watchdog's timer resolution) and then gets the rate:
  // it takes (bytes - burst) / rate, close to balanceshaper's bytes / rate.  No
  // peakrate: a peak bucket of one packet paces every packet by the qdisc
  // watchdog, and on this 2-core VM each wake-up comes late by some 20 us, so
  // at high rates bursts got well below the configured rate (kernel receive
  // timestamps, tools/eval-bench/tbf-burst-probe.sh, 23-packet bursts: 0.91 of
  // the payload rate at 2.41 MB/s, 0.72 at 9.64, 0.63 at 15, 0.54 at 22); the
  // rate bucket alone releases whatever tokens a late wake-up finds, 1.04 /
  // 1.09 / 1.16 at 2.41 / 9.64 / 22 MB/s (above 1 by the burst).  The TWCC
  // estimate read the link right (0.74 at 9.64 MB/s, docs/results/evaluation.md).
  // tbf counts the Ethernet, IP, UDP and RTP headers (~10 % at this MTU);
  // balanceshaper counts payload bytes only.
  // latency 2 s: the queue may hold more than the sender's socket buffer
  // (~200 kB), so the sender blocks before tbf would drop anything.
  const long long bits = std::llround(bytes_per_s * 8);
  const long long burst = std::max(2LL * (kMtu + 14), std::llround(bytes_per_s * 0.0002));
  const std::vector<std::string> cmd = {"tc",
                                        "-n",
                                        server_ns_,
                                        "qdisc",
                                        "replace",
                                        "dev",
                                        dev_,
                                        "root",
                                        "tbf",
                                        "rate",
                                        std::to_string(bits) + "bit",
                                        "burst",
                                        std::to_string(burst),
                                        "mtu",
                                        std::to_string(kMtu + 14),
                                        "latency",
                                        "2s"};
  if (!run(cmd, err)) return false;
  qdisc_.clear();
  for (size_t i = 3; i < cmd.size(); ++i) qdisc_ += (qdisc_.empty() ? "" : " ") + cmd[i];
  return true;
}

pid_t NetnsLink::spawn(bool server_side, const std::vector<std::string> &argv, int &stdin_fd, int &stdout_fd, int cpu) {
  const std::string path = "/run/netns/" + (server_side ? server_ns_ : client_ns_);
  const int nsfd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (nsfd < 0) return -1;
  int in[2], out[2];
  if (pipe2(in, O_CLOEXEC) != 0) return close(nsfd), -1;
  if (pipe2(out, O_CLOEXEC) != 0) return close(nsfd), close(in[0]), close(in[1]), -1;
  std::vector<char *> args;
  for (const std::string &a : argv) args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(1);
    if (setns(nsfd, CLONE_NEWNET) != 0) _exit(126);
    if (cpu >= 0 && !pin_to_cpu(cpu)) _exit(125);
    dup2(in[0], 0);
    dup2(out[1], 1);
    execv(args[0], args.data());
    _exit(127);
  }
  close(nsfd), close(in[0]), close(out[1]);
  if (pid < 0) return close(in[1]), close(out[0]), -1;
  for (volatile pid_t &c : g_children)
    if (c == 0) {
      c = pid;
      break;
    }
  stdin_fd = in[1], stdout_fd = out[0];
  return pid;
}

std::string collect_child(pid_t pid, int stdout_fd, double deadline, int &status,
                          const std::function<void(const std::string &)> &on_line) {
  std::string text;
  char buf[4096];
  bool open_fd = stdout_fd >= 0;
  size_t seen = 0;  // text before this has been passed to on_line
  status = -1;
  while (now_s() < deadline) {
    if (open_fd) {
      pollfd p{stdout_fd, POLLIN, 0};
      const int timeout_ms = std::max(1, static_cast<int>((deadline - now_s()) * 1000));
      const int r = poll(&p, 1, std::min(timeout_ms, 100));
      if (r > 0) {
        const ssize_t n = read(stdout_fd, buf, sizeof buf);
        if (n > 0)
          text.append(buf, static_cast<size_t>(n));
        else if (n == 0 || errno != EINTR)
          open_fd = false;
        for (size_t nl; on_line && (nl = text.find('\n', seen)) != std::string::npos; seen = nl + 1)
          on_line(text.substr(seen, nl - seen));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    int st;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      status = st;
      break;
    }
  }
  if (status == -1) {
    kill(pid, SIGKILL);
    int st;
    waitpid(pid, &st, 0);
  }
  // What the child wrote before it exited.
  if (open_fd)
    for (ssize_t n; (n = read(stdout_fd, buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  if (stdout_fd >= 0) close(stdout_fd);
  for (volatile pid_t &c : g_children)
    if (c == pid) c = 0;
  return text;
}

}  // namespace balance::eval
