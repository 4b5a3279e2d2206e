// SPDX-License-Identifier: LGPL-2.1-or-later
// load_volume's dispatch by file name, and time series given as %d patterns.
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <new>

#include "render/io/dicom_reader.h"
#include "render/io/io_internal.h"

namespace balance {
namespace {

bool exists(const std::string &path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool is_directory(const std::string &path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// A pattern split around its single integer conversion.
struct SeriesPattern {
  std::string prefix, suffix;  // with %% already turned into %
  int width = 0;
  bool zero_pad = false;
  bool has_conversion = false;

  std::string format(int index) const {
    std::string digits = std::to_string(index);
    if (int(digits.size()) < width) digits = std::string(size_t(width) - digits.size(), zero_pad ? '0' : ' ') + digits;
    return prefix + digits + suffix;
  }
};

SeriesPattern parse_pattern(const std::string &pattern) {
  SeriesPattern p;
  std::string *out = &p.prefix;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      *out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      *out += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    bool zero = false;
    if (j < pattern.size() && pattern[j] == '0') {
      zero = true;
      ++j;
    }
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
      width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd')
      throw VolumeError(pattern + ": unsupported conversion '" + pattern.substr(i, j - i + 1) +
                        "' in the location; use %d or %0Nd (e.g. %03d), and %% for a literal %");
    if (p.has_conversion) throw VolumeError(pattern + ": more than one %d in the location; a series has one index");
    if (width > 9) throw VolumeError(pattern + ": field width " + std::to_string(width) + " is too wide");
    p.has_conversion = true;
    p.zero_pad = zero;
    p.width = width;
    out = &p.suffix;
    i = j;
  }
  return p;
}

}  // namespace

bool is_series_pattern(const std::string &location) {
  for (size_t i = 0; i + 1 < location.size(); ++i) {
    if (location[i] != '%') continue;
    if (location[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < location.size() && std::isdigit(static_cast<unsigned char>(location[j]))) ++j;
    if (j < location.size() && location[j] == 'd') return true;
  }
  return false;
}

std::vector<std::string> expand_series(const std::string &pattern) {
  const SeriesPattern p = parse_pattern(pattern);
  if (!p.has_conversion) return {p.prefix};
  int start;
  if (exists(p.format(0)))
    start = 0;
  else if (exists(p.format(1)))
    start = 1;
  else
    throw VolumeError(pattern + ": no file of the series exists (tried " + p.format(0) + " and " + p.format(1) + ")");
  constexpr int kMaxSteps = 100000;
  std::vector<std::string> files;
  for (int i = start; i < start + kMaxSteps && exists(p.format(i)); ++i) files.push_back(p.format(i));
  return files;
}

namespace {

Volume load_by_name(const std::string &path, const RawParams &raw) {
  using namespace io_detail;
  if (path.empty()) throw VolumeError("no volume file given (empty location)");
  // A directory is a DICOM series: scanners write one file per slice.
  if (is_directory(path)) return load_dicom(path);
  file_size(path);  // "no such file" before any format guess
  if (ends_with_ci(path, ".dcm") || ends_with_ci(path, ".dicom")) return load_dicom(path);
  if (ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz") || ends_with_ci(path, ".hdr") ||
      ends_with_ci(path, ".hdr.gz"))
    return load_nifti(path);
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) return load_nrrd(path);
  if (ends_with_ci(path, ".raw") || raw.has_dims()) return load_raw(path, raw);
  // Scanners often name slice files without an extension (IM0001, 1.2.840...).
  if (has_dicom_preamble(path)) return load_dicom(path);
  throw VolumeError(path +
                    ": unknown volume format; expected .nii, .nii.gz, .hdr (NIfTI-1), "
                    ".nrrd, .nhdr (NRRD), a DICOM file (.dcm, or the DICM preamble) or a directory "
                    "of a DICOM series, or .raw / any name with raw dimensions set");
}

}  // namespace

Volume load_volume(const std::string &path, const RawParams &raw) {
  try {
    return load_by_name(path, raw);
  } catch (const std::bad_alloc &) {
    throw VolumeError(path + ": not enough memory to load the volume");
  }
}

std::vector<Volume> load_series(const std::string &pattern, const RawParams &raw) {
  std::vector<Volume> steps;
  for (const std::string &file : expand_series(pattern)) {
    steps.push_back(load_volume(file, raw));
    const Volume &a = steps.front();
    const Volume &b = steps.back();
    if (a.nx != b.nx || a.ny != b.ny || a.nz != b.nz)
      throw VolumeError(b.source + ": " + std::to_string(b.nx) + "x" + std::to_string(b.ny) + "x" +
                        std::to_string(b.nz) + " differs from the first time step " + a.source + " (" +
                        std::to_string(a.nx) + "x" + std::to_string(a.ny) + "x" + std::to_string(a.nz) +
                        "); all steps of a series need the same size");
  }
  float low = steps.front().window_low, high = steps.front().window_high;
  for (const Volume &v : steps) {
    low = std::min(low, v.window_low);
    high = std::max(high, v.window_high);
  }
  for (Volume &v : steps) {
    v.window_low = low;
    v.window_high = high;
  }
  return steps;
}

}  // namespace balance
