// Byte-level checks of DICOM files before GDCM (see dicom_preflight.h).
// Element layout, PS3.5 7.1.2: explicit VR little endian is tag (4 bytes),
// VR (2 characters), then a 2-byte length, or for OB, OD, OF, OL, OV, OW, SQ,
// SV, UC, UN, UR, UT, UV two reserved bytes and a 4-byte length; implicit VR
// is tag and a 4-byte length.  The file meta information (PS3.10 7.1) is
// always explicit VR little endian, group 0002, after 128 bytes and "DICM".
#include "render/io/dicom_preflight.h"

#include <algorithm>
#include <cstring>

namespace balance::io_detail {
namespace {

uint16_t le16(const uint8_t *p) { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t le32(const uint8_t *p) { return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24); }
uint32_t be32(const uint8_t *p) { return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]); }

bool long_length_vr(const uint8_t *vr) {
  static const char *const kLong[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"};
  for (const char *v : kLong)
    if (vr[0] == uint8_t(v[0]) && vr[1] == uint8_t(v[1])) return true;
  return false;
}

bool is_upper(uint8_t c) { return c >= 'A' && c <= 'Z'; }

}  // namespace

std::string dicom_meta_problem(const uint8_t *data, size_t size, uint64_t file_size, size_t &needed) {
  needed = 0;
  if (file_size < 132) return "shorter than the 132-byte DICOM preamble and prefix";
  if (size < 132) {
    needed = 132;
    return "";
  }
  if (std::memcmp(data + 128, "DICM", 4) != 0)
    return "no DICM prefix at byte 128 (files without the PS3.10 preamble are not read)";
  uint64_t pos = 132;
  bool transfer_syntax = false;
  int elements = 0;
  while (true) {
    if (pos + 8 > file_size) break;  // the group reaches the end: checked below
    if (pos + 12 > size && size < file_size) {
      needed = size_t(std::min<uint64_t>(pos + 12, file_size));
      return "";
    }
    const uint8_t *e = data + pos;
    if (le16(e) != 0x0002) break;
    const uint16_t element = le16(e + 2);
    if (!is_upper(e[4]) || !is_upper(e[5]))
      return "file meta information element (0002," + std::to_string(element) + ") has no valid VR";
    uint64_t header = 8, length = le16(e + 6);
    if (long_length_vr(e + 4)) {
      if (pos + 12 > size) return "file meta information element (0002," + std::to_string(element) + ") is cut off";
      header = 12;
      length = le32(e + 8);
      if (e[4] == 'S' && e[5] == 'Q') return "a sequence in the file meta information";
      if (length == 0xffffffffu) return "an element of undefined length in the file meta information";
    }
    if (pos + header + length > file_size)
      return "file meta information element (0002," + std::to_string(element) + ") runs past the end of the file";
    if (element == 0x0010 && length > 0) transfer_syntax = true;
    pos += header + length;
    ++elements;
  }
  if (elements == 0) return "no file meta information (group 0002) after the DICM prefix";
  if (!transfer_syntax) return "no Transfer Syntax UID (0002,0010) in the file meta information";
  if (pos + 8 > file_size) return "no data set after the file meta information (file truncated?)";
  return "";
}

bool native_pixel_data_whole(const uint8_t *data, size_t size, uint32_t length, bool big_endian) {
  static const uint8_t kLittle[4] = {0xe0, 0x7f, 0x10, 0x00}, kBig[4] = {0x7f, 0xe0, 0x00, 0x10};
  const uint8_t *tag = big_endian ? kBig : kLittle;
  // The last header whose length field says `length`: pixel data come at the
  // end of a data set, and the value may contain the tag's bytes by chance.
  if (size < 8) return true;
  for (size_t i = size - 8 + 1; i-- > 0;) {
    if (std::memcmp(data + i, tag, 4) != 0) continue;
    const uint8_t *p = data + i + 4;
    uint64_t header = 0;
    if (is_upper(p[0]) && is_upper(p[1]) && i + 12 <= size && p[2] == 0 && p[3] == 0 &&
        (big_endian ? be32(p + 4) : le32(p + 4)) == length)
      header = 12;  // explicit VR: OB or OW, reserved, 4-byte length
    else if ((big_endian ? be32(p) : le32(p)) == length)
      header = 8;  // implicit VR
    if (header) return uint64_t(i) + header + length <= size;
  }
  return true;
}

}  // namespace balance::io_detail
