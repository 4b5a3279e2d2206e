// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench frame: where volraysrc's frame-time=0 render spends its time
// (frame_bench.cpp says how).
#pragma once

namespace balance {

// argv[0] is the mode's name ("frame"); the options follow.  Returns the exit
// status: 0, 2 for bad usage, 1 on failure.
int run_frame_bench(int argc, char **argv);

}  // namespace balance
