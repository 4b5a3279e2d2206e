// SPDX-License-Identifier: LGPL-2.1-or-later
// NRRD reader (attached .nrrd and detached .nhdr headers), written against the
// format definition at teem.sourceforge.net/nrrd/format.html (NRRD0001..0005).
//
// Supported: 3-D scalar data of the eight integer types and float/double;
// encodings raw, gzip (gzip or zlib stream) and text; endian; sizes; spacings or
// space directions (the spacing of an axis is the length of its direction
// vector; orientation is not applied); a single "data file" relative to the
// header's directory or absolute; line skip (applied to the data file as
// stored) and byte skip (applied after decompression for gzip, as teem does;
// -1 means "the data are the last bytes of the file" and needs raw encoding).
// Not supported, each with its own message: dimension other than 3, bzip2 and
// hex encodings, "block" type, data file lists and file-name patterns.
//
// Unknown fields are an error (as in teem): a misspelt "byte skip" would
// otherwise silently shift the data.  key:=value lines and comments are skipped.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>

#include "render/io/io_internal.h"
#include "render/io/nrrd_header.h"

namespace balance::io_detail {
namespace {

[[noreturn]] void fail(const std::string &path, int line, const std::string &what) {
  // `what` quotes header bytes: control bytes (a NUL would end what()) as '?'.
  throw VolumeError(path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + shown(what));
}

std::vector<std::string> split_ws(const std::string &s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) out.push_back(tok);
  return out;
}

// A whole token as an integer.  The end is checked against the token's size,
// not for a NUL: "3\0junk" is no number.
bool parse_int(const std::string &tok, int64_t &out) {
  if (tok.empty()) return false;
  char *end = nullptr;
  errno = 0;
  long long v = std::strtoll(tok.c_str(), &end, 10);
  if (errno != 0 || end != tok.c_str() + tok.size()) return false;
  out = v;
  return true;
}

std::string collapse_spaces(const std::string &s) {
  std::string out;
  for (const std::string &w : split_ws(s)) out += (out.empty() ? "" : " ") + w;
  return out;
}

VoxelType parse_type(const std::string &path, int line, const std::string &desc) {
  const std::string t = to_lower(collapse_spaces(desc));
  struct Alias {
    const char *name;
    VoxelType type;
  };
  static const Alias aliases[] = {
      {"signed char", VoxelType::i8},
      {"int8", VoxelType::i8},
      {"int8_t", VoxelType::i8},
      {"uchar", VoxelType::u8},
      {"unsigned char", VoxelType::u8},
      {"uint8", VoxelType::u8},
      {"uint8_t", VoxelType::u8},
      {"short", VoxelType::i16},
      {"short int", VoxelType::i16},
      {"signed short", VoxelType::i16},
      {"signed short int", VoxelType::i16},
      {"int16", VoxelType::i16},
      {"int16_t", VoxelType::i16},
      {"ushort", VoxelType::u16},
      {"unsigned short", VoxelType::u16},
      {"unsigned short int", VoxelType::u16},
      {"uint16", VoxelType::u16},
      {"uint16_t", VoxelType::u16},
      {"int", VoxelType::i32},
      {"signed int", VoxelType::i32},
      {"int32", VoxelType::i32},
      {"int32_t", VoxelType::i32},
      {"uint", VoxelType::u32},
      {"unsigned int", VoxelType::u32},
      {"uint32", VoxelType::u32},
      {"uint32_t", VoxelType::u32},
      {"float", VoxelType::f32},
      {"double", VoxelType::f64},
  };
  for (const Alias &a : aliases)
    if (t == a.name) return a.type;
  if (t.find("long") != std::string::npos || t.find("int64") != std::string::npos)
    fail(path, line, "64-bit integer type '" + desc + "' is not supported; convert to float or int32");
  fail(path, line,
       "unknown type '" + desc +
           "'; expected one of uchar, signed char, short, ushort, int, uint, float, double "
           "(or their uint8/int16/... aliases)");
}

std::string parse_encoding(const std::string &path, int line, const std::string &desc) {
  const std::string e = to_lower(desc);
  if (e == "raw") return "raw";
  if (e == "gzip" || e == "gz") return "gzip";
  if (e == "text" || e == "txt" || e == "ascii") return "text";
  if (e == "bzip2" || e == "bz2")
    fail(path, line, "bzip2 encoding is not supported; re-save with gzip (unu save -e gzip)");
  if (e == "hex") fail(path, line, "hex encoding is not supported; re-save as raw or gzip");
  fail(path, line, "unknown encoding '" + desc + "'; expected raw, gzip or text");
}

// "(1,0,0) (0,1.5,0) none" -> vector lengths, NaN for "none".
std::vector<double> parse_directions(const std::string &path, int line, const std::string &desc) {
  std::vector<double> out;
  size_t i = 0;
  while (i < desc.size()) {
    if (std::isspace(static_cast<unsigned char>(desc[i]))) {
      ++i;
      continue;
    }
    if (desc[i] == '(') {
      size_t close = desc.find(')', i);
      if (close == std::string::npos) fail(path, line, "space directions: missing ')'");
      std::string inner = desc.substr(i + 1, close - i - 1);
      double sum = 0;
      int comps = 0;
      std::istringstream in(inner);
      std::string comp;
      while (std::getline(in, comp, ',')) {
        double v;
        if (!parse_number(trim(comp), v) || !std::isfinite(v))
          fail(path, line, "space directions: bad component '" + trim(comp) + "'");
        sum += v * v;
        ++comps;
      }
      if (comps == 0) fail(path, line, "space directions: empty vector '()'");
      out.push_back(std::sqrt(sum));
      i = close + 1;
    } else {
      size_t end = i;
      while (end < desc.size() && !std::isspace(static_cast<unsigned char>(desc[end]))) ++end;
      std::string word = desc.substr(i, end - i);
      if (to_lower(word) != "none")
        fail(path, line, "space directions: expected '(x,y,z)' or 'none', found '" + word + "'");
      out.push_back(std::nan(""));
      i = end;
    }
  }
  return out;
}

}  // namespace

