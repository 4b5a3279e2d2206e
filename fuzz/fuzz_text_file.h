// SPDX-License-Identifier: LGPL-2.1-or-later
// Shared by the fuzz targets of the line formats with '#' comments (transfer
// functions, camera paths): what every accepted file must satisfy.
#pragma once

#include <string>

namespace fuzztext {

// Whether `text` has a NUL byte outside a '#' comment.  Every field of these
// formats is a number, and no token with a NUL inside is one, so a file that
// parses has NULs only in comments.
inline bool nul_outside_comments(const std::string &text) {
  bool comment = false;
  for (char c : text) {
    if (c == '\n')
      comment = false;
    else if (c == '#')
      comment = true;
    else if (c == '\0' && !comment)
      return true;
  }
  return false;
}

}  // namespace fuzztext
