// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench scale: what the renderer costs as the volume grows (load,
// upload, memory held, full render per frame and per sample) and where one
// texture stops holding the volume.  scale_bench.cpp says how.
#pragma once

namespace balance {

// argv[0] is the mode's name ("scale"); the options follow.  Returns the exit
// status: 0, 2 for bad usage, 1 on failure.
int run_scale_bench(int argc, char **argv);

}  // namespace balance
