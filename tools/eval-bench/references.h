// SPDX-License-Identifier: LGPL-2.1-or-later
// The offline level-7 references of a dataset's poses (volraysrc frame-time=0),
// which every shown frame is scored against; their median render time is the
// dataset's measured full-render time (the calibration of the derived scales).
#pragma once

#include <string>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// Fills ds.refs (one per pose) and ds.measured_full_s; false with `err`.
bool render_references(Dataset &ds, const Scale &sc, std::string &err);

}  // namespace balance::eval
