// SPDX-License-Identifier: LGPL-2.1-or-later
// DICOM series reader on GDCM (gdcm::Scanner for the headers of a directory,
// gdcm::ImageReader for each slice's pixels, which decodes every transfer
// syntax GDCM supports and returns samples in host byte order).
//
// A series is the set of image files in one directory (not its
// subdirectories) that share a SeriesInstanceUID.  Every file first passes
// the byte-level preflight (dicom_preflight.h: Debian's GDCM asserts on some
// malformed input, which would abort the process): files without the DICM
// prefix and without a .dcm name are skipped as not DICOM (README files,
// ACR-NEMA files without the PS3.10 preamble); files that have either but
// fail it, or that GDCM then cannot parse, are an error naming the file, as a
// truncated or corrupt slice would otherwise leave a hole.  Files without an
// image (DICOMDIR, reports) are skipped.  The slices are ordered by position
// along the slice normal and checked to form a regular stack
// (dicom_slices.cpp).
//
// Voxels: x along a row (Columns), y down the columns (Rows), z along the
// normal.  Spacing: PixelSpacing (0028,0030) is "row spacing \ column
// spacing", i.e. (y, x); absent or invalid, 1.  z: the mean slice distance;
// a one-slice series uses SliceThickness, else 1.  Values: the stored integer
// (masked to BitsStored and sign-extended for signed data), then the
// modality rescale of PS3.3 C.11.1, v = RescaleSlope * stored +
// RescaleIntercept, per slice (PET slices have their own slope), so CT is in
// Hounsfield units.  Absent, the slope is 1 and the intercept 0; present,
// they must be numbers and the slope non-zero (else an error).  Then
// finalize_volume: the window and NaN policy of every format.
#include "render/io/dicom_reader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <type_traits>

#include "render/io/dicom_preflight.h"
#include "render/io/dicom_slices.h"
#include "render/io/io_internal.h"

#if BALANCE_HAVE_GDCM
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#endif