NrrdHeader parse_nrrd_header(const std::string &text, uint64_t size, const std::string &path) {
  NrrdHeader h;
  h.path = path;
  bool seen_blank = false;
  size_t pos = 0;
  int line_no = 0;
  std::vector<std::string> seen_fields;
  bool have_spacings = false, have_directions = false;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      if (size > kMaxNrrdHeaderBytes)
        fail(path, 0, "no blank line ending the header within the first 1 MiB (not a NRRD file?)");
      nl = text.size();
    }
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();

    if (line_no == 1) {
      if (line.compare(0, 4, "NRRD") != 0) {
        std::string first;
        for (char c : line.substr(0, 16)) first += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
        fail(path, 1, "not a NRRD file: first line is '" + first + "', expected the magic 'NRRD0004'");
      }
      const std::string ver = line.substr(4);
      if (!(ver == "0001" || ver == "0002" || ver == "0003" || ver == "0004" || ver == "0005" || ver == "00.01"))
        fail(path, 1, "unsupported NRRD version '" + line + "'; expected NRRD0001 to NRRD0005");
      continue;
    }
    if (line.empty()) {
      seen_blank = true;
      break;
    }
    if (line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) fail(path, line_no, "expected 'field: value', found '" + line.substr(0, 60) + "'");
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value

    std::string field;
    for (char c : to_lower(line.substr(0, colon)))
      if (c != ' ' && c != '\t') field += c;
    const std::string desc = trim(line.substr(colon + 1));
    for (const std::string &f : seen_fields)
      if (f == field) fail(path, line_no, "field '" + field + "' given twice");
    seen_fields.push_back(field);

    if (field == "type") {
      h.type = parse_type(path, line_no, desc);
    } else if (field == "dimension") {
      int64_t d;
      if (!parse_int(desc, d) || d < 1 || d > 16)
        fail(path, line_no, "dimension '" + desc + "' is not a number from 1 to 16");
      h.dimension = int(d);
    } else if (field == "sizes") {
      for (const std::string &tok : split_ws(desc)) {
        int64_t s;
        if (!parse_int(tok, s) || s < 1) fail(path, line_no, "sizes: '" + tok + "' is not a positive integer");
        h.sizes.push_back(s);
      }
    } else if (field == "spacings") {
      have_spacings = true;
      for (const std::string &tok : split_ws(desc)) {
        double s;
        if (to_lower(tok) == "nan")
          s = std::nan("");
        else if (!parse_number(tok, s))
          fail(path, line_no, "spacings: '" + tok + "' is not a number");
        h.spacings.push_back(s);
      }
    } else if (field == "spacedirections") {
      have_directions = true;
      h.directions = parse_directions(path, line_no, desc);
    } else if (field == "endian") {
      const std::string e = to_lower(desc);
      if (e != "little" && e != "big") fail(path, line_no, "endian '" + desc + "': expected 'little' or 'big'");
      h.endian = e;
    } else if (field == "encoding") {
      h.encoding = parse_encoding(path, line_no, desc);
    } else if (field == "datafile") {
      // "LIST" makes the rest of the header a list of slice files.
      if (split_ws(desc).size() > 0 && split_ws(desc)[0] == "LIST")
        fail(path, line_no, "'data file: LIST' (one file per slice) is not supported; give one data file");
      h.data_file = desc;
    } else if (field == "byteskip") {
      if (!parse_int(desc, h.byte_skip) || h.byte_skip < -1)
        fail(path, line_no, "byte skip '" + desc + "': expected a byte count or -1");
    } else if (field == "lineskip") {
      int64_t l;
      if (!parse_int(desc, l) || l < 0)
        fail(path, line_no, "line skip '" + desc + "': expected a non-negative line count");
      h.line_skip = uint64_t(l);
    } else if (field == "content" || field == "number" || field == "blocksize" || field == "min" || field == "max" ||
               field == "oldmin" || field == "oldmax" || field == "sampleunits" || field == "thicknesses" ||
               field == "axismins" || field == "axismaxs" || field == "centers" || field == "centerings" ||
               field == "labels" || field == "units" || field == "kinds" || field == "space" ||
               field == "spacedimension" || field == "spaceunits" || field == "spaceorigin" ||
               field == "measurementframe") {
      // Descriptive fields that do not change how the samples are read.
    } else {
      fail(path, line_no, "unknown field '" + line.substr(0, colon) + "'");
    }
  }
  if (line_no == 0) fail(path, 0, "empty file, expected a NRRD header");
  h.header_end = std::min<uint64_t>(pos, size);
  h.has_data_after_header = seen_blank && h.header_end < size;

  // Required fields and their consistency.
  if (!h.type) fail(path, 0, "missing 'type' field");
  if (h.dimension == 0) fail(path, 0, "missing 'dimension' field");
  if (h.dimension != 3)
    fail(path, 0,
         "dimension is " + std::to_string(h.dimension) +
             ", expected 3 (one scalar volume; for a time series save one file per "
             "step and use a %d pattern)");
  if (h.sizes.empty()) fail(path, 0, "missing 'sizes' field");
  if (int(h.sizes.size()) != h.dimension)
    fail(path, 0,
         "'sizes' has " + std::to_string(h.sizes.size()) + " entries, expected " + std::to_string(h.dimension) +
             " (the dimension)");
  if (have_spacings && int(h.spacings.size()) != h.dimension)
    fail(path, 0,
         "'spacings' has " + std::to_string(h.spacings.size()) + " entries, expected " + std::to_string(h.dimension));
  if (have_directions && int(h.directions.size()) != h.dimension)
    fail(path, 0,
         "'space directions' has " + std::to_string(h.directions.size()) + " entries, expected " +
             std::to_string(h.dimension));
  if (h.encoding.empty()) fail(path, 0, "missing 'encoding' field (raw, gzip or text)");
  if (voxel_type_size(*h.type) > 1 && h.encoding != "text" && h.endian.empty())
    fail(path, 0,
         "missing 'endian' field (little or big), required for " + std::string(voxel_type_name(*h.type)) + " data");
  if (h.byte_skip == -1 && h.encoding != "raw")
    fail(path, 0, "byte skip -1 (data at the end of the file) needs raw encoding, not " + h.encoding);
  return h;
}

