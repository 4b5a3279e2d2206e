// SPDX-License-Identifier: LGPL-2.1-or-later
// The bench's scales and what follows from a dataset's calibration: the latency
// target T and the three link bandwidths.
//
//   paper    1024x600, T = 150 ms, 2 / 16 / 64 MB/s (a GPU's render times)
//   cpu      256x150, the paper's two ratios (below), 20 poses x 3 datasets
//   cpu1024  1024x600 (the paper's frame) with the cpu ratios, 4 poses x 3
//            datasets, one of them a real MRI head (tests/data/cache/brainsmall.nhdr),
//            the baselines' split swept at 0.3 / 0.5 / 0.7 / 0.9 T, link shaper by default
//   quick    128x72, 3 poses x 1 dataset: the CI smoke test
//
// The ratios the derived scales keep: T / full level-7 render time = 150 / 128
// (the control simulation's calibration, docs/design/control.md), and the bytes per
// pixel per frame of the paper's bandwidths, B x 0.15 s / (1024 x 600).
#pragma once

#include <string>
#include <vector>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// False if there is no scale of that name.
bool scale_named(const std::string &name, Scale &sc);
std::string scale_names();  // "quick|cpu|cpu1024|paper", for the usage text

// The paper's link bandwidths (B/s) and their bytes per pixel per frame.
const std::vector<double> &paper_bandwidths();
std::vector<double> bytes_per_pixel_per_frame();

// Sets ds.latency_s and ds.bandwidths from ds.full_render_s (the paper scale:
// its fixed T and bandwidths).
void derive_targets(Dataset &ds, const Scale &sc);

// ds.name and ds.source for `name`: a built-in dataset, or a volume file (a name
// with a '.' or '/'), looked up as given and, if relative and not there, in the
// source tree (where tests/data/fetch.sh puts the real volumes).  False with
// `err` if the file is in neither place.
bool resolve_dataset(const std::string &name, const Scale &sc, Dataset &ds, std::string &err);

}  // namespace balance::eval
