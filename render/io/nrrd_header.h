// SPDX-License-Identifier: LGPL-2.1-or-later
// The NRRD header parser of nrrd_reader.cpp, taking the header's bytes from
// memory so that it can be fuzzed (fuzz/fuzz_nrrd.cpp) and tested without files.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "render/io/volume.h"

namespace balance::io_detail {

// The reader looks for the blank line that ends the header in this many bytes.
constexpr uint64_t kMaxNrrdHeaderBytes = 1 << 20;

struct NrrdHeader {
  std::string path;
  std::optional<VoxelType> type;
  int dimension = 0;
  std::vector<int64_t> sizes;
  std::vector<double> spacings;    // per axis; NaN where unknown
  std::vector<double> directions;  // lengths of the space direction vectors
  std::string endian;              // "", "little", "big"
  std::string encoding;            // "raw", "gzip", "text"
  std::string data_file;
  int64_t byte_skip = 0;
  uint64_t line_skip = 0;
  bool has_data_after_header = false;
  uint64_t header_end = 0;  // offset of the first byte after the blank line
};

// Parses and checks the header at the start of a file of `size` bytes; `text`
// is the file's first min(size, kMaxNrrdHeaderBytes) bytes and `path` names it
// in messages (and is the base of a relative data file).  Throws VolumeError.
NrrdHeader parse_nrrd_header(const std::string &text, uint64_t size, const std::string &path);

}  // namespace balance::io_detail
