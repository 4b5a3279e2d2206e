// SPDX-License-Identifier: LGPL-2.1-or-later
// Built-in procedural volumes: zero-configuration scenes and test references.
// All are deterministic (fixed seeds, integer hashing), sampled vertex-centred
// (sample i of n at -1 + 2 i / (n - 1) on an axis spanning [-1, 1]) with unit
// spacing, and have values in [0, 1]; the window is the full value range.
// docs/user/volumes.md gives the formulas.
#pragma once

#include <string>
#include <vector>

#include "render/io/volume.h"

namespace balance {

constexpr int kMinDatasetSize = 2;
constexpr int kMaxDatasetSize = 1024;

// Names accepted by make_dataset, in a stable order.
std::vector<std::string> dataset_names();

// Builds dataset `name` at resolution `size` (size^3 voxels; rayleigh-taylor is
// size x size x 2*size).  Throws VolumeError for an unknown name or a size
// outside [kMinDatasetSize, kMaxDatasetSize].
Volume make_dataset(const std::string &name, int size);

// The transfer-function preset that shows a dataset well ("ct-soft" for any
// name that is not a built-in dataset, e.g. a file).
std::string dataset_default_tf(const std::string &name);

}  // namespace balance
