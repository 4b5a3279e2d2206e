// SPDX-License-Identifier: LGPL-2.1-or-later
// Running one configuration on one dataset: the live pipeline over the link
// (balanceshaper in this process, or the kernel's tc tbf between two network
// namespaces), the user's requests, and a FrameRecord per shown frame, scored
// against the dataset's references.
#pragma once

#include <string>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

class NetnsLink;

struct RunContext {
  const Scale *scale = nullptr;
  bool controller = false;     // balanceenc has the controller's properties
  NetnsLink *netns = nullptr;  // the kernel link; nullptr: balanceshaper in this process
  bool feedback = false;       // netns: an RTP session with RTCP / TWCC back to balanceenc (--feedback)
  int client_load = 0;         // netns: spinning processes beside the client on its CPU (--client-load)
  std::string self;            // this executable, which the netns children exec
};

// balanceenc has every property the balance configurations set (checked with
// g_object_class_find_property); otherwise they are reported unavailable.
bool has_controller();

// One run; a configuration that cannot run comes back with available = false
// and the reason.
RunResult run_config(const Config &cfg, const Dataset &ds, const RunContext &ctx);

}  // namespace balance::eval
