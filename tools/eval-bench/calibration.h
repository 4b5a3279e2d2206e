// The calibration file (--calibration): the full level-7 render time per
// dataset, from which T and the bandwidths of the cpu scale follow.
// Runs that share one file share T and the bandwidths, however loaded the
// machine is when each of them runs.
//
// One line per entry, "NAME SECONDS"; '#' starts a comment.
#pragma once

#include <map>
#include <string>

namespace balance::eval {

using Calibration = std::map<std::string, double>;  // dataset -> full render seconds

// The entries of `path` (none if it does not exist); throws std::runtime_error
// on a line it cannot read.
Calibration read_calibration(const std::string &path);

// Writes every entry of `c` to `path`; false if the file cannot be written.
bool write_calibration(const std::string &path, const Calibration &c);

}  // namespace balance::eval
