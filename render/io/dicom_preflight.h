// SPDX-License-Identifier: LGPL-2.1-or-later
// Byte-level checks of a DICOM file before GDCM parses it (no GDCM here).
//
// Debian's GDCM is built with assertions on: input it does not expect can
// abort the whole process from inside the library instead of failing a read,
// and it reads a truncated pixel element without an error (padding the
// missing bytes), and it allocates whatever a length field claims before
// reading it.  This check turns such files into messages before GDCM sees
// them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace balance::io_detail {

// What is wrong with a DICOM file (`data`, `size` bytes: the whole file), or
// "" when GDCM may read it.  Checked: the "DICM" prefix at 128; the group
// 0002 elements in explicit VR little endian, none of undefined length or a
// sequence, with a Transfer Syntax UID (0002,0010) and a data set after
// them; then every element of the data set in that transfer syntax (GDCM
// allocates what a length field claims before it reads): each inside the
// file, or inside its sequence or item, undefined lengths closed by their
// delimiters, sequences nested at most 16 deep, tags ascending at each level
// (the reader's checks use GDCM's scan, which stops at the first tag past
// the ones it wants).  The deflated transfer
// syntax, which the walk cannot see into, is refused.
std::string dicom_file_problem(const uint8_t *data, size_t size);

}  // namespace balance::io_detail