namespace {

NrrdHeader read_header(const std::string &path) {
  const uint64_t size = file_size(path);
  const std::vector<uint8_t> bytes = read_file_range(path, 0, std::min(size, kMaxNrrdHeaderBytes));
  return parse_nrrd_header(std::string(bytes.begin(), bytes.end()), size, path);
}

std::string resolve_data_file(const NrrdHeader &h) {
  const std::string &f = h.data_file;
  const std::vector<std::string> toks = split_ws(f);
  if (toks.size() >= 4 && toks[0].find('%') != std::string::npos)
    fail(h.path, 0, "'data file' with a file-name pattern is not supported; give one data file");
  if (f.empty()) fail(h.path, 0, "'data file' is empty");
  if (f[0] == '/') return f;
  return directory_of(h.path) + "/" + f;
}

// Parses whitespace/comma separated numbers (text encoding).
void parse_text_samples(const std::string &data_path, const std::vector<uint8_t> &bytes, size_t count, float *dst) {
  size_t got = 0, i = 0;
  const std::string text(bytes.begin(), bytes.end());
  while (got < count) {
    while (i < text.size() && (std::isspace(static_cast<unsigned char>(text[i])) || text[i] == ',')) ++i;
    if (i >= text.size()) break;
    size_t end = i;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end])) && text[end] != ',') ++end;
    double v;
    const std::string tok = text.substr(i, end - i);
    if (!parse_number(tok, v))
      throw VolumeError(data_path + ": text data: '" + shown(tok.substr(0, 20)) + "' (value " +
                        std::to_string(got + 1) + ") is not a number");
    dst[got++] = float(v);
    i = end;
  }
  if (got < count)
    throw VolumeError(data_path + ": text data holds " + std::to_string(got) + " values, expected " +
                      std::to_string(count) + " (file truncated or sizes wrong)");
}

}  // namespace

