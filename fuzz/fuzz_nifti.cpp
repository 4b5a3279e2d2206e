// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the NIfTI-1 reader (render/io/nifti_reader.cpp).  The
// input is a whole single-file .nii, or a .nii.gz when it starts with the gzip
// magic.  A plain file's header is checked from memory first
// (check_nifti1_header); when it passes, or for a gzip file, the file is loaded
// through a scratch file (nifticlib reads paths), which reaches nifticlib's
// header and extension reading, the type and length checks, the scaling and the
// volume statistics.  A VolumeError is the right answer for bad bytes; a loaded
// volume must pass check_volume.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_volume_file.h"
#include "render/io/io_internal.h"
#include "render/io/nifti_header.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const fuzzvol::ScratchFile plain(".nii"), gzipped(".nii.gz");
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  if (!gz) {
    try {
      balance::io_detail::check_nifti1_header(data, size, plain.path(), false);
    } catch (const balance::VolumeError &) {
      return 0;
    }
  }
  const fuzzvol::ScratchFile &file = gz ? gzipped : plain;
  file.write(data, size);
  try {
    fuzzvol::check_volume(balance::io_detail::load_nifti(file.path()));
  } catch (const balance::VolumeError &) {
  }
  return 0;
}