namespace balance::io_detail {

bool has_dicom_preamble(const std::string &path) {
  std::unique_ptr<FILE, int (*)(FILE *)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return false;
  char head[132];
  return std::fread(head, 1, sizeof head, f.get()) == sizeof head && std::memcmp(head + 128, "DICM", 4) == 0;
}

#if !BALANCE_HAVE_GDCM

bool dicom_supported() { return false; }

Volume load_dicom(const std::string &location) {
  throw VolumeError(location +
                    ": a DICOM series, but this build has no DICOM support (built without GDCM); "
                    "install libgdcm-dev (tools/deps.sh) and reconfigure (meson setup --reconfigure BUILD)");
}

#else

bool dicom_supported() { return true; }

namespace {

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kSeriesNumber(0x0020, 0x0011), kSeriesDescription(0x0008, 0x103e),
    kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kPixelSpacing(0x0028, 0x0030),
    kSliceThickness(0x0018, 0x0050), kRows(0x0028, 0x0010), kColumns(0x0028, 0x0011), kFrames(0x0028, 0x0008),
    kIntercept(0x0028, 0x1052), kSlope(0x0028, 0x1053), kSamples(0x0028, 0x0002), kPhotometric(0x0028, 0x0004),
    kBitsAllocated(0x0028, 0x0100), kBitsStored(0x0028, 0x0101), kHighBit(0x0028, 0x0102),
    kPixelRepresentation(0x0028, 0x0103), kTransferSyntax(0x0002, 0x0010);

constexpr size_t kMaxFiles = 100000;
// Largest slice accepted (stored bytes): 4096 x 4096 x 32 bits.
constexpr uint64_t kMaxSliceBytes = uint64_t(64) << 20;

// GDCM reports problems on its own streams; ours are the exceptions.
void quiet_gdcm() {
  static std::once_flag once;
  std::call_once(once, [] {
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
  });
}

std::string trimmed(const char *s) {
  if (!s) return "";
  std::string out = trim(s);
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return trim(out);
}

// A backslash-separated list of decimal numbers (DS/IS/US as GDCM's
// StringFilter writes them); empty when any value is missing or not finite.
std::vector<double> numbers(const char *value) {
  std::vector<double> out;
  const std::string s = trimmed(value);
  if (s.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t end = s.find('\\', start);
    double v;
    if (!parse_number(trim(s.substr(start, end == std::string::npos ? std::string::npos : end - start)), v) ||
        !std::isfinite(v))
      return {};
    out.push_back(v);
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

double one_number(const char *value, double fallback) {
  const std::vector<double> v = numbers(value);
  return v.size() == 1 ? v[0] : fallback;
}

bool host_big_endian() {
  const uint16_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

std::vector<std::string> list_files(const std::string &dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  if (ec) throw VolumeError(dir + ": cannot list the directory: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw VolumeError(dir + ": cannot list the directory: " + ec.message());
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    files.push_back(it->path().string());
    if (files.size() > kMaxFiles)
      throw VolumeError(dir + ": more than " + std::to_string(kMaxFiles) + " files; give the directory of one series");
  }
  std::sort(files.begin(), files.end());  // a deterministic order for ties and messages
  return files;
}

// Whether GDCM may read `file` (dicom_preflight.h).  A file that does not
// look like DICOM (no DICM prefix, no .dcm name) is skipped (false); one that
// does but fails the check is an error when `strict`, else skipped too.
bool passes_preflight(const std::string &file, bool strict) {
  const std::vector<uint8_t> bytes = read_file_range(file, 0, file_size(file));
  const std::string problem = dicom_file_problem(bytes.data(), bytes.size());
  if (problem.empty()) return true;
  const bool prefix = bytes.size() >= 132 && std::memcmp(bytes.data() + 128, "DICM", 4) == 0;
  if (strict && (prefix || ends_with_ci(file, ".dcm") || ends_with_ci(file, ".dicom")))
    throw VolumeError(file + ": not a readable DICOM file: " + problem);
  return false;
}

struct Series {
  std::vector<std::string> files;
  std::string number, description;
};

// The series of the scanned image files, by SeriesInstanceUID.  A file GDCM
// cannot parse (it passed the preflight: it is meant to be DICOM) is an error
// when `strict`, else skipped.
std::map<std::string, Series> group_series(const gdcm::Scanner &scanner, const std::vector<std::string> &files,
                                           bool strict, size_t &skipped) {
  std::map<std::string, Series> series;
  for (const std::string &f : files) {
    if (!scanner.IsKey(f.c_str())) {
      if (!strict) {
        ++skipped;
        continue;
      }
      throw VolumeError(f + ": GDCM cannot parse the DICOM header (corrupt or truncated file); remove or restore it");
    }
    const std::string uid = trimmed(scanner.GetValue(f.c_str(), kSeriesUid));
    if (uid.empty() || numbers(scanner.GetValue(f.c_str(), kRows)).empty() ||
        numbers(scanner.GetValue(f.c_str(), kColumns)).empty()) {
      ++skipped;  // DICOMDIR, structured reports, ...: no image
      continue;
    }
    Series &s = series[uid];
    if (s.files.empty()) {
      s.number = trimmed(scanner.GetValue(f.c_str(), kSeriesNumber));
      s.description = trimmed(scanner.GetValue(f.c_str(), kSeriesDescription));
    }
    s.files.push_back(f);
  }
  return series;
}

std::string several_series_message(const std::string &dir, const std::map<std::string, Series> &series) {
  std::string msg = dir + ": " + std::to_string(series.size()) + " DICOM series in one directory:";
  for (const auto &[uid, s] : series) {
    msg += " " + shown(uid) + " (" + std::to_string(s.files.size()) + " files";
    if (!s.number.empty()) msg += ", number " + shown(s.number);
    if (!s.description.empty()) msg += ", \"" + shown(s.description) + "\"";
    msg += ", e.g. " + s.files.front() + ");";
  }
  msg.back() = ';';
  return msg + " give one file of the series as the location to load that series";
}

VoxelType voxel_type_of(const std::string &file, const gdcm::PixelFormat &pf) {
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8:
      return VoxelType::u8;
    case gdcm::PixelFormat::INT8:
      return VoxelType::i8;
    case gdcm::PixelFormat::UINT16:
      return VoxelType::u16;
    case gdcm::PixelFormat::INT16:
      return VoxelType::i16;
    case gdcm::PixelFormat::UINT32:
      return VoxelType::u32;
    case gdcm::PixelFormat::INT32:
      return VoxelType::i32;
    case gdcm::PixelFormat::FLOAT32:
      return VoxelType::f32;
    case gdcm::PixelFormat::FLOAT64:
      return VoxelType::f64;
    default:
      break;
  }
  throw VolumeError(file + ": pixel format " + pf.GetScalarTypeAsString() + " (" +
                    std::to_string(pf.GetBitsAllocated()) + " bits allocated, " + std::to_string(pf.GetBitsStored()) +
                    " stored) is not supported; expected 8, 16 or 32-bit integers or floats");
}

// Keeps the low `bits` bits of each integer sample, sign-extended when signed:
// the bits above BitsStored may hold overlays or garbage (PS3.5 8.1.1).
template <typename T>
void mask_stored_bits(T *v, size_t count, int bits, bool is_signed) {
  using U = std::make_unsigned_t<T>;
  const U mask = U((U(1) << bits) - 1), sign = U(U(1) << (bits - 1));
  for (size_t i = 0; i < count; ++i) {
    U u = U(U(v[i]) & mask);
    if (is_signed && (u & sign)) u = U(u | U(~mask));
    v[i] = T(u);
  }
}

void clean_unused_bits(std::vector<char> &buf, VoxelType type, const gdcm::PixelFormat &pf, const std::string &file) {
  const int allocated = pf.GetBitsAllocated(), stored = pf.GetBitsStored();
  if (type == VoxelType::f32 || type == VoxelType::f64 || stored >= allocated) return;
  if (stored < 1 || pf.GetHighBit() != stored - 1)
    throw VolumeError(file + ": HighBit " + std::to_string(pf.GetHighBit()) + " with BitsStored " +
                      std::to_string(stored) + " is not supported (expected HighBit = BitsStored - 1)");
  const bool is_signed = pf.GetPixelRepresentation() == 1;
  const size_t count = buf.size() / voxel_type_size(type);
  char *p = buf.data();
  if (voxel_type_size(type) == 1) {
    if (is_signed)
      mask_stored_bits(reinterpret_cast<int8_t *>(p), count, stored, true);
    else
      mask_stored_bits(reinterpret_cast<uint8_t *>(p), count, stored, false);
  } else if (voxel_type_size(type) == 2) {
    if (is_signed)
      mask_stored_bits(reinterpret_cast<int16_t *>(p), count, stored, true);
    else
      mask_stored_bits(reinterpret_cast<uint16_t *>(p), count, stored, false);
  } else if (is_signed) {
    mask_stored_bits(reinterpret_cast<int32_t *>(p), count, stored, true);
  } else {
    mask_stored_bits(reinterpret_cast<uint32_t *>(p), count, stored, false);
  }
}

// The Image Pixel module (PS3.3 C.7.6.3) of `file` as the scanner read it,
// checked before GDCM's image reader sees it: that asserts on some values
// (more than 4 samples per pixel, ...), and these are the messages a user
// gets for images that are not one scalar per pixel.
void check_image_header(const gdcm::Scanner &scanner, const std::string &file) {
  const char *f = file.c_str();
  const auto value = [&](const gdcm::Tag &t, const char *name, double fallback) {
    const char *v = scanner.GetValue(f, t);
    if (!v) {
      if (fallback >= 0) return fallback;
      throw VolumeError(file + ": no " + name + " (required for an image)");
    }
    const std::vector<double> n = numbers(v);
    if (n.size() != 1 || n[0] != std::floor(n[0]))
      throw VolumeError(file + ": " + name + " is not one integer ('" + shown(trimmed(v)) + "')");
    return n[0];
  };
  const double samples = value(kSamples, "SamplesPerPixel (0028,0002)", 1);
  if (samples != 1)
    throw VolumeError(file + ": " + std::to_string(long(samples)) +
                      " samples per pixel (colour); a volume needs one value per voxel");
  const std::string pi = trimmed(scanner.GetValue(f, kPhotometric));
  if (!pi.empty() && pi != "MONOCHROME1" && pi != "MONOCHROME2")
    throw VolumeError(file + ": photometric interpretation " + shown(pi) +
                      " is not supported (expected MONOCHROME2 or MONOCHROME1)");
  const double rows = value(kRows, "Rows (0028,0010)", -1), columns = value(kColumns, "Columns (0028,0011)", -1);
  if (rows < 1 || columns < 1 || rows > 65535 || columns > 65535)
    throw VolumeError(file + ": " + std::to_string(long(columns)) + "x" + std::to_string(long(rows)) +
                      " pixels; expected 1 to 65535 each");
  // GDCM asserts on a zero slope; a slope or intercept that is no number
  // would give no meaningful values.
  for (const auto &[tag, name] :
       {std::pair{kSlope, "RescaleSlope (0028,1053)"}, std::pair{kIntercept, "RescaleIntercept (0028,1052)"}}) {
    const char *v = scanner.GetValue(f, tag);
    if (!v) continue;
    const std::vector<double> n = numbers(v);
    if (n.size() != 1 || (tag == kSlope && n[0] == 0))
      throw VolumeError(file + ": " + name + " '" + shown(trimmed(v)) + "' is not " +
                        (tag == kSlope ? "a non-zero number" : "a number"));
  }
  if (scanner.GetValue(f, kIntercept) && !scanner.GetValue(f, kSlope))
    throw VolumeError(file + ": RescaleIntercept (0028,1052) without RescaleSlope (0028,1053)");
  const double allocated = value(kBitsAllocated, "BitsAllocated (0028,0100)", -1);
  const double stored = value(kBitsStored, "BitsStored (0028,0101)", allocated);
  const double high = value(kHighBit, "HighBit (0028,0102)", stored - 1);
  const double representation = value(kPixelRepresentation, "PixelRepresentation (0028,0103)", 0);
  // 8 bits allocated with fewer stored: another assertion in GDCM's decoder.
  if ((allocated != 8 && allocated != 16 && allocated != 32) || stored < 1 || stored > allocated ||
      (allocated == 8 && stored != 8) || high != stored - 1 || (representation != 0 && representation != 1))
    throw VolumeError(file + ": pixel layout BitsAllocated " + std::to_string(long(allocated)) + ", BitsStored " +
                      std::to_string(long(stored)) + ", HighBit " + std::to_string(long(high)) +
                      ", PixelRepresentation " + std::to_string(long(representation)) +
                      " is not supported (expected 8 bits stored in 8, or up to 16 or 32 in 16 or 32, HighBit = "
                      "BitsStored - 1, PixelRepresentation 0 or 1)");
}

// The groups GDCM's image reader takes attributes from: meta, identification,
// acquisition, position, image pixel, PET/NM, icon, RT image, curves,
// functional groups, overlays, pixel data.  Other groups are not checked, so
// a sloppy VR in, say, the patient module does not refuse a file.
bool read_by_image_reader(uint16_t g) {
  return g == 0x0002 || g == 0x0008 || g == 0x0018 || g == 0x0020 || g == 0x0028 || g == 0x0054 || g == 0x0088 ||
         g == 0x3002 || (g >= 0x5000 && g <= 0x50ff) || g == 0x5200 || (g >= 0x6000 && g <= 0x60ff) || g == 0x7fe0;
}

// The VRs of those groups' public elements against the dictionary's, through
// the nested data sets: GDCM's image reader asserts when an attribute it
// reads has an incompatible VR in an explicit-VR file.
void check_vrs(const gdcm::DataSet &ds, const std::string &file, int depth) {
  static const gdcm::Dicts &dicts = gdcm::Global::GetInstance().GetDicts();
  for (const gdcm::DataElement &de : ds.GetDES()) {
    const gdcm::Tag &t = de.GetTag();
    if (t.IsPublic() && read_by_image_reader(t.GetGroup())) {
      const gdcm::VR expected = dicts.GetDictEntry(t).GetVR();
      if (expected != gdcm::VR::INVALID && de.GetVR() != gdcm::VR::INVALID && !expected.Compatible(de.GetVR()))
        throw VolumeError(file + ": element " + t.PrintAsPipeSeparatedString() + " has VR " +
                          gdcm::VR::GetVRString(de.GetVR()) + ", the standard's is " + gdcm::VR::GetVRString(expected) +
                          " (corrupt file?)");
    }
    if (de.IsEmpty()) continue;
    if (const auto *sq = dynamic_cast<const gdcm::SequenceOfItems *>(&de.GetValue())) {
      if (depth >= 16) throw VolumeError(file + ": sequences nested deeper than 16");
      for (gdcm::SequenceOfItems::SizeType i = 1; i <= sq->GetNumberOfItems(); ++i)
        check_vrs(sq->GetItem(i).GetNestedDataSet(), file, depth + 1);
    }
  }
}

struct SliceLayout {
  unsigned columns = 0, rows = 0;
};

// Decodes one slice into `out` (columns * rows floats), rescaled.
void read_slice(const std::string &file, const SliceLayout &layout, double slope, double intercept, float *out) {
  {
    gdcm::Reader elements;
    elements.SetFileName(file.c_str());
    if (!elements.Read()) throw VolumeError(file + ": GDCM cannot parse the file (truncated or corrupt)");
    check_vrs(elements.GetFile().GetDataSet(), file, 0);
  }
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read())
    throw VolumeError(file + ": GDCM cannot read the image (truncated or corrupt file, or no pixel data)");
  const gdcm::Image &img = reader.GetImage();
  if (img.GetNumberOfDimensions() > 2 && img.GetDimension(2) > 1)
    throw VolumeError(file + ": a multi-frame image (" + std::to_string(img.GetDimension(2)) +
                      " frames); only series of single-frame files are read");
  if (img.GetColumns() != layout.columns || img.GetRows() != layout.rows)
    throw VolumeError(file + ": " + std::to_string(img.GetColumns()) + "x" + std::to_string(img.GetRows()) +
                      " pixels, but the series' first slice has " + std::to_string(layout.columns) + "x" +
                      std::to_string(layout.rows) + "; all slices of a volume need the same size");
  const gdcm::PixelFormat &pf = img.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1)
    throw VolumeError(file + ": " + std::to_string(pf.GetSamplesPerPixel()) +
                      " samples per pixel (colour); a volume needs one value per voxel");
  const gdcm::PhotometricInterpretation::PIType pi = img.GetPhotometricInterpretation();
  if (pi != gdcm::PhotometricInterpretation::MONOCHROME1 && pi != gdcm::PhotometricInterpretation::MONOCHROME2)
    throw VolumeError(file + ": photometric interpretation " + gdcm::PhotometricInterpretation::GetPIString(pi) +
                      " is not supported (expected MONOCHROME2)");
  const VoxelType type = voxel_type_of(file, pf);
  const size_t count = size_t(layout.columns) * layout.rows, bytes = count * voxel_type_size(type);
  if (img.GetBufferLength() != bytes)
    throw VolumeError(file + ": GDCM gives " + std::to_string(img.GetBufferLength()) + " bytes of pixels, expected " +
                      std::to_string(bytes));
  if (!img.GetTransferSyntax().IsEncapsulated()) {
    // A pixel element shorter than the image (the preflight saw it inside the file).
    const gdcm::ByteValue *bv = img.GetDataElement().GetByteValue();
    const size_t have = bv ? size_t(uint32_t(bv->GetLength())) : 0;
    if (have < bytes)
      throw VolumeError(file + ": pixel data holds " + std::to_string(have) + " bytes, but " +
                        std::to_string(layout.columns) + "x" + std::to_string(layout.rows) + " " +
                        voxel_type_name(type) + " needs " + std::to_string(bytes) + " (file truncated?)");
  }
  std::vector<char> buf(bytes);
  if (!img.GetBuffer(buf.data()))
    throw VolumeError(file + ": cannot decode the pixel data (transfer syntax " +
                      std::string(img.GetTransferSyntax().GetString()) +
                      "): corrupt, or an encoding this GDCM build lacks");
  clean_unused_bits(buf, type, pf, file);
  convert_samples(reinterpret_cast<const uint8_t *>(buf.data()), count, type, host_big_endian(), out);
  if (slope != 1.0 || intercept != 0.0)
    for (size_t i = 0; i < count; ++i) out[i] = float(slope * double(out[i]) + intercept);
}

Volume load_series_files(const std::string &location, const std::string &what, const gdcm::Scanner &scanner,
                         const std::vector<std::string> &files) {
  const char *first = files.front().c_str();
  const std::vector<double> ps = numbers(scanner.GetValue(first, kPixelSpacing));
  const bool have_ps = ps.size() == 2 && ps[0] > 0 && ps[1] > 0;
  const double dx = have_ps ? ps[1] : 1.0, dy = have_ps ? ps[0] : 1.0;

  std::vector<DicomSlice> slices(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    const char *f = files[i].c_str();
    check_image_header(scanner, files[i]);
    const double frames = one_number(scanner.GetValue(f, kFrames), 1.0);
    if (frames > 1 && files.size() > 1)
      throw VolumeError(files[i] + ": a multi-frame image in a series of " + std::to_string(files.size()) +
                        " files; only series of single-frame files are read");
    const std::vector<double> psi = numbers(scanner.GetValue(f, kPixelSpacing));
    if (psi.size() != ps.size() ||
        (have_ps && (std::fabs(psi[0] - ps[0]) > 1e-4 * ps[0] || std::fabs(psi[1] - ps[1]) > 1e-4 * ps[1])))
      throw VolumeError(what + ": PixelSpacing differs between " + files.front() + " and " + files[i] +
                        "; all slices of a volume need the same pixel size");
    slices[i].file = files[i];
    slices[i].position = numbers(scanner.GetValue(f, kPosition));
    slices[i].orientation = numbers(scanner.GetValue(f, kOrientation));
  }
  double thickness = one_number(scanner.GetValue(first, kSliceThickness), 1.0);
  if (!(thickness > 0)) thickness = 1.0;
  const SliceStack stack = order_slices(slices, std::min(dx, dy), thickness, what);

  SliceLayout layout;
  layout.rows = unsigned(one_number(scanner.GetValue(first, kRows), 0));
  layout.columns = unsigned(one_number(scanner.GetValue(first, kColumns), 0));
  Volume vol;
  const uint64_t voxels = checked_voxel_count(layout.columns, layout.rows, int64_t(files.size()), what);
  vol.nx = int(layout.columns);
  vol.ny = int(layout.rows);
  vol.nz = int(files.size());
  vol.spacing = glm::vec3(float(dx), float(dy), float(stack.spacing));
  for (int a = 0; a < 3; ++a)
    if (!(vol.spacing[a] > 0) || !std::isfinite(vol.spacing[a])) vol.spacing[a] = 1.0f;
  vol.source = location;
  // Sizes against the files before the volume is allocated: a native slice
  // must fit in its file; a compressed one is bounded by kMaxSliceBytes, and
  // the volume is allocated once the first slice has decoded.
  const size_t per_slice = size_t(layout.columns) * layout.rows;
  const uint64_t slice_bytes =
      uint64_t(per_slice) * (uint64_t(one_number(scanner.GetValue(first, kBitsAllocated), 8)) / 8);
  if (slice_bytes > kMaxSliceBytes)
    throw VolumeError(files.front() + ": " + std::to_string(layout.columns) + "x" + std::to_string(layout.rows) +
                      " pixels, " + std::to_string(slice_bytes) + " bytes per slice; more than " +
                      std::to_string(kMaxSliceBytes >> 20) + " MiB is taken as a corrupt header");
  for (const std::string &file : files) {
    const std::string ts = trimmed(scanner.GetValue(file.c_str(), kTransferSyntax));
    const bool native = ts == "1.2.840.10008.1.2" || ts == "1.2.840.10008.1.2.1" || ts == "1.2.840.10008.1.2.2";
    if (native && file_size(file) < slice_bytes)
      throw VolumeError(file + ": " + std::to_string(file_size(file)) + " bytes, but its " +
                        std::to_string(layout.columns) + "x" + std::to_string(layout.rows) + " pixels need " +
                        std::to_string(slice_bytes) + " (file truncated?)");
  }
  std::vector<float> slice(per_slice);
  for (size_t k = 0; k < stack.order.size(); ++k) {
    const char *f = files[stack.order[k]].c_str();
    const double slope = one_number(scanner.GetValue(f, kSlope), 1.0);  // checked: finite, non-zero
    const double intercept = one_number(scanner.GetValue(f, kIntercept), 0.0);
    read_slice(files[stack.order[k]], layout, slope, intercept,
               k == 0 ? slice.data() : vol.data.data() + k * per_slice);
    if (k == 0) {
      vol.data.resize(size_t(voxels));
      std::copy(slice.begin(), slice.end(), vol.data.begin());
      std::vector<float>().swap(slice);
    }
  }
  finalize_volume(vol);
  return vol;
}

Volume load(const std::string &location) {
  struct stat st {};
  const bool is_dir = ::stat(location.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  if (!is_dir) file_size(location);  // "no such file" first
  const std::string dir = is_dir ? location : directory_of(location);
  const std::vector<std::string> files = list_files(dir);
  if (files.empty()) throw VolumeError(dir + ": no files (a DICOM series is read from the directory holding it)");

  // A directory's files are all meant to be its series: an unreadable one is
  // an error.  Given one file, its series is what counts: other unreadable
  // files of the directory are skipped (a slice missing inside the series
  // is still found by the spacing check).
  if (!is_dir) passes_preflight(location, true);
  std::vector<std::string> candidates;
  for (const std::string &f : files)
    if (passes_preflight(f, is_dir)) candidates.push_back(f);
  const size_t skipped = files.size() - candidates.size();

  gdcm::Scanner scanner;
  for (const gdcm::Tag &t : {kSeriesUid, kSeriesNumber, kSeriesDescription, kPosition, kOrientation, kPixelSpacing,
                             kSliceThickness, kRows, kColumns, kFrames, kIntercept, kSlope, kSamples, kPhotometric,
                             kBitsAllocated, kBitsStored, kHighBit, kPixelRepresentation, kTransferSyntax})
    scanner.AddTag(t);
  scanner.Scan(candidates);
  size_t without_image = 0;
  const std::map<std::string, Series> series = group_series(scanner, candidates, is_dir, without_image);

  std::string uid;
  if (!is_dir) {
    // The series of the given file (listed under the directory's spelling).
    std::error_code ec;
    const auto given = std::filesystem::weakly_canonical(location, ec);
    for (const auto &[u, s] : series)
      for (const std::string &f : s.files)
        if (f == location || (!ec && std::filesystem::weakly_canonical(f, ec) == given)) uid = u;
    if (uid.empty()) throw VolumeError(location + ": not a DICOM image (no SeriesInstanceUID, Rows and Columns)");
  } else if (series.empty()) {
    throw VolumeError(dir + ": no DICOM image series among its " + std::to_string(files.size()) + " files (" +
                      std::to_string(skipped) + " not DICOM, " + std::to_string(without_image) +
                      " without an image); subdirectories are not searched");
  } else if (series.size() > 1) {
    throw VolumeError(several_series_message(dir, series));
  } else {
    uid = series.begin()->first;
  }
  return load_series_files(location, dir + " (series " + shown(uid) + ")", scanner, series.at(uid).files);
}

}  // namespace

Volume load_dicom(const std::string &location) {
  quiet_gdcm();
  try {
    return load(location);
  } catch (const VolumeError &) {
    throw;
  } catch (const std::bad_alloc &) {
    throw;
  } catch (const std::exception &e) {
    throw VolumeError(location + ": GDCM failed: " + shown(e.what()));
  }
}

#endif

}  // namespace balance::io_detail
