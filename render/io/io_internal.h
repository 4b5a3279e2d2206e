// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers shared by the volume readers (not part of the public interface).
// All of them throw VolumeError with the file name in the message.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/io/volume.h"

namespace balance::io_detail {

// Size of a regular file in bytes; throws when it is missing, a directory or
// cannot be opened.
uint64_t file_size(const std::string &path);

// Exactly `count` bytes at `offset` (the caller has checked the file length).
std::vector<uint8_t> read_file_range(const std::string &path, uint64_t offset, uint64_t count);

// Inflates the gzip (or zlib) stream that starts at `offset` and returns its
// first `out_bytes` bytes; throws when the stream is corrupt or shorter.
// Concatenated gzip members are read as one stream.
std::vector<uint8_t> inflate_file_range(const std::string &path, uint64_t offset, uint64_t out_bytes);

// Offset just after the `lines`-th newline at or after `offset`.
uint64_t skip_lines(const std::string &path, uint64_t offset, uint64_t lines);

// Converts `count` packed samples to float.  `big_endian` is the byte order of
// `src`; bytes are swapped when it differs from the host's.
void convert_samples(const uint8_t *src, size_t count, VoxelType type, bool big_endian, float *dst);

// nx*ny*nz after checking every size is >= 1 and the product is below
// kMaxVolumeVoxels.  `what` names the source in the message.
uint64_t checked_voxel_count(int64_t nx, int64_t ny, int64_t nz, const std::string &what);

// Bytes of nx*ny*nz samples of `type`, with the same checks.
uint64_t checked_data_bytes(int64_t nx, int64_t ny, int64_t nz, VoxelType type, const std::string &what);

std::string to_lower(std::string s);
bool ends_with_ci(const std::string &s, const std::string &suffix);
std::string trim(const std::string &s);
// Directory part of a path ("." when it has none).
std::string directory_of(const std::string &path);

// The readers behind load_volume (each returns a finalized volume).
Volume load_nifti(const std::string &path);
Volume load_nrrd(const std::string &path);
Volume load_raw(const std::string &path, const RawParams &raw);

// One non-empty line of a text format with '#' comments ("value r g b a",
// "t azimuth elevation distance"): its whitespace-separated fields and
// "NAME:LINE" for messages.
struct FieldLine {
  std::string where;
  std::vector<std::string> tokens;
};
std::vector<FieldLine> split_field_lines(const std::string &text, const std::string &name);

// A whole token as a number (strtod syntax); false for anything else, a token
// with a NUL inside included (strtod stops there: fuzz_camera_path read "1\0" "3"
// as 1).
bool parse_number(const std::string &tok, double &out);

// `s` for an error message: control bytes (a NUL included, which would end the
// message's what()) shown as '?'; other bytes, UTF-8 included, as they are.
std::string shown(const std::string &s);

}  // namespace balance::io_detail
