// SPDX-License-Identifier: LGPL-2.1-or-later
// NIfTI-1 reader on synthetic files written by io_test_util.h's header writer:
// each supported type, byte order, scaling, 4-D, and every broken-file path.
#include <cmath>
#include <limits>

#include "io_test_util.h"
#include "render/io/nifti_header.h"
#include "render/io/volume.h"

using balance::load_volume;
using balance::Volume;
using balance::VolumeError;
using iotest::Bytes;
using iotest::NiftiSpec;

namespace {

NiftiSpec spec_3d(int nx, int ny, int nz, int16_t datatype, int16_t bitpix) {
  NiftiSpec s;
  s.dim[0] = 3;
  s.dim[1] = int16_t(nx);
  s.dim[2] = int16_t(ny);
  s.dim[3] = int16_t(nz);
  s.datatype = datatype;
  s.bitpix = bitpix;
  return s;
}

template <typename T>
std::string write_nifti(const iotest::TempDir &tmp, const std::string &name, const NiftiSpec &s,
                        const std::vector<T> &values) {
  const std::string path = tmp.file(name);
  iotest::write_file(path, iotest::concat(iotest::nifti_header(s), iotest::pack(values, s.big_endian)));
  return path;
}

}  // namespace

TEST(Nifti, EachTypeConvertsToFloat) {
  iotest::TempDir tmp;
  const std::vector<float> expect = {0, 1, 2, 3, 4, 5, 6, 7};
  auto check = [&](const std::string &path) {
    const Volume v = load_volume(path);
    EXPECT_EQ(v.nx, 2);
    EXPECT_EQ(v.ny, 2);
    EXPECT_EQ(v.nz, 2);
    EXPECT_EQ(v.data, expect) << path;
  };
  check(write_nifti<uint8_t>(tmp, "u8.nii", spec_3d(2, 2, 2, 2, 8), {0, 1, 2, 3, 4, 5, 6, 7}));
  check(write_nifti<int16_t>(tmp, "i16.nii", spec_3d(2, 2, 2, 4, 16), {0, 1, 2, 3, 4, 5, 6, 7}));
  check(write_nifti<uint16_t>(tmp, "u16.nii", spec_3d(2, 2, 2, 512, 16), {0, 1, 2, 3, 4, 5, 6, 7}));
  check(write_nifti<int32_t>(tmp, "i32.nii", spec_3d(2, 2, 2, 8, 32), {0, 1, 2, 3, 4, 5, 6, 7}));
  check(write_nifti<float>(tmp, "f32.nii", spec_3d(2, 2, 2, 16, 32), {0, 1, 2, 3, 4, 5, 6, 7}));
  check(write_nifti<double>(tmp, "f64.nii", spec_3d(2, 2, 2, 64, 64), {0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(Nifti, SignedAndLargeValuesSurvive) {
  iotest::TempDir tmp;
  const Volume a = load_volume(write_nifti<int16_t>(tmp, "a.nii", spec_3d(2, 1, 1, 4, 16), {-32768, 32767}));
  EXPECT_EQ(a.data, (std::vector<float>{-32768, 32767}));
  const Volume b = load_volume(write_nifti<uint16_t>(tmp, "b.nii", spec_3d(2, 1, 1, 512, 16), {0, 65535}));
  EXPECT_EQ(b.data, (std::vector<float>{0, 65535}));
}

TEST(Nifti, BigEndianFloatAndInt16) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(3, 1, 1, 16, 32);
  s.big_endian = true;
  EXPECT_EQ(load_volume(write_nifti<float>(tmp, "be.nii", s, {1.5f, -2.25f, 1e6f})).data,
            (std::vector<float>{1.5f, -2.25f, 1e6f}));
  NiftiSpec t = spec_3d(2, 1, 1, 4, 16);
  t.big_endian = true;
  EXPECT_EQ(load_volume(write_nifti<int16_t>(tmp, "be16.nii", t, {258, -2})).data, (std::vector<float>{258, -2}));
}

TEST(Nifti, SclSlopeAndInterApplied) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(3, 1, 1, 4, 16);
  s.scl_slope = 0.5f;
  s.scl_inter = -10.0f;
  EXPECT_EQ(load_volume(write_nifti<int16_t>(tmp, "s.nii", s, {0, 4, 100})).data, (std::vector<float>{-10, -8, 40}));
  // scl_slope 0 means "no scaling" in NIfTI-1.
  s.scl_slope = 0.0f;
  s.scl_inter = 5.0f;
  EXPECT_EQ(load_volume(write_nifti<int16_t>(tmp, "z.nii", s, {0, 4, 100})).data, (std::vector<float>{0, 4, 100}));
}

TEST(Nifti, SpacingFromPixdimWithFallback) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(2, 1, 1, 2, 8);
  s.pixdim[1] = 0.5f;
  s.pixdim[2] = -2.0f;  // negative: the length counts
  s.pixdim[3] = 0.0f;   // invalid: unit spacing
  EXPECT_EQ(load_volume(write_nifti<uint8_t>(tmp, "p.nii", s, {1, 2})).spacing, glm::vec3(0.5f, 2.0f, 1.0f));
}

TEST(Nifti, FourDimensionalTakesFirstVolume) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(2, 1, 1, 2, 8);
  s.dim[0] = 4;
  s.dim[4] = 3;
  const Volume v = load_volume(write_nifti<uint8_t>(tmp, "t.nii", s, {1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(v.data, (std::vector<float>{1, 2}));
}

TEST(Nifti, GzipCompressed) {
  iotest::TempDir tmp;
  const NiftiSpec s = spec_3d(4, 2, 1, 512, 16);
  const Bytes raw = iotest::concat(iotest::nifti_header(s), iotest::pack<uint16_t>({1, 2, 3, 4, 5, 6, 7, 800}));
  iotest::write_file(tmp.file("c.nii.gz"), iotest::gzip_bytes(raw));
  EXPECT_EQ(load_volume(tmp.file("c.nii.gz")).data, (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 800}));
}

TEST(Nifti, NanVoxelsReplacedByMinimumAndCounted) {
  iotest::TempDir tmp;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Volume v = load_volume(write_nifti<float>(tmp, "n.nii", spec_3d(5, 1, 1, 16, 32), {3, nan, 7, inf, -inf}));
  EXPECT_EQ(v.non_finite, 3u);
  EXPECT_EQ(v.min_value, 3.0f);
  EXPECT_EQ(v.max_value, 7.0f);
  EXPECT_EQ(v.data, (std::vector<float>{3, 3, 7, 3, 3}));
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_nifti<float>(tmp, "all.nii", spec_3d(2, 1, 1, 16, 32), {nan, nan}));
      },
      {"all.nii", "no finite voxel"});
}

