// SPDX-License-Identifier: LGPL-2.1-or-later
// The loaders on real volumes from Debian packages (tests/data/fetch.sh).
// Expected figures were computed independently of this code, by a few lines of
// Python (struct + gzip) reading the headers and samples of each file:
// dimensions, pixdim, raw sums and selected voxels, and the window as the
// sorted values at ranks floor(0.005 (n-1)) and ceil(0.995 (n-1)).
#include <cmath>

#include "io_test_util.h"
#include "render/io/volume.h"

using balance::load_volume;
using balance::RawParams;
using balance::Volume;
using balance::VolumeError;
using balance::VoxelType;

namespace {

double sum(const Volume &v) {
  double s = 0;
  for (float x : v.data) s += x;
  return s;
}

}  // namespace

TEST(RealVolumes, BrainsmallThroughDetachedNrrdHeader) {
  REQUIRE_CACHE_FILE(nhdr, "brainsmall.nhdr");
  REQUIRE_CACHE_FILE(den, "brainsmall.den");
  const Volume v = load_volume(nhdr);
  EXPECT_EQ(v.nx, 128);
  EXPECT_EQ(v.ny, 128);
  EXPECT_EQ(v.nz, 84);
  EXPECT_EQ(v.spacing, glm::vec3(1, 1, 1));
  EXPECT_EQ(v.min_value, 0.0f);
  EXPECT_EQ(v.max_value, 202.0f);
  EXPECT_EQ(sum(v), 19284185.0);
  EXPECT_EQ(v.at(64, 64, 42), 65.0f);
  EXPECT_EQ(v.at(10, 100, 20), 2.0f);
  EXPECT_EQ(v.window_low, 0.0f);
  EXPECT_EQ(v.window_high, 117.0f);
  EXPECT_EQ(v.non_finite, 0u);
}

TEST(RealVolumes, BrainsmallAsRawWithHeaderSkipMatchesNrrd) {
  REQUIRE_CACHE_FILE(nhdr, "brainsmall.nhdr");
  REQUIRE_CACHE_FILE(den, "brainsmall.den");
  RawParams raw;
  raw.nx = 128;
  raw.ny = 128;
  raw.nz = 84;
  raw.type = VoxelType::u8;
  raw.header_skip = 62;
  const Volume a = load_volume(den, raw);
  const Volume b = load_volume(nhdr);
  EXPECT_EQ(a.data, b.data);

  // The same bytes must not load without the header skip: 62 bytes too many.
  raw.header_skip = 0;
  iotest::expect_error<VolumeError>([&] { load_volume(den, raw); },
                                    {"brainsmall.den", "1376318 bytes", "needs 1376256"});
}

