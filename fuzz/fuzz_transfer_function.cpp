// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the transfer-function text format (render/io/
// transfer_function.h, tf_parse: lines "value r g b a", '#' comments).  A
// TransferFunctionError is the right answer for bad text; a table that parses
// must hold only finite components in [0, 1], as its points do, and come from
// a file with NUL bytes only in comments (no token with a NUL is a number).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_text_file.h"
#include "render/io/transfer_function.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string text(reinterpret_cast<const char *>(data), size);
  try {
    const balance::TransferFunction tf = balance::tf_parse(text, "fuzz.tf");
    if (fuzztext::nul_outside_comments(text)) {
      std::fprintf(stderr, "fuzz_transfer_function: accepted a NUL outside a comment\n");
      std::abort();
    }
    for (const glm::vec4 &c : tf.table)
      for (int i = 0; i < 4; ++i)
        if (!(c[i] >= 0.0f && c[i] <= 1.0f)) {
          std::fprintf(stderr, "fuzz_transfer_function: table entry outside [0, 1]\n");
          std::abort();
        }
  } catch (const balance::TransferFunctionError &) {
  }
  return 0;
}
