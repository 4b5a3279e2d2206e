// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the NRRD reader (render/io/nrrd_reader.cpp).  The input
// is a whole .nrrd file.  Its header is parsed from memory
// (parse_nrrd_header); when it is good and the data are attached, the file is
// loaded as well (through a scratch file: the data readers take paths), which
// reaches the raw, gzip and text decoders, line and byte skip, and the volume
// statistics.  Headers naming a data file are parsed only: loading them would
// read whatever file the input names.  A VolumeError is the right answer for
// bad bytes; a loaded volume must match its header and pass check_volume.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_volume_file.h"
#include "render/io/io_internal.h"
#include "render/io/nrrd_header.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const fuzzvol::ScratchFile file(".nrrd");
  const std::string text(reinterpret_cast<const char *>(data),
                         std::min<size_t>(size, balance::io_detail::kMaxNrrdHeaderBytes));
  balance::io_detail::NrrdHeader h;
  try {
    h = balance::io_detail::parse_nrrd_header(text, size, file.path());
  } catch (const balance::VolumeError &) {
    return 0;
  }
  if (h.dimension != 3 || h.sizes.size() != 3 || !h.type) fuzzvol::finding("accepted header lacks a field");
  if (!h.data_file.empty()) return 0;
  file.write(data, size);
  try {
    const balance::Volume v = balance::io_detail::load_nrrd(file.path());
    if (v.nx != h.sizes[0] || v.ny != h.sizes[1] || v.nz != h.sizes[2]) fuzzvol::finding("volume size != header");
    fuzzvol::check_volume(v);
  } catch (const balance::VolumeError &) {
  }
  return 0;
}