TEST(RealVolumes, BrainsmallAsAttachedGzipNrrd) {
  REQUIRE_CACHE_FILE(den, "brainsmall.den");
  iotest::TempDir tmp;
  const iotest::Bytes all = iotest::read_file(den);
  const iotest::Bytes samples(all.begin() + 62, all.end());
  const std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 128 128 84\nencoding: gzip\n\n";
  const std::string path = tmp.file("brain.nrrd");
  iotest::write_file(path, iotest::concat(iotest::Bytes(header.begin(), header.end()), iotest::gzip_bytes(samples)));
  const Volume v = load_volume(path);
  ASSERT_EQ(v.data.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(v.data[i], float(samples[i])) << i;
}

TEST(RealVolumes, ItkT1NiftiGzIsInt16Anisotropic) {
  REQUIRE_CACHE_FILE(path, "KmeansTest_T1UCharRaw.nii.gz");
  const Volume v = load_volume(path);
  EXPECT_EQ(v.nx, 128);
  EXPECT_EQ(v.ny, 128);
  EXPECT_EQ(v.nz, 62);
  EXPECT_EQ(v.spacing, glm::vec3(2, 2, 3));
  EXPECT_EQ(v.min_value, 0.0f);
  EXPECT_EQ(v.max_value, 255.0f);
  EXPECT_EQ(sum(v), 19533798.0);
  EXPECT_EQ(v.at(64, 64, 31), 97.0f);
  EXPECT_EQ(v.window_low, 0.0f);
  EXPECT_EQ(v.window_high, 187.0f);
}

TEST(RealVolumes, NibabelBigEndianAnatomical) {
  REQUIRE_CACHE_FILE(path, "anatomical.nii");
  const Volume v = load_volume(path);
  EXPECT_EQ(v.nx, 33);
  EXPECT_EQ(v.ny, 41);
  EXPECT_EQ(v.nz, 25);
  EXPECT_EQ(v.spacing, glm::vec3(2, 2, 2));
  // Byte-swapped wrongly, 10712 (0x29D8) would read as -10199 (0xD829).
  EXPECT_EQ(v.at(0, 0, 0), 10712.0f);
  EXPECT_EQ(v.at(1, 0, 0), 10463.0f);
  EXPECT_EQ(v.at(1, 2, 1), 5215.0f);
  EXPECT_EQ(v.at(16, 20, 12), 11881.0f);
  EXPECT_EQ(v.min_value, -610.0f);
  EXPECT_EQ(v.max_value, 30393.0f);
  EXPECT_EQ(sum(v), 284166082.0);
  EXPECT_EQ(v.window_low, 750.0f);
  EXPECT_EQ(v.window_high, 13016.0f);
}

TEST(RealVolumes, NibabelFunctionalAppliesSclSlopeAndTakesFirstVolume) {
  REQUIRE_CACHE_FILE(path, "functional.nii");
  const Volume v = load_volume(path);
  // 17x21x3x20: the first of 20 time points.
  EXPECT_EQ(v.nx, 17);
  EXPECT_EQ(v.ny, 21);
  EXPECT_EQ(v.nz, 3);
  EXPECT_EQ(v.spacing, glm::vec3(4, 4, 8));
  // scl_slope 0.075407, scl_inter 3100.76: raw 11980 -> 4004.137.
  EXPECT_NEAR(v.at(0, 0, 0), 4004.1372, 1e-2);
  EXPECT_NEAR(v.at(8, 10, 1), 3865.7654, 1e-2);
  EXPECT_NEAR(v.min_value, 762.5424, 1e-2);
  EXPECT_NEAR(v.max_value, 5538.0659, 1e-2);
  EXPECT_NEAR(v.window_low, 1435.4742, 1e-2);
  EXPECT_NEAR(v.window_high, 4975.9067, 1e-2);
}

TEST(RealVolumes, NibabelExample4dTakesFirstVolume) {
  REQUIRE_CACHE_FILE(path, "example4d.nii.gz");
  const Volume v = load_volume(path);
  EXPECT_EQ(v.nx, 128);
  EXPECT_EQ(v.ny, 96);
  EXPECT_EQ(v.nz, 24);
  EXPECT_FLOAT_EQ(v.spacing.x, 2.0f);
  EXPECT_FLOAT_EQ(v.spacing.y, 2.0f);
  EXPECT_NEAR(v.spacing.z, 2.2f, 1e-5);
  EXPECT_EQ(v.min_value, 0.0f);
  EXPECT_EQ(v.max_value, 1162.0f);
  EXPECT_EQ(sum(v), 50994397.0);
  EXPECT_EQ(v.at(64, 48, 12), 265.0f);
  EXPECT_EQ(v.window_low, 0.0f);
  EXPECT_EQ(v.window_high, 729.0f);
}

TEST(RealVolumes, TruncatedCopiesFailClearly) {
  REQUIRE_CACHE_FILE(anat, "anatomical.nii");
  REQUIRE_CACHE_FILE(t1, "KmeansTest_T1UCharRaw.nii.gz");
  iotest::TempDir tmp;
  iotest::Bytes a = iotest::read_file(anat);
  a.resize(a.size() / 2);
  iotest::write_file(tmp.file("half.nii"), a);
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("half.nii")); },
                                    {"half.nii", "truncated", "67650 bytes"});
  iotest::Bytes g = iotest::read_file(t1);
  g.resize(g.size() / 2);
  iotest::write_file(tmp.file("half.nii.gz"), g);
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("half.nii.gz")); }, {"half.nii.gz", "voxel data"});
}
