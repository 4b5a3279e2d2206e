// SPDX-License-Identifier: LGPL-2.1-or-later
// Headerless volumes: the caller gives dimensions, sample type, byte order and
// the number of header bytes to skip.  The file must hold exactly that much:
// a headerless file has nothing else to check, so a length that does not match
// is the only hint of wrong dimensions or a wrong type.
#include "render/io/io_internal.h"

namespace balance::io_detail {

Volume load_raw(const std::string &path, const RawParams &raw) {
  if (!raw.has_dims())
    throw VolumeError(path + ": a headerless volume needs its dimensions; got " + std::to_string(raw.nx) + "x" +
                      std::to_string(raw.ny) + "x" + std::to_string(raw.nz) + " (set nx, ny, nz and the voxel type)");
  if (!(raw.spacing.x > 0 && raw.spacing.y > 0 && raw.spacing.z > 0))
    throw VolumeError(path + ": voxel spacing must be positive");

  const uint64_t size = file_size(path);
  const uint64_t data_bytes = checked_data_bytes(raw.nx, raw.ny, raw.nz, raw.type, path);
  const uint64_t expected = raw.header_skip + data_bytes;
  if (size != expected) {
    const std::string dims = std::to_string(raw.nx) + "x" + std::to_string(raw.ny) + "x" + std::to_string(raw.nz) +
                             " " + voxel_type_name(raw.type);
    throw VolumeError(path + ": file is " + std::to_string(size) + " bytes, but " + dims + " after a " +
                      std::to_string(raw.header_skip) + "-byte header needs " + std::to_string(expected) + " bytes (" +
                      (size < expected ? "file truncated, or" : "") + " wrong dimensions, type or header skip?)");
  }

  const std::vector<uint8_t> bytes = read_file_range(path, raw.header_skip, data_bytes);
  Volume vol;
  vol.nx = raw.nx;
  vol.ny = raw.ny;
  vol.nz = raw.nz;
  vol.spacing = raw.spacing;
  vol.source = path;
  vol.data.resize(vol.voxel_count());
  convert_samples(bytes.data(), vol.data.size(), raw.type, raw.big_endian, vol.data.data());
  finalize_volume(vol);
  return vol;
}

}  // namespace balance::io_detail
