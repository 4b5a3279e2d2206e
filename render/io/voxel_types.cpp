// SPDX-License-Identifier: LGPL-2.1-or-later
// Sample types: names, sizes, and conversion of packed samples to float.
// Integer types convert exactly up to 24 bits of magnitude (float's mantissa);
// 32-bit integers and doubles round to the nearest float.
#include <cstring>
#include <limits>

#include "render/io/io_internal.h"

namespace balance {

size_t voxel_type_size(VoxelType type) {
  switch (type) {
    case VoxelType::u8:
    case VoxelType::i8:
      return 1;
    case VoxelType::i16:
    case VoxelType::u16:
      return 2;
    case VoxelType::f32:
    case VoxelType::i32:
    case VoxelType::u32:
      return 4;
    case VoxelType::f64:
      return 8;
  }
  return 1;
}

const char *voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::u8:
      return "u8";
    case VoxelType::i16:
      return "i16";
    case VoxelType::u16:
      return "u16";
    case VoxelType::f32:
      return "f32";
    case VoxelType::i8:
      return "i8";
    case VoxelType::i32:
      return "i32";
    case VoxelType::u32:
      return "u32";
    case VoxelType::f64:
      return "f64";
  }
  return "?";
}

const std::vector<VoxelTypeSpelling> &voxel_type_spellings() {
  static const std::vector<VoxelTypeSpelling> spellings = {
      {"u8", VoxelType::u8},       {"uint8", VoxelType::u8},    {"uchar", VoxelType::u8},   {"i8", VoxelType::i8},
      {"int8", VoxelType::i8},     {"i16", VoxelType::i16},     {"int16", VoxelType::i16},  {"short", VoxelType::i16},
      {"u16", VoxelType::u16},     {"uint16", VoxelType::u16},  {"ushort", VoxelType::u16}, {"i32", VoxelType::i32},
      {"int32", VoxelType::i32},   {"u32", VoxelType::u32},     {"uint32", VoxelType::u32}, {"f32", VoxelType::f32},
      {"float", VoxelType::f32},   {"float32", VoxelType::f32}, {"f64", VoxelType::f64},    {"double", VoxelType::f64},
      {"float64", VoxelType::f64},
  };
  return spellings;
}

VoxelType voxel_type_from_string(const std::string &name) {
  const std::string n = io_detail::to_lower(io_detail::trim(name));
  for (const VoxelTypeSpelling &s : voxel_type_spellings())
    if (n == s.name) return s.type;
  throw VolumeError("unknown voxel type '" + name + "'; expected one of u8, i8, i16, u16, i32, u32, f32, f64");
}

namespace io_detail {
namespace {

bool host_is_big_endian() {
  const uint16_t probe = 1;
  uint8_t first;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

template <typename T>
void convert_typed(const uint8_t *src, size_t count, bool swap, float *dst) {
  constexpr size_t N = sizeof(T);
  uint8_t bytes[N];
  for (size_t i = 0; i < count; ++i) {
    const uint8_t *p = src + i * N;
    if (swap) {
      for (size_t b = 0; b < N; ++b) bytes[b] = p[N - 1 - b];
      p = bytes;
    }
    T v;
    std::memcpy(&v, p, N);
    dst[i] = static_cast<float>(v);
  }
}

}  // namespace

void convert_samples(const uint8_t *src, size_t count, VoxelType type, bool big_endian, float *dst) {
  const bool swap = voxel_type_size(type) > 1 && big_endian != host_is_big_endian();
  switch (type) {
    case VoxelType::u8:
      convert_typed<uint8_t>(src, count, false, dst);
      break;
    case VoxelType::i8:
      convert_typed<int8_t>(src, count, false, dst);
      break;
    case VoxelType::i16:
      convert_typed<int16_t>(src, count, swap, dst);
      break;
    case VoxelType::u16:
      convert_typed<uint16_t>(src, count, swap, dst);
      break;
    case VoxelType::i32:
      convert_typed<int32_t>(src, count, swap, dst);
      break;
    case VoxelType::u32:
      convert_typed<uint32_t>(src, count, swap, dst);
      break;
    case VoxelType::f32:
      convert_typed<float>(src, count, swap, dst);
      break;
    case VoxelType::f64:
      convert_typed<double>(src, count, swap, dst);
      break;
  }
}

uint64_t checked_voxel_count(int64_t nx, int64_t ny, int64_t nz, const std::string &what) {
  if (nx < 1 || ny < 1 || nz < 1)
    throw VolumeError(what + ": dimensions " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                      std::to_string(nz) + " are invalid; every size must be at least 1");
  // Multiply stepwise so that a corrupt header cannot overflow the product.
  const uint64_t limit = kMaxVolumeVoxels;
  const uint64_t x = uint64_t(nx), y = uint64_t(ny), z = uint64_t(nz);
  if (x > limit || y > limit / x || z > limit / (x * y))
    throw VolumeError(what + ": dimensions " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                      std::to_string(nz) + " exceed the limit of " + std::to_string(limit) +
                      " voxels (a corrupt header?)");
  return x * y * z;
}

uint64_t checked_data_bytes(int64_t nx, int64_t ny, int64_t nz, VoxelType type, const std::string &what) {
  return checked_voxel_count(nx, ny, nz, what) * voxel_type_size(type);
}

}  // namespace io_detail
}  // namespace balance