TEST(Nifti, TruncatedFile) {
  iotest::TempDir tmp;
  const NiftiSpec s = spec_3d(10, 10, 10, 4, 16);
  iotest::write_file(tmp.file("t.nii"), iotest::concat(iotest::nifti_header(s), Bytes(1500, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("t.nii")); },
                                    {"t.nii", "1852 bytes", "needs 2000 bytes", "truncated"});
  iotest::write_file(tmp.file("h.nii"), Bytes(100, 0));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("h.nii")); },
                                    {"h.nii", "too short for a NIfTI-1 header"});
  const Bytes full = iotest::concat(iotest::nifti_header(s), Bytes(1500, 0));
  iotest::write_file(tmp.file("t.nii.gz"), iotest::gzip_bytes(full));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("t.nii.gz")); },
                                    {"t.nii.gz", "2000 bytes of voxel data"});
}

TEST(Nifti, BadMagicAndHeaderSize) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(2, 1, 1, 2, 8);
  s.magic[0] = 'x';
  iotest::write_file(tmp.file("m.nii"), iotest::concat(iotest::nifti_header(s), Bytes(2, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("m.nii")); }, {"m.nii", "magic", "n+1"});

  NiftiSpec t = spec_3d(2, 1, 1, 2, 8);
  t.sizeof_hdr = 123;
  iotest::write_file(tmp.file("s.nii"), iotest::concat(iotest::nifti_header(t), Bytes(2, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("s.nii")); },
                                    {"s.nii", "header size field is 123", "expected 348"});

  t.sizeof_hdr = 540;
  iotest::write_file(tmp.file("n2.nii"), iotest::concat(iotest::nifti_header(t), Bytes(600, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("n2.nii")); }, {"n2.nii", "NIfTI-2"});
}

