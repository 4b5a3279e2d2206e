// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench peer: volraysrc's renderer against VTK's volume mappers on the
// same volume, frame size, step, transfer function, window, shading and camera
// (vtk_peer.py beside this file renders the VTK side).  peer_bench.cpp says how.
#pragma once

#include <string>

#include "render/io/transfer_function.h"

namespace balance {

// The comparison's transfer functions by name: "sparse", "dense" (peer_bench.cpp
// says what they are), else a control-point file or a preset.
TransferFunction peer_tf(const std::string &name);
// A volume file's name without its directory and extensions.
std::string stem_of(const std::string &item);

// argv[0] is the mode's name ("peer"); the options follow.  Returns the exit
// status: 0, 2 for bad usage, 1 on failure, 77 when VTK (python3-vtk9) or a
// display (xvfb-run) is missing.
int run_peer_bench(int argc, char **argv);

// The mode's usage text.
const char *peer_bench_usage();

}  // namespace balance
