// Byte-level checks of a DICOM file before GDCM parses it (no GDCM here).
//
// Debian's GDCM is built with assertions on: input it does not expect can
// abort the whole process from inside the library instead of failing a read,
// and it reads a truncated pixel element without an error (padding the
// missing bytes).  These checks turn the cases met in practice into
// messages: a file must start with the preamble and a well-formed file meta
// information group (PS3.10 7.1), and the native pixel data must be whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace balance::io_detail {

// What is wrong with the start of a DICOM file (`data`, `size` bytes: the
// whole file or its first bytes, `file_size` the file's length), or "" when
// GDCM may read it.  Checked: the "DICM" prefix at 128; group 0002 elements
// in explicit VR little endian, each inside the file, none of undefined
// length or a sequence; a Transfer Syntax UID (0002,0010) among them; data
// after the group.  `needed` is set to the number of leading bytes the check
// needs when `size` is too short for it (then "" is returned; call again).
std::string dicom_meta_problem(const uint8_t *data, size_t size, uint64_t file_size, size_t &needed);

// True when the file (`data`, `size` bytes) holds a whole native Pixel Data
// element (7FE0,0010) of `length` bytes: its header (explicit or implicit VR,
// the byte order given) is found and its value ends inside the file.  False
// when the header is found but the value is cut off.  A file where no such
// header is found counts as whole (GDCM found the element; we could not).
bool native_pixel_data_whole(const uint8_t *data, size_t size, uint32_t length, bool big_endian);

}  // namespace balance::io_detail
