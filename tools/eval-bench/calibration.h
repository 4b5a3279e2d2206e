// SPDX-License-Identifier: LGPL-2.1-or-later
// The calibration file (--calibration): the full level-7 render time per dataset
// and frame size, from which T and the bandwidths of the derived scales follow.
// Runs that share one file share T and the bandwidths, however loaded the
// machine is when each of them runs.
//
// One line per entry, "NAME@WIDTHxHEIGHT SECONDS"; '#' starts a comment.  A
// name without "@WxH" (files of earlier benches, which had only the cpu scale)
// is read as 256x150.
#pragma once

#include <map>
#include <string>

namespace balance::eval {

using Calibration = std::map<std::string, double>;  // key -> full render seconds

std::string calibration_key(const std::string &dataset, int width, int height);

// The entries of `path` (none if it does not exist); throws std::runtime_error
// on a line it cannot read.
Calibration read_calibration(const std::string &path);

// Writes every entry of `c` to `path`; false if the file cannot be written.
bool write_calibration(const std::string &path, const Calibration &c);

}  // namespace balance::eval
