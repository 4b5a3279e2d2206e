// SPDX-License-Identifier: LGPL-2.1-or-later
// NIfTI-1 reader on top of nifticlib (nifti1_io.h): single-file .nii and
// .nii.gz, and .hdr/.img pairs.
//
// nifticlib decodes the header (byte order, dims, datatype, pixdim, scaling,
// the image file and offset of a pair).  The voxel bytes are read here, not by
// nifti_image_load: nifticlib silently replaces NaN/Inf floats by 0, which for
// data with negative values (CT) is a visible tissue value, while our policy
// (finalize_volume) counts them and maps them to the volume minimum, the same
// for every format.  This file also turns each way a file can be wrong into a
// readable message (nifticlib only prints to stderr and returns NULL), checks
// lengths before reading, converts the types to float and applies the value
// scaling v' = scl_slope * v + scl_inter (when scl_slope is finite and
// non-zero, as the NIfTI-1 standard says).  Files with more than three dimensions (time series, vector
// data): the first 3-D volume (t = 0, u = 0, ...) is returned.  Spacing is
// |pixdim[1..3]|; a zero or non-finite pixdim counts as 1.
#include <nifti1_io.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <memory>

#include "render/io/io_internal.h"
#include "render/io/nifti_header.h"

namespace balance::io_detail {
namespace {

struct NiftiImageDeleter {
  void operator()(nifti_image *nim) const { nifti_image_free(nim); }
};
using NiftiImagePtr = std::unique_ptr<nifti_image, NiftiImageDeleter>;

// nifti_image::byteorder of big-endian files (nifti1_io.h defines MSB_FIRST = 2
// only for the library's own compilation unit).
constexpr int kMsbFirst = 2;

uint32_t bswap32(uint32_t v) { return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24); }

VoxelType voxel_type_of(const std::string &path, int datatype) {
  switch (datatype) {
    case DT_UINT8:
      return VoxelType::u8;
    case DT_INT8:
      return VoxelType::i8;
    case DT_INT16:
      return VoxelType::i16;
    case DT_UINT16:
      return VoxelType::u16;
    case DT_INT32:
      return VoxelType::i32;
    case DT_UINT32:
      return VoxelType::u32;
    case DT_FLOAT32:
      return VoxelType::f32;
    case DT_FLOAT64:
      return VoxelType::f64;
    default:
      break;
  }
  const char *name = nifti_datatype_to_string(datatype);
  throw VolumeError(path + ": NIfTI datatype " + std::to_string(datatype) + " (" + (name ? name : "unknown") +
                    ") is not supported; expected a scalar type: uint8, int8, int16, uint16, "
                    "int32, uint32, float32 or float64");
}

}  // namespace

void check_nifti1_header(const uint8_t *hdr, size_t size, const std::string &path, bool is_pair_header) {
  if (size < kNifti1HeaderBytes)
    throw VolumeError(path + ": " + std::to_string(size) + " bytes, too short for a NIfTI-1 header (348 bytes)");
  uint32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, hdr, 4);
  const uint32_t swapped = bswap32(sizeof_hdr);
  if (sizeof_hdr == 540 || swapped == 540)
    throw VolumeError(path +
                      ": is a NIfTI-2 file; only NIfTI-1 is supported "
                      "(convert it, e.g. with nibabel or nifti_tool)");
  if (sizeof_hdr != 348 && swapped != 348)
    throw VolumeError(path + ": not a NIfTI-1 file: header size field is " + std::to_string(sizeof_hdr) +
                      ", expected 348");
  // dim[0] and dim[1..3], in the file's byte order (found from sizeof_hdr).
  const bool swap = sizeof_hdr != 348;
  int16_t dim[4];
  for (int i = 0; i < 4; ++i) {
    uint16_t d;
    std::memcpy(&d, hdr + 40 + 2 * i, 2);
    if (swap) d = uint16_t((d >> 8) | (d << 8));
    dim[i] = int16_t(d);
  }
  if (dim[0] < 1 || dim[0] > 7)
    throw VolumeError(path + ": NIfTI dim[0] (number of dimensions) is " + std::to_string(dim[0]) +
                      ", expected 1 to 7");
  for (int i = 1; i <= std::min<int>(dim[0], 3); ++i)
    if (dim[i] < 1)
      throw VolumeError(path + ": NIfTI dim[" + std::to_string(i) + "] is " + std::to_string(dim[i]) +
                        ", expected a size of at least 1");
  const char *magic = reinterpret_cast<const char *>(hdr + 344);
  // A .hdr may be "ni1" or ANALYZE 7.5 (no magic); nifticlib reads both.
  if (!is_pair_header && std::memcmp(magic, "n+1", 4) != 0) {
    std::string shown;
    for (int i = 0; i < 3; ++i) shown += std::isprint(static_cast<unsigned char>(magic[i])) ? magic[i] : '?';
    throw VolumeError(path + ": bad NIfTI-1 magic '" + shown + "', expected 'n+1'");
  }
  // The datatype before nifticlib sees it: it rejects unknown codes only with a
  // line on stderr (once per file; a flood while fuzzing) and a NULL.
  uint16_t datatype;
  std::memcpy(&datatype, hdr + 70, 2);
  if (swap) datatype = uint16_t((datatype >> 8) | (datatype << 8));
  voxel_type_of(path, int16_t(datatype));
}

