// SPDX-License-Identifier: LGPL-2.1-or-later
// DICOM series reader (through GDCM when the build found it).  dicom_reader.cpp
// and docs/user/volumes.md state what is read, the slice order and the errors.
#pragma once

#include <string>

#include "render/io/volume.h"

namespace balance::io_detail {

// True when this build reads DICOM (GDCM was found at configure time).
bool dicom_supported();

// True when `path` is a regular file with the DICOM preamble: "DICM" at byte
// 128 (PS3.10 7.1).  Used to recognise DICOM files without a .dcm name.
bool has_dicom_preamble(const std::string &path);

// Loads one series as a finalized volume.  `location` is a directory that
// holds the series (several series there are an error naming them), or one
// file of it (its series is loaded from the file's directory).  Throws
// VolumeError; without GDCM, always, saying so.
Volume load_dicom(const std::string &location);

}  // namespace balance::io_detail
