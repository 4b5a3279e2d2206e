// SPDX-License-Identifier: LGPL-2.1-or-later
// Headerless volumes, dispatch by name, voxel type names, and %d time series.
#include "io_test_util.h"
#include "render/io/volume.h"

using balance::expand_series;
using balance::is_series_pattern;
using balance::load_series;
using balance::load_volume;
using balance::RawParams;
using balance::Volume;
using balance::VolumeError;
using balance::VoxelType;
using iotest::Bytes;

namespace {

RawParams params(int nx, int ny, int nz, VoxelType t) {
  RawParams p;
  p.nx = nx;
  p.ny = ny;
  p.nz = nz;
  p.type = t;
  return p;
}

}  // namespace

TEST(Raw, TypesEndiannessSkipAndSpacing) {
  iotest::TempDir tmp;
  iotest::write_file(tmp.file("a.raw"), iotest::pack<int16_t>({-5, 300, 7, 8}, true));
  RawParams p = params(2, 2, 1, VoxelType::i16);
  p.big_endian = true;
  p.spacing = glm::vec3(1, 2, 3);
  Volume v = load_volume(tmp.file("a.raw"), p);
  EXPECT_EQ(v.data, (std::vector<float>{-5, 300, 7, 8}));
  EXPECT_EQ(v.spacing, glm::vec3(1, 2, 3));

  iotest::write_file(tmp.file("b.dat"), iotest::concat(Bytes(16, 9), iotest::pack<float>({0.5f, 2.5f})));
  RawParams q = params(2, 1, 1, VoxelType::f32);
  q.header_skip = 16;
  EXPECT_EQ(load_volume(tmp.file("b.dat"), q).data, (std::vector<float>{0.5f, 2.5f}));

  iotest::write_file(tmp.file("c.raw"), iotest::pack<uint16_t>({65535, 1}));
  EXPECT_EQ(load_volume(tmp.file("c.raw"), params(2, 1, 1, VoxelType::u16)).data, (std::vector<float>{65535, 1}));
  iotest::write_file(tmp.file("d.raw"), Bytes{0, 255});
  EXPECT_EQ(load_volume(tmp.file("d.raw"), params(2, 1, 1, VoxelType::u8)).data, (std::vector<float>{0, 255}));
}

TEST(Raw, SizeMismatchNamesTheNumbers) {
  iotest::TempDir tmp;
  iotest::write_file(tmp.file("a.raw"), Bytes(1000, 1));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("a.raw"), params(10, 10, 11, VoxelType::u8)); },
                                    {"a.raw", "1000 bytes", "10x10x11 u8", "needs 1100 bytes", "truncated"});
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("a.raw"), params(10, 10, 10, VoxelType::i16)); },
                                    {"a.raw", "needs 2000 bytes"});
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("a.raw"), params(9, 10, 10, VoxelType::u8)); },
                                    {"a.raw", "needs 900 bytes", "wrong dimensions"});
}

TEST(Raw, MissingDimsAndMissingFile) {
  iotest::TempDir tmp;
  iotest::write_file(tmp.file("a.raw"), Bytes(8, 1));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("a.raw")); },
                                    {"a.raw", "needs its dimensions", "0x0x0"});
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("none.raw"), params(2, 2, 2, VoxelType::u8)); },
                                    {"none.raw", "no such file"});
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("x.vol")); }, {"x.vol", "no such file"});
  iotest::write_file(tmp.file("x.vol"), Bytes(8, 1));
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("x.vol")); },
                                    {"x.vol", "unknown volume format", ".nrrd"});
  iotest::expect_error<VolumeError>([&] { load_volume(""); }, {"empty location"});
}

TEST(Raw, NanInFloatData) {
  iotest::TempDir tmp;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  iotest::write_file(tmp.file("n.raw"), iotest::pack<float>({nan, -1.0f, 2.0f, nan}));
  const Volume v = load_volume(tmp.file("n.raw"), params(4, 1, 1, VoxelType::f32));
  EXPECT_EQ(v.non_finite, 2u);
  EXPECT_EQ(v.data, (std::vector<float>{-1, -1, 2, -1}));
}