namespace {

// Reads the fixed 348-byte header (through zlib, which also reads plain files)
// and checks it.
void check_header(const std::string &path, bool is_pair_header) {
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) throw VolumeError(path + ": cannot open");
  unsigned char hdr[kNifti1HeaderBytes];
  int got = gzread(gz, hdr, sizeof hdr);
  gzclose(gz);
  if (got < 0) throw VolumeError(path + ": cannot read (corrupt gzip data?)");
  check_nifti1_header(hdr, size_t(got), path, is_pair_header);
}

float positive_or_one(float v) {
  v = std::fabs(v);
  return (std::isfinite(v) && v > 0) ? v : 1.0f;
}

}  // namespace

Volume load_nifti(const std::string &path) {
  file_size(path);  // missing file / directory: clear message before nifticlib
  const bool is_pair_header = ends_with_ci(path, ".hdr") || ends_with_ci(path, ".hdr.gz");
  check_header(path, is_pair_header);

  // nifticlib reports problems on stderr only; we report them as exceptions.
  nifti_set_debug_level(0);
  NiftiImagePtr nim(nifti_image_read(path.c_str(), 0));
  if (!nim) throw VolumeError(path + ": nifticlib cannot read the NIfTI-1 header (corrupt header?)");

  const VoxelType type = voxel_type_of(path, nim->datatype);
  if (nim->nbyper != int(voxel_type_size(type)))
    throw VolumeError(path + ": bitpix/datatype mismatch (" + std::to_string(nim->nbyper) + " bytes per voxel for " +
                      voxel_type_name(type) + ")");
  const uint64_t voxels = checked_voxel_count(nim->nx, nim->ny, nim->nz, path);
  const uint64_t bytes = voxels * voxel_type_size(type);

  const std::string image = nim->iname ? nim->iname : path;
  if (image != path) {
    try {
      file_size(image);
    } catch (const VolumeError &e) {
      throw VolumeError(path + ": image file of the header pair: " + e.what());
    }
  }
  const uint64_t offset = nim->iname_offset > 0 ? uint64_t(nim->iname_offset) : 0;
  const std::string dims = std::to_string(nim->nx) + "x" + std::to_string(nim->ny) + "x" + std::to_string(nim->nz) +
                           " " + voxel_type_name(type);
  // The first 3-D volume (t = 0, u = 0, ...) of a file with more dimensions.
  std::vector<uint8_t> raw;
  if (ends_with_ci(image, ".gz")) {
    try {
      raw = inflate_file_range(image, 0, offset + bytes);
    } catch (const VolumeError &e) {
      throw VolumeError(std::string(e.what()) + "; cannot read " + std::to_string(bytes) + " bytes of voxel data (" +
                        dims + ") from offset " + std::to_string(offset));
    }
    raw.erase(raw.begin(), raw.begin() + long(offset));
  } else {
    const uint64_t size = file_size(image);
    if (size < offset + bytes)
      throw VolumeError(image + ": file is " + std::to_string(size) + " bytes, but " + dims + " needs " +
                        std::to_string(bytes) + " bytes from offset " + std::to_string(offset) + " (file truncated?)");
    raw = read_file_range(image, offset, bytes);
  }

  Volume vol;
  vol.nx = nim->nx;
  vol.ny = nim->ny;
  vol.nz = nim->nz;
  vol.spacing = glm::vec3(positive_or_one(nim->dx), positive_or_one(nim->dy), positive_or_one(nim->dz));
  vol.source = path;
  vol.data.resize(voxels);
  convert_samples(raw.data(), voxels, type, nim->byteorder == kMsbFirst, vol.data.data());

  const float slope = nim->scl_slope, inter = nim->scl_inter;
  if (std::isfinite(slope) && slope != 0.0f) {
    const float off = std::isfinite(inter) ? inter : 0.0f;
    if (slope != 1.0f || off != 0.0f)
      for (float &v : vol.data) v = slope * v + off;
  }
  finalize_volume(vol);
  return vol;
}

}  // namespace balance::io_detail
