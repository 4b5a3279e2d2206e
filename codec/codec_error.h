// SPDX-License-Identifier: LGPL-2.1-or-later
// Errors of the codec library.  The decoder throws these for any input it cannot
// decode; the elements turn them into GStreamer errors.
#pragma once

#include <stdexcept>
#include <string>

namespace balance {

// The bitstream is malformed: truncated, corrupted, wrong magic or version.
class BitstreamError : public std::runtime_error {
 public:
  explicit BitstreamError(const std::string &what) : std::runtime_error(what) {}
};

// A delta frame whose reference (the previous frame) the decoder does not have.
class MissingReference : public std::runtime_error {
 public:
  explicit MissingReference(const std::string &what) : std::runtime_error(what) {}
};

}  // namespace balance