Volume load_nrrd(const std::string &path) {
  const NrrdHeader h = read_header(path);
  const VoxelType type = *h.type;
  const uint64_t voxels = checked_voxel_count(h.sizes[0], h.sizes[1], h.sizes[2], path);
  const uint64_t data_bytes = voxels * voxel_type_size(type);

  std::string data_path;
  uint64_t offset = 0;
  if (!h.data_file.empty()) {
    data_path = resolve_data_file(h);
    try {
      file_size(data_path);
    } catch (const VolumeError &e) {
      fail(path, 0, "data file '" + h.data_file + "': " + e.what());
    }
  } else {
    if (!h.has_data_after_header) fail(path, 0, "no 'data file' field and no data after the header's blank line");
    data_path = path;
    offset = h.header_end;
  }
  offset = skip_lines(data_path, offset, h.line_skip);
  const uint64_t size = file_size(data_path);
  const std::string what = std::to_string(h.sizes[0]) + "x" + std::to_string(h.sizes[1]) + "x" +
                           std::to_string(h.sizes[2]) + " " + voxel_type_name(type);

  Volume vol;
  vol.nx = int(h.sizes[0]);
  vol.ny = int(h.sizes[1]);
  vol.nz = int(h.sizes[2]);
  vol.source = path;
  const bool big = h.endian == "big";

  // Every path checks or reads the data before allocating the volume.
  if (h.encoding == "raw") {
    if (h.byte_skip == -1) {
      if (size < offset + data_bytes)
        throw VolumeError(data_path + ": file is " + std::to_string(size) + " bytes, too short for " + what + " (" +
                          std::to_string(data_bytes) + " bytes) at its end");
      offset = size - data_bytes;
    } else {
      offset += uint64_t(h.byte_skip);
      if (offset > size || size - offset < data_bytes)
        throw VolumeError(data_path + ": file is " + std::to_string(size) + " bytes, but " + what + " needs " +
                          std::to_string(data_bytes) + " bytes from offset " + std::to_string(offset) +
                          " (file truncated, or sizes/type/byte skip wrong)");
    }
    const std::vector<uint8_t> bytes = read_file_range(data_path, offset, data_bytes);
    vol.data.resize(voxels);
    convert_samples(bytes.data(), voxels, type, big, vol.data.data());
  } else if (h.encoding == "gzip") {
    const uint64_t skip = uint64_t(h.byte_skip);
    const std::vector<uint8_t> bytes = inflate_file_range(data_path, offset, skip + data_bytes);
    vol.data.resize(voxels);
    convert_samples(bytes.data() + skip, voxels, type, big, vol.data.data());
  } else {
    offset += uint64_t(h.byte_skip);
    if (offset > size) throw VolumeError(data_path + ": byte skip goes past the end of the file");
    // Each value takes at least one character and one separator.
    if (size - offset < 2 * voxels - 1)
      throw VolumeError(data_path + ": text data of " + std::to_string(size - offset) + " bytes cannot hold " +
                        std::to_string(voxels) + " values (" + what + "; file truncated or sizes wrong)");
    const std::vector<uint8_t> bytes = read_file_range(data_path, offset, size - offset);
    vol.data.resize(voxels);
    parse_text_samples(data_path, bytes, voxels, vol.data.data());
  }

  float sp[3];
  for (int a = 0; a < 3; ++a) {
    double s = 1.0;
    if (!h.directions.empty())
      s = h.directions[a];
    else if (!h.spacings.empty())
      s = std::fabs(h.spacings[a]);
    // Unknown ("nan", "none"), zero, or no positive float (1e300 became an
    // infinite spacing, 1e-300 a zero one: fuzz_nrrd): take unit spacing.
    const bool fits = std::isfinite(s) && s > 0 && s <= std::numeric_limits<float>::max() && float(s) > 0.0f;
    sp[a] = fits ? float(s) : 1.0f;
  }
  vol.spacing = glm::vec3(sp[0], sp[1], sp[2]);
  finalize_volume(vol);
  return vol;
}

}  // namespace balance::io_detail