TEST(Nifti, UnsupportedTypeAndBadDims) {
  iotest::TempDir tmp;
  // DT_COMPLEX64 = 32.
  iotest::write_file(tmp.file("c.nii"), iotest::concat(iotest::nifti_header(spec_3d(2, 1, 1, 32, 64)), Bytes(16, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("c.nii")); }, {"c.nii", "datatype 32", "not supported"});
  // DT_RGB24 = 128.
  iotest::write_file(tmp.file("rgb.nii"), iotest::concat(iotest::nifti_header(spec_3d(2, 1, 1, 128, 24)), Bytes(6, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("rgb.nii")); }, {"rgb.nii", "datatype 128"});
  // A code nifticlib does not know: the same message, not nifticlib's NULL.
  iotest::write_file(tmp.file("u.nii"), iotest::concat(iotest::nifti_header(spec_3d(2, 1, 1, 3333, 8)), Bytes(2, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("u.nii")); },
                                    {"u.nii", "datatype 3333", "not supported"});

  NiftiSpec z = spec_3d(2, 0, 1, 2, 8);
  iotest::write_file(tmp.file("z.nii"), iotest::concat(iotest::nifti_header(z), Bytes(2, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("z.nii")); }, {"z.nii", "dim[2] is 0"});
  NiftiSpec d0 = spec_3d(2, 1, 1, 2, 8);
  d0.dim[0] = 9;
  iotest::write_file(tmp.file("d0.nii"), iotest::concat(iotest::nifti_header(d0), Bytes(2, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("d0.nii")); }, {"d0.nii", "dim[0]", "is 9"});
  // Wrong dimensions for the data: 4x4x4 declared, 8 bytes present.
  iotest::write_file(tmp.file("w.nii"), iotest::concat(iotest::nifti_header(spec_3d(4, 4, 4, 2, 8)), Bytes(8, 0)));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("w.nii")); }, {"w.nii", "4x4x4 u8 needs 64 bytes"});
}

TEST(Nifti, MissingFileAndDirectory) {
  iotest::TempDir tmp;
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("nope.nii")); }, {"nope.nii", "no such file"});
  std::filesystem::create_directory(tmp.file("dir.nii"));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("dir.nii")); }, {"dir.nii", "directory"});
}

TEST(Nifti, HeaderImagePair) {
  iotest::TempDir tmp;
  NiftiSpec s = spec_3d(3, 1, 1, 4, 16);
  s.magic[1] = 'i';  // "ni1": header and image in two files
  s.vox_offset = 0;
  s.big_endian = true;
  iotest::write_file(tmp.file("pair.hdr"), iotest::nifti_header(s));
  iotest::write_file(tmp.file("pair.img"), iotest::pack<int16_t>({-1, 2, 300}, true));
  EXPECT_EQ(load_volume(tmp.file("pair.hdr")).data, (std::vector<float>{-1, 2, 300}));
  std::filesystem::remove(tmp.file("pair.img"));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("pair.hdr")); },
                                    {"pair.hdr", "image file", "pair.img", "no such file"});
}

// The header checks on bytes in memory (what fuzz/fuzz_nifti.cpp drives).
TEST(Nifti, HeaderChecksFromMemory) {
  const Bytes good = iotest::nifti_header(spec_3d(2, 2, 2, 2, 8));
  EXPECT_NO_THROW(balance::io_detail::check_nifti1_header(good.data(), good.size(), "m.nii", false));
  iotest::expect_error<VolumeError>([&] { balance::io_detail::check_nifti1_header(good.data(), 100, "m.nii", false); },
                                    {"m.nii", "100 bytes, too short"});
  NiftiSpec big = spec_3d(2, 2, 2, 2, 8);
  big.big_endian = true;
  big.dim[2] = 0;
  const Bytes bad = iotest::nifti_header(big);
  iotest::expect_error<VolumeError>(
      [&] { balance::io_detail::check_nifti1_header(bad.data(), bad.size(), "m.nii", false); },
      {"m.nii", "dim[2] is 0"});
}
