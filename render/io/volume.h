// SPDX-License-Identifier: LGPL-2.1-or-later
// Scalar volumes as the renderer consumes them, and the loaders that make them.
//
// Every loader returns voxels as float, x fastest, then y, then z, with the
// file's value scaling already applied (NIfTI scl_slope/scl_inter).  Axis order
// is the storage order of the file; orientation matrices (NIfTI qform/sform,
// NRRD space directions' signs) are not applied, only their lengths (spacing).
// docs/user/volumes.md describes the formats, the NaN policy and the default window.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace balance {

// Any problem with a volume source: missing or unreadable file, bad header,
// sizes that do not match the file, unsupported type.  what() names the file,
// what was expected and what was found.
class VolumeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Volume {
  int nx = 0, ny = 0, nz = 0;
  glm::vec3 spacing{1.0f, 1.0f, 1.0f};  // voxel size per axis (file units, > 0)
  std::vector<float> data;              // nx*ny*nz values, x fastest
  float min_value = 0.0f;               // range of the finite voxels
  float max_value = 0.0f;
  // Automatic value window (what maps to the transfer function's 0..1):
  // the 0.5 / 99.5 percentiles of the finite voxels, widened to the full range
  // when they coincide, and to +-0.5*max(1,|v|) around a constant volume
  // (clamped to the float range: the window is always finite).
  float window_low = 0.0f;
  float window_high = 1.0f;
  // NaN/Inf voxels found in the source.  They are replaced by min_value, so they
  // render like the emptiest voxel of the volume.
  size_t non_finite = 0;
  std::string source;  // file name or "dataset:<name>"

  size_t voxel_count() const { return size_t(nx) * size_t(ny) * size_t(nz); }
  float at(int x, int y, int z) const { return data[(size_t(z) * size_t(ny) + size_t(y)) * size_t(nx) + size_t(x)]; }
};

// Sample types of raw data.  The first four are what the renderer's users ask
// for; the others appear in NRRD/NIfTI files and are converted the same way.
enum class VoxelType { u8, i16, u16, f32, i8, i32, u32, f64 };

// Bytes per sample of `type`.
size_t voxel_type_size(VoxelType type);
// "u8", "i16", ... (the names voxel_type_from_string accepts).
const char *voxel_type_name(VoxelType type);
// Parses "u8", "uint8", "i16", "int16", "u16", "uint16", "f32", "float", ...;
// throws VolumeError listing the accepted names.
VoxelType voxel_type_from_string(const std::string &name);
// Every spelling voxel_type_from_string accepts (lower case), the short names
// first: "u8", "uint8", "uchar", "i8", ...
struct VoxelTypeSpelling {
  const char *name;
  VoxelType type;
};
const std::vector<VoxelTypeSpelling> &voxel_type_spellings();

// How to read a headerless file: its dimensions and sample type.
struct RawParams {
  int nx = 0, ny = 0, nz = 0;
  VoxelType type = VoxelType::u8;
  bool big_endian = false;
  uint64_t header_skip = 0;  // bytes before the first sample
  glm::vec3 spacing{1.0f, 1.0f, 1.0f};

  bool has_dims() const { return nx > 0 && ny > 0 && nz > 0; }
};

// Largest volume the loaders accept (voxels); a sanity bound against headers
// that would make us allocate absurd amounts of memory.
constexpr uint64_t kMaxVolumeVoxels = uint64_t(1) << 31;

// Loads one volume.  Dispatch by extension (case-insensitive):
//   .nii, .nii.gz, .hdr/.img  NIfTI-1 through nifticlib
//   .nrrd, .nhdr              NRRD (attached or detached header)
//   .raw, or any other name when `raw` has dimensions: headerless, per `raw`
//   a directory, .dcm, .dicom, or a file with the DICOM preamble: the DICOM
//                             series (dicom_reader.h; needs GDCM at build time)
// Throws VolumeError on any problem.
Volume load_volume(const std::string &path, const RawParams &raw = RawParams{});

// True if `location` contains a printf-style %d or %0Nd conversion.
bool is_series_pattern(const std::string &location);

// Expands a %d / %0Nd pattern into the names of the existing files, in order:
// index 0 (or 1 when 0 does not exist) and on while consecutive files exist.
// A location without a conversion expands to itself.  Throws VolumeError when
// no file matches, or for a malformed pattern (several conversions, %s, ...).
std::vector<std::string> expand_series(const std::string &pattern);

// Loads every file of a series (see expand_series).  All time steps must have
// the same dimensions; their windows are unified (lowest low, highest high) so
// one transfer function means the same values in every step.
std::vector<Volume> load_series(const std::string &pattern, const RawParams &raw = RawParams{});

// Computes min/max, the automatic window and the non-finite count of `vol.data`
// and replaces non-finite voxels by min_value.  Throws VolumeError when no voxel
// is finite.  Every loader and dataset ends with it; exposed for tests and for
// code that builds volumes itself.
void finalize_volume(Volume &vol);

}  // namespace balance
