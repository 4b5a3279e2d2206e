// SPDX-License-Identifier: LGPL-2.1-or-later
// Byte-level checks of DICOM files before GDCM (see dicom_preflight.h).
// Element layout, PS3.5 7.1.2: explicit VR little endian is tag (4 bytes),
// VR (2 characters), then a 2-byte length, or for OB, OD, OF, OL, OV, OW, SQ,
// SV, UC, UN, UR, UT, UV two reserved bytes and a 4-byte length; implicit VR
// is tag and a 4-byte length.  The file meta information (PS3.10 7.1) is
// always explicit VR little endian, group 0002, after 128 bytes and "DICM".
#include "render/io/dicom_preflight.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace balance::io_detail {
namespace {

uint16_t le16(const uint8_t *p) { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t le32(const uint8_t *p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}
uint32_t be32(const uint8_t *p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

bool long_length_vr(const uint8_t *vr) {
  static const char *const kLong[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"};
  for (const char *v : kLong)
    if (vr[0] == uint8_t(v[0]) && vr[1] == uint8_t(v[1])) return true;
  return false;
}

// The VRs of PS3.5 6.2 (GDCM reads others with a guessed length layout).
bool known_vr(const uint8_t *vr) {
  static const char *const kVrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT",
                                     "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                     "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const char *v : kVrs)
    if (vr[0] == uint8_t(v[0]) && vr[1] == uint8_t(v[1])) return true;
  return false;
}

}  // namespace

namespace {

// A walk over the elements of a data set in one transfer syntax.  Every
// length must lie inside its container; undefined lengths (sequences,
// encapsulated pixel data, UN) are followed through their items to their
// delimiters.  A value that starts with an item tag is walked as a sequence
// too: in implicit VR a sequence of defined length has no VR to say so.
class Walker {
 public:
  Walker(const uint8_t *data, size_t size, bool explicit_vr, bool big_endian)
      : d_(data), size_(size), explicit_(explicit_vr), big_(big_endian) {}

  // Elements from `pos` to `end`; with `item_end`, up to an item
  // delimitation (an undefined-length item), whose end `pos` is then past.
  std::string elements(uint64_t &pos, uint64_t end, bool item_end, int depth) {
    if (depth > kMaxDepth) return "sequences nested deeper than " + std::to_string(kMaxDepth);
    uint32_t last = 0;
    bool first = true;
    while (pos < end) {
      if (pos + 8 > end) return "an element header is cut off at byte " + std::to_string(pos);
      const uint16_t group = u16(pos), element = u16(pos + 2);
      if (group == 0xfffe) {
        if (item_end && element == 0xe00d) {
          pos += 8;
          return "";
        }
        return "an item tag outside a sequence at byte " + std::to_string(pos);
      }
      // Ascending order (PS3.5 7.1): GDCM's scanner stops at the first tag
      // past the last one it wants, so an element out of order would be seen
      // by the image reader and not by the checks made on the scan.
      const uint32_t tag = (uint32_t(group) << 16) | element;
      if (!first && tag <= last)
        return "element " + tag_name(group, element) + " after " + tag_name(uint16_t(last >> 16), uint16_t(last)) +
               ": not in ascending order";
      last = tag;
      first = false;
      uint64_t header = 8, length = u32(pos + 4);
      bool sequence = false;
      if (explicit_) {
        const uint8_t *vr = d_ + pos + 4;
        if (!known_vr(vr)) return "element " + tag_name(group, element) + " has no valid VR (wrong transfer syntax?)";
        if (long_length_vr(vr)) {
          if (pos + 12 > end) return "an element header is cut off at byte " + std::to_string(pos);
          header = 12;
          length = u32(pos + 8);
          sequence = vr[0] == 'S' && vr[1] == 'Q';
        } else {
          length = u16(pos + 6);
        }
      }
      const bool pixel_data = group == 0x7fe0 && element == 0x0010;
      if (explicit_) {
        // What GDCM's element reader asserts on: pixel data that are not
        // OB or OW, an undefined length on a VR that cannot have one.
        const uint8_t *vr = d_ + pos + 4;
        const bool ob_ow = vr[0] == 'O' && (vr[1] == 'B' || vr[1] == 'W');
        const bool sq_un = (vr[0] == 'S' && vr[1] == 'Q') || (vr[0] == 'U' && vr[1] == 'N');
        if (pixel_data && !ob_ow) return "pixel data (7FE0,0010) with a VR other than OB or OW";
        if (length == 0xffffffffu && !(pixel_data || sq_un))
          return "element " + tag_name(group, element) + " of undefined length with VR " +
                 std::string(reinterpret_cast<const char *>(vr), 2);
      }
      pos += header;
      if (length == 0xffffffffu) {
        // Encapsulated pixel data hold fragments, not data sets; an UN
        // sequence is implicit VR little endian inside (PS3.5 6.2.2).
        const bool un = explicit_ && d_[pos - header + 4] == 'U' && d_[pos - header + 5] == 'N';
        Walker inner(d_, size_, explicit_ && !un, big_ && !un);
        const std::string p = inner.items(pos, end, true, depth + 1, pixel_data);
        if (!p.empty()) return p;
        continue;
      }
      if (pos + length > end)
        return "element " + tag_name(group, element) + " claims " + std::to_string(length) +
               " bytes, past the end of " + (end == size_ ? "the file (file truncated?)" : "its sequence");
      if ((sequence || (!explicit_ && length >= 8 && u16(pos) == 0xfffe && u16(pos + 2) == 0xe000)) &&
          group != 0x7fe0) {
        uint64_t inner = pos;
        const std::string p = items(inner, pos + length, false, depth + 1, false);
        if (!p.empty()) return p;
      }
      pos += length;
    }
    if (item_end) return "an item without its delimitation item";
    return "";
  }

 private:
  static constexpr int kMaxDepth = 16;

  // The items of a sequence (or, with `fragments`, of encapsulated pixel
  // data) from `pos`: to `end` for a defined length, else to the sequence
  // delimitation.  Items of a sequence are data sets and are walked.
  std::string items(uint64_t &pos, uint64_t end, bool undefined, int depth, bool fragments) {
    if (depth > kMaxDepth) return "sequences nested deeper than " + std::to_string(kMaxDepth);
    while (pos < end) {
      if (pos + 8 > end) return "an item header is cut off at byte " + std::to_string(pos);
      const uint16_t group = u16(pos), element = u16(pos + 2);
      const uint64_t length = u32(pos + 4);
      if (group != 0xfffe || (element != 0xe000 && element != 0xe0dd))
        return "a sequence holds " + tag_name(group, element) + " where an item belongs";
      pos += 8;
      if (element == 0xe0dd) {
        if (undefined) return "";
        return "a sequence delimitation in a sequence of defined length";
      }
      if (length == 0xffffffffu) {
        if (fragments) return "a pixel data fragment of undefined length";
        const std::string p = elements(pos, end, true, depth + 1);
        if (!p.empty()) return p;
        continue;
      }
      if (pos + length > end) return "an item claims " + std::to_string(length) + " bytes, past its sequence";
      if (!fragments) {
        uint64_t inner = pos;
        const std::string p = elements(inner, pos + length, false, depth + 1);
        if (!p.empty()) return p;
      }
      pos += length;
    }
    if (undefined) return "a sequence without its delimitation item (file truncated?)";
    return "";
  }

  uint16_t u16(uint64_t at) const {
    const uint8_t *p = d_ + at;
    return big_ ? uint16_t((p[0] << 8) | p[1]) : uint16_t(p[0] | (p[1] << 8));
  }
  uint32_t u32(uint64_t at) const { return big_ ? be32(d_ + at) : le32(d_ + at); }
  static std::string tag_name(uint16_t group, uint16_t element) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", group, element);
    return buf;
  }

  const uint8_t *d_;
  uint64_t size_;
  bool explicit_, big_;
};

}  // namespace

std::string dicom_file_problem(const uint8_t *data, size_t size) {
  if (size < 132) return "shorter than the 132-byte DICOM preamble and prefix";
  if (std::memcmp(data + 128, "DICM", 4) != 0)
    return "no DICM prefix at byte 128 (files without the PS3.10 preamble are not read)";
  uint64_t pos = 132;
  std::string transfer_syntax;
  int elements = 0;
  while (pos + 8 <= size && le16(data + pos) == 0x0002) {
    const uint8_t *e = data + pos;
    const uint16_t element = le16(e + 2);
    const std::string name = "file meta information element (0002," + std::to_string(element) + ")";
    if (!known_vr(e + 4)) return name + " has no valid VR";
    uint64_t header = 8, length = le16(e + 6);
    if (long_length_vr(e + 4)) {
      if (pos + 12 > size) return name + " is cut off";
      header = 12;
      length = le32(e + 8);
      if (e[4] == 'S' && e[5] == 'Q') return "a sequence in the file meta information";
      if (length == 0xffffffffu) return "an element of undefined length in the file meta information";
    }
    if (pos + header + length > size) return name + " runs past the end of the file";
    if (element == 0x0010) {
      transfer_syntax.assign(reinterpret_cast<const char *>(e + header), size_t(length));
      while (!transfer_syntax.empty() && (transfer_syntax.back() == '\0' || transfer_syntax.back() == ' '))
        transfer_syntax.pop_back();
    }
    pos += header + length;
    ++elements;
  }
  if (elements == 0) return "no file meta information (group 0002) after the DICM prefix";
  if (transfer_syntax.empty()) return "no Transfer Syntax UID (0002,0010) in the file meta information";
  if (pos + 8 > size) return "no data set after the file meta information (file truncated?)";
  if (transfer_syntax == "1.2.840.10008.1.2.1.99")
    return "deflated transfer syntax (1.2.840.10008.1.2.1.99) is not supported";
  const bool implicit = transfer_syntax == "1.2.840.10008.1.2";
  const bool big = transfer_syntax == "1.2.840.10008.1.2.2";
  Walker walker(data, size, !implicit, big);
  const std::string problem = walker.elements(pos, size, false, 0);
  return problem.empty() ? "" : "data set: " + problem;
}

}  // namespace balance::io_detail
