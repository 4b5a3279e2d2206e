// SPDX-License-Identifier: LGPL-2.1-or-later
// The two links behind run_config (run.h); only run.cpp calls these.  Both get a
// RunResult that run_config has prepared (names, T, bandwidth) and fill in the
// frames, or available = false and the reason.
#pragma once

#include "tools/eval-bench/bench_types.h"
#include "tools/eval-bench/run.h"

namespace balance::eval {

// balanceshaper in this process (run_inprocess.cpp).
void run_inprocess(const Config &cfg, const Dataset &ds, const RunContext &ctx, RunResult &res);
// tc tbf between two network namespaces, server and client as children (run_netns.cpp).
void run_netns(const Config &cfg, const Dataset &ds, const RunContext &ctx, RunResult &res);

}  // namespace balance::eval