TEST(VoxelTypes, NamesRoundTrip) {
  for (VoxelType t : {VoxelType::u8, VoxelType::i16, VoxelType::u16, VoxelType::f32, VoxelType::i8, VoxelType::i32,
                      VoxelType::u32, VoxelType::f64})
    EXPECT_EQ(balance::voxel_type_from_string(balance::voxel_type_name(t)), t);
  EXPECT_EQ(balance::voxel_type_from_string("Float"), VoxelType::f32);
  EXPECT_EQ(balance::voxel_type_from_string("uint16"), VoxelType::u16);
  EXPECT_EQ(balance::voxel_type_size(VoxelType::f64), 8u);
  iotest::expect_error<VolumeError>([] { balance::voxel_type_from_string("rgb"); }, {"'rgb'", "u8"});
}

TEST(Series, PatternDetection) {
  EXPECT_TRUE(is_series_pattern("a/step%d.nrrd"));
  EXPECT_TRUE(is_series_pattern("a/step%04d.nrrd"));
  EXPECT_FALSE(is_series_pattern("a/step.nrrd"));
  EXPECT_FALSE(is_series_pattern("a/100%%d.nrrd"));
}

TEST(Series, ExpandsFromZeroOrOneWithPadding) {
  iotest::TempDir tmp;
  for (int i = 0; i < 3; ++i) iotest::write_file(tmp.file("s" + std::to_string(i) + ".raw"), Bytes(1));
  iotest::write_file(tmp.file("s4.raw"), Bytes(1));  // after a gap: not part of the series
  EXPECT_EQ(expand_series(tmp.file("s%d.raw")),
            (std::vector<std::string>{tmp.file("s0.raw"), tmp.file("s1.raw"), tmp.file("s2.raw")}));
  for (int i = 1; i <= 2; ++i) iotest::write_file(tmp.file("t_00" + std::to_string(i) + ".nrrd"), Bytes(1));
  EXPECT_EQ(expand_series(tmp.file("t_%03d.nrrd")),
            (std::vector<std::string>{tmp.file("t_001.nrrd"), tmp.file("t_002.nrrd")}));
  iotest::write_file(tmp.file("100%_0.raw"), Bytes(1));
  EXPECT_EQ(expand_series(tmp.file("100%%_%d.raw")), (std::vector<std::string>{tmp.file("100%_0.raw")}));
  EXPECT_EQ(expand_series(tmp.file("plain.raw")), (std::vector<std::string>{tmp.file("plain.raw")}));
}

TEST(Series, Errors) {
  iotest::TempDir tmp;
  iotest::expect_error<VolumeError>([&] { expand_series(tmp.file("none%d.raw")); },
                                    {"no file of the series", tmp.file("none0.raw"), tmp.file("none1.raw")});
  iotest::expect_error<VolumeError>([&] { expand_series(tmp.file("a%s.raw")); }, {"unsupported conversion '%s'"});
  iotest::expect_error<VolumeError>([&] { expand_series(tmp.file("a%d_%d.raw")); }, {"more than one %d"});
  iotest::expect_error<VolumeError>([&] { expand_series(tmp.file("a%")); }, {"unsupported conversion"});
}

TEST(Series, LoadsStepsWithCommonWindow) {
  iotest::TempDir tmp;
  iotest::write_file(tmp.file("v0.raw"), Bytes{0, 10});
  iotest::write_file(tmp.file("v1.raw"), Bytes{5, 50});
  const std::vector<Volume> steps = load_series(tmp.file("v%d.raw"), params(2, 1, 1, VoxelType::u8));
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[1].data, (std::vector<float>{5, 50}));
  for (const Volume &v : steps) {
    EXPECT_EQ(v.window_low, 0.0f);
    EXPECT_EQ(v.window_high, 50.0f);
  }
  // A step of another size.
  iotest::write_file(tmp.file("w0.nrrd"), Bytes{});
  const std::string h = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 1 1\nencoding: raw\n\n";
  iotest::write_file(tmp.file("w0.nrrd"), iotest::concat(Bytes(h.begin(), h.end()), Bytes{1, 2}));
  const std::string h2 = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 2 1\nencoding: raw\n\n";
  iotest::write_file(tmp.file("w1.nrrd"), iotest::concat(Bytes(h2.begin(), h2.end()), Bytes{1, 2}));
  iotest::expect_error<VolumeError>([&] { load_series(tmp.file("w%d.nrrd")); },
                                    {"w1.nrrd", "1x2x1 differs from the first time step", "2x1x1"});
}
