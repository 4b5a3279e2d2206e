// SPDX-License-Identifier: LGPL-2.1-or-later
// The checks nifti_reader.cpp makes on a NIfTI-1 header before nifticlib reads
// the file, taking the header's bytes from memory so that they can be fuzzed
// (fuzz/fuzz_nifti.cpp) and tested without files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace balance::io_detail {

constexpr size_t kNifti1HeaderBytes = 348;

// Rejects, with a VolumeError naming `path` and the reason, what nifticlib would
// reject or misread: fewer than 348 bytes, a NIfTI-2 or non-NIfTI header size
// field, dim[0] outside 1..7, a size below 1 in dim[1..3], a datatype other than
// the eight scalar types, and (unless the file is the .hdr of a pair, which may
// be ANALYZE 7.5) a magic other than "n+1".
// `size` is the number of bytes at `hdr`.
void check_nifti1_header(const uint8_t *hdr, size_t size, const std::string &path, bool is_pair_header);

}  // namespace balance::io_detail
