// SPDX-License-Identifier: LGPL-2.1-or-later
// The kernel-shaped link of eval-bench: two network namespaces joined by a veth
// pair, the server -> client direction shaped by tc tbf at the configuration's
// bandwidth; server and client run as child processes of the bench, one in each
// namespace (fork, setns(CLONE_NEWNET), exec of the bench itself).
//
// Addresses: 192.0.2.1 (server) and 192.0.2.2 (client), /30, from TEST-NET-1
// (RFC 5737, documentation only), and only on the veth ends inside the two
// namespaces this class creates; nothing is added to the machine's own
// namespace.  The namespaces (and with them the veth pair and its qdisc) are
// deleted by the destructor, at exit, on SIGINT/SIGTERM/SIGHUP, and stale ones
// of a bench that died by SIGKILL are removed by the next start.
#pragma once

#include <sys/types.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace balance::eval {

class NetnsLink {
 public:
  static constexpr const char *kServerAddress = "192.0.2.1";
  static constexpr const char *kClientAddress = "192.0.2.2";
  static constexpr int kMtu = 576;           // of the veth pair (the IPv4 minimum)
  static constexpr int kRtpMtu = kMtu - 28;  // rtpgstpay's mtu: the packet less IP and UDP headers
  // The share of tbf's rate that full packets leave to the RTP payload: tbf
  // counts the Ethernet, IP, UDP and RTP headers (54 of every kMtu + 14 bytes).
  static constexpr double kPayloadShare = static_cast<double>(kRtpMtu - 12) / (kMtu + 14);

  // Root, `ip netns add`, a veth pair and a tbf qdisc all work: the link;
  // otherwise nullptr and `why_not` says what failed (everything made so far is
  // removed again).
  static std::unique_ptr<NetnsLink> create(std::string &why_not);
  ~NetnsLink();
  NetnsLink(const NetnsLink &) = delete;
  NetnsLink &operator=(const NetnsLink &) = delete;

  // tc qdisc replace ... root tbf at `bytes_per_s`; false with `err` on failure.
  bool shape(double bytes_per_s, std::string &err);
  const std::string &qdisc() const { return qdisc_; }  // the last tc command's arguments

  // Starts `argv` (argv[0] the program) inside the server's or the client's
  // namespace with pipes on its stdin and stdout; -1 on failure.  The child
  // gets SIGKILL when the bench dies; cpu >= 0 pins it to that CPU.
  pid_t spawn(bool server_side, const std::vector<std::string> &argv, int &stdin_fd, int &stdout_fd, int cpu = -1);

 private:
  NetnsLink() = default;
  std::string server_ns_, client_ns_, dev_;
  std::string qdisc_;
};

// A child: reads its stdout until it exits or `deadline` (steady-clock seconds)
// passes, then SIGKILLs it.  Returns the text read; `status` the wait status
// (-1 when it had to be killed).
// `on_line`, if set, gets every complete line as it arrives (the steps scenario
// answers the client's "step" lines while it runs).
std::string collect_child(pid_t pid, int stdout_fd, double deadline, int &status,
                          const std::function<void(const std::string &)> &on_line = {});

}  // namespace balance::eval
