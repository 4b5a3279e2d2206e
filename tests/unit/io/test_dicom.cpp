// SPDX-License-Identifier: LGPL-2.1-or-later
// The DICOM series reader on synthetic series written with GDCM: voxel
// values after the rescale, spacing, slice order by position (not by name or
// InstanceNumber), the window, and the errors for gaps, duplicates, truncated
// and corrupt files, several series in a directory, and what is not supported.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dicom_test_util.h"
#include "io_test_util.h"
#include "render/io/dicom_preflight.h"
#include "render/io/dicom_reader.h"
#include "render/io/dicom_slices.h"
#include "render/io/volume.h"

using balance::load_volume;
using balance::Volume;
using balance::VolumeError;
using balance::io_detail::DicomSlice;
using balance::io_detail::order_slices;
using dicomtest::Slice;

namespace {

constexpr int kN = 16, kSlices = 8;

// Stored value of voxel (x, y) of slice k: distinct everywhere, negative too.
int16_t stored(int x, int y, int k) { return int16_t(x + kN * y + kN * kN * k - 1000); }

Slice ct_slice(int k) {
  Slice s;
  std::vector<int16_t> v;
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) v.push_back(stored(x, y, k));
  s.pixels = dicomtest::samples(v);
  s.position = std::vector<double>{-20.0, 15.0, 10.0 + 2.5 * k};
  s.slope = 2.0;
  s.intercept = -1024.0;
  s.sop_uid = "1.2.826.0.1.3680043.2.1125.2." + std::to_string(k + 1);
  return s;
}

// Slice k under a name and InstanceNumber that do not follow k.
std::string shuffled_name(int k) { return "IM" + std::to_string((k * 5 + 3) % kSlices); }

void write_ct_series(const iotest::TempDir &dir, int slices = kSlices) {
  for (int k = 0; k < slices; ++k) {
    Slice s = ct_slice(k);
    s.instance_number = (k * 3 + 1) % slices + 1;
    dicomtest::write_slice(dir.file(shuffled_name(k)), s);
  }
}

float hu(int x, int y, int k) { return 2.0f * float(stored(x, y, k)) - 1024.0f; }

void expect_ct_volume(const Volume &v, int slices = kSlices) {
  ASSERT_EQ(v.nx, kN);
  ASSERT_EQ(v.ny, kN);
  ASSERT_EQ(v.nz, slices);
  for (int k = 0; k < slices; ++k)
    for (int y = 0; y < kN; ++y)
      for (int x = 0; x < kN; ++x) ASSERT_EQ(v.at(x, y, k), hu(x, y, k)) << x << "," << y << "," << k;
}

}  // namespace

TEST(Dicom, SeriesSortedByPositionRescaledToHu) {
  ASSERT_TRUE(balance::io_detail::dicom_supported());
  iotest::TempDir tmp;
  write_ct_series(tmp);
  const Volume v = load_volume(tmp.path());
  expect_ct_volume(v);
  // PixelSpacing is "row spacing \ column spacing": y 0.8, x 0.7; z from the positions.
  EXPECT_FLOAT_EQ(v.spacing.x, 0.7f);
  EXPECT_FLOAT_EQ(v.spacing.y, 0.8f);
  EXPECT_FLOAT_EQ(v.spacing.z, 2.5f);
  EXPECT_EQ(v.source, tmp.path());
  EXPECT_EQ(v.non_finite, 0u);
  EXPECT_EQ(v.min_value, hu(0, 0, 0));
  EXPECT_EQ(v.max_value, hu(kN - 1, kN - 1, kSlices - 1));

  // The window is the one every format gets (finalize_volume of the same voxels).
  Volume same;
  same.nx = same.ny = kN;
  same.nz = kSlices;
  same.data = v.data;
  balance::finalize_volume(same);
  EXPECT_EQ(v.window_low, same.window_low);
  EXPECT_EQ(v.window_high, same.window_high);
  EXPECT_LT(v.window_low, v.window_high);

  // One file of the series loads the whole series, and so does a name without
  // an extension (the DICM preamble) through load_volume's dispatch.
  expect_ct_volume(load_volume(tmp.file(shuffled_name(3))));
  std::filesystem::copy_file(tmp.file(shuffled_name(0)), tmp.file("slice.dcm"));
  std::filesystem::remove(tmp.file(shuffled_name(0)));
  expect_ct_volume(load_volume(tmp.file("slice.dcm")));
}

TEST(Dicom, OrderFollowsTheSliceNormal) {
  // Rows along -y: the normal r x c is -z, so the slice at the highest z
  // comes first.
  iotest::TempDir down;
  for (int k = 0; k < 4; ++k) {
    Slice s = ct_slice(k);
    s.orientation = std::vector<double>{1, 0, 0, 0, -1, 0};
    s.position = std::vector<double>{0, 0, 50.0 - 3.0 * k};
    dicomtest::write_slice(down.file("a" + std::to_string(3 - k)), s);
  }
  Volume v = load_volume(down.path());
  expect_ct_volume(v, 4);
  EXPECT_FLOAT_EQ(v.spacing.z, 3.0f);

  // Oblique stack (columns tilted 30 degrees about x), positions rounded to
  // 0.01 mm as scanners write them: ordered along n = (0, -sin, cos), spacing 1.25.
  iotest::TempDir oblique;
  const double c = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  for (int k = 0; k < 5; ++k) {
    Slice s = ct_slice(k);
    s.orientation = std::vector<double>{1, 0, 0, 0, c, s30};
    const double d = 1.25 * k;
    s.position = std::vector<double>{5.0, std::round(100 * (-s30 * d)) / 100, std::round(100 * (c * d)) / 100};
    dicomtest::write_slice(oblique.file("b" + std::to_string((k + 2) % 5)), s);
  }
  v = load_volume(oblique.path());
  expect_ct_volume(v, 5);
  EXPECT_NEAR(v.spacing.z, 1.25f, 0.01f);
}

TEST(Dicom, SampleTypesAndStoredBits) {
  struct Case {
    int bits_allocated, bits_stored, representation;
    std::vector<uint8_t> pixels;
    std::vector<float> expected;
  };
  const std::vector<Case> cases = {
      {8, 8, 0, {0, 7, 200, 255}, {0, 7, 200, 255}},
      {8, 8, 1, {0x80, 0xff, 0, 0x7f}, {-128, -1, 0, 127}},
      {16, 16, 0, dicomtest::samples<uint16_t>({0, 1, 40000, 65535}), {0, 1, 40000, 65535}},
      {16, 16, 1, dicomtest::samples<int16_t>({-32768, -1, 0, 32767}), {-32768, -1, 0, 32767}},
      // 12 bits stored in 16, garbage (an overlay) in the top 4 bits: masked,
      // and sign-extended for signed data.
      {16, 12, 1, dicomtest::samples<uint16_t>({0xf800, 0x1fff, 0xa001, 0x07ff}), {-2048, -1, 1, 2047}},
      {16, 12, 0, dicomtest::samples<uint16_t>({0xf800, 0x1fff, 0xa001, 0x07ff}), {2048, 4095, 1, 2047}},
  };
  for (const Case &c : cases) {
    iotest::TempDir tmp;
    Slice s;
    s.columns = 2;
    s.rows = 2;
    s.bits_allocated = c.bits_allocated;
    s.bits_stored = c.bits_stored;
    s.pixel_representation = c.representation;
    s.pixels = c.pixels;
    s.slice_thickness = 3.5;
    dicomtest::write_slice(tmp.file("one.dcm"), s);
    const Volume v = load_volume(tmp.path());
    EXPECT_EQ(v.data, c.expected) << c.bits_allocated << "/" << c.bits_stored << "/" << c.representation;
    EXPECT_EQ(v.nz, 1);
    EXPECT_FLOAT_EQ(v.spacing.z, 3.5f);  // one slice: SliceThickness
  }
}

TEST(Dicom, MissingSliceAndUnevenSpacingAreRejected) {
  iotest::TempDir gap;
  for (int k = 0; k < kSlices; ++k)
    if (k != 4) dicomtest::write_slice(gap.file(shuffled_name(k)), ct_slice(k));
  iotest::expect_error<VolumeError>([&] { load_volume(gap.path()); },
                                    {gap.path(), "gap of 5 mm", shuffled_name(3), shuffled_name(5), "2.5 mm apart",
                                     "about 1 slice(s) missing", "evenly spaced"});

  iotest::TempDir uneven;
  const double z[] = {0, 2, 4, 6, 7.2, 9.2, 11.2};
  for (int k = 0; k < 7; ++k) {
    Slice s = ct_slice(k);
    s.position = std::vector<double>{0, 0, z[k]};
    dicomtest::write_slice(uneven.file("u" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(uneven.path()); },
                                    {"uneven slice spacing", "u3", "u4", "median 2 mm"});

  iotest::TempDir twice;
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    s.position = std::vector<double>{0, 0, k == 2 ? 2.5 : 2.5 * k};
    dicomtest::write_slice(twice.file("t" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(twice.path()); },
                                    {"t1 and ", "t2", "same position", "several acquisitions"});

  iotest::TempDir tilt;
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    s.position = std::vector<double>{0, 1.5 * k, 2.5 * k};
    dicomtest::write_slice(tilt.file("g" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(tilt.path()); }, {"g1", "shifted in its plane", "gantry tilt"});
}

TEST(Dicom, TruncatedCorruptAndUnreadableFiles) {
  iotest::TempDir cut;
  write_ct_series(cut);
  const std::string victim = cut.file(shuffled_name(2));
  iotest::Bytes bytes = iotest::read_file(victim);
  bytes.resize(bytes.size() - 100);
  iotest::write_file(victim, bytes);
  iotest::expect_error<VolumeError>([&] { load_volume(cut.path()); }, {victim, "truncated"});

  // A header cut short inside the data elements.
  iotest::TempDir header;
  write_ct_series(header, 3);
  const std::string broken = header.file(shuffled_name(1));
  bytes = iotest::read_file(broken);
  bytes.resize(200);
  iotest::write_file(broken, bytes);
  iotest::expect_error<VolumeError>([&] { load_volume(header.path()); }, {broken});

  // Garbage behind the preamble: an error naming the file, not a skipped slice.
  iotest::TempDir garbage;
  write_ct_series(garbage, 3);
  iotest::Bytes junk(128, 0);
  for (char c : std::string("DICM")) junk.push_back(uint8_t(c));
  for (int i = 0; i < 300; ++i) junk.push_back(uint8_t(i * 37 + 11));
  iotest::write_file(garbage.file("junk.dcm"), junk);
  iotest::expect_error<VolumeError>([&] { load_volume(garbage.path()); }, {"junk.dcm"});
  // Given one file of the series, the junk beside it does not matter.
  expect_ct_volume(load_volume(garbage.file(shuffled_name(0))), 3);

  // Other files in the directory are skipped.
  iotest::TempDir extra;
  write_ct_series(extra);
  iotest::write_text(extra.file("README.txt"), "scanner export\n");
  expect_ct_volume(load_volume(extra.path()));

  iotest::TempDir empty;
  iotest::expect_error<VolumeError>([&] { load_volume(empty.path()); }, {empty.path(), "no files"});
  iotest::write_text(empty.file("notes.txt"), "nothing here\n");
  iotest::expect_error<VolumeError>([&] { load_volume(empty.path()); }, {"no DICOM image series", "1 not DICOM"});
  iotest::expect_error<VolumeError>([&] { load_volume(empty.file("missing.dcm")); }, {"missing.dcm", "no such file"});
}

TEST(Dicom, TwoSeriesInOneDirectory) {
  iotest::TempDir tmp;
  write_ct_series(tmp);
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    s.series_uid = "1.2.826.0.1.3680043.2.1125.1.2";
    s.series_number = 7;
    s.series_description = "scout";
    s.sop_uid = "1.2.826.0.1.3680043.2.1125.4." + std::to_string(k + 1);
    dicomtest::write_slice(tmp.file("scout" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.path()); },
                                    {"2 DICOM series", "1.2.826.0.1.3680043.2.1125.1.1 (8 files",
                                     "1.2.826.0.1.3680043.2.1125.1.2 (3 files", "\"scout\"", "give one file"});
  // A file of a series picks that series.
  expect_ct_volume(load_volume(tmp.file("scout1")), 3);
  expect_ct_volume(load_volume(tmp.file(shuffled_name(5))));
}

TEST(Dicom, UnsupportedContentIsNamed) {
  iotest::TempDir nopos;
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    if (k == 1) s.position.reset();
    dicomtest::write_slice(nopos.file("p" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(nopos.path()); }, {"p1", "ImagePositionPatient"});

  iotest::TempDir sizes;
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    if (k == 2) {
      s.columns = 8;
      s.pixels.resize(8 * kN * 2);
    }
    dicomtest::write_slice(sizes.file("z" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(sizes.path()); }, {"z2", "8x16", "same size"});

  iotest::TempDir colour;
  Slice rgb;
  rgb.columns = rgb.rows = 2;
  rgb.samples_per_pixel = 3;
  rgb.photometric = "RGB";
  rgb.bits_allocated = rgb.bits_stored = 8;
  rgb.pixel_representation = 0;
  rgb.pixels = iotest::Bytes(12, 100);
  dicomtest::write_slice(colour.file("rgb.dcm"), rgb);
  iotest::expect_error<VolumeError>([&] { load_volume(colour.path()); }, {"rgb.dcm", "3 samples per pixel"});

  iotest::TempDir orient;
  for (int k = 0; k < 3; ++k) {
    Slice s = ct_slice(k);
    if (k == 2) s.orientation = std::vector<double>{0, 1, 0, 0, 0, 1};
    dicomtest::write_slice(orient.file("o" + std::to_string(k)), s);
  }
  iotest::expect_error<VolumeError>([&] { load_volume(orient.path()); }, {"different orientation", "o2"});
}

TEST(DicomSlices, RoundedPositionsPassAndTheMeanIsTheSpacing) {
  // 0.625 mm slices written with one decimal: gaps of 0.6 and 0.7 mm.
  std::vector<DicomSlice> slices;
  for (int k = 0; k < 16; ++k) {
    DicomSlice s;
    s.file = "f" + std::to_string(k);
    s.position = {0.0, 0.0, std::round(6.25 * (15 - k)) / 10.0};
    s.orientation = {1, 0, 0, 0, 1, 0};
    slices.push_back(s);
  }
  const auto stack = order_slices(slices, 0.5, 1.0, "test");
  ASSERT_EQ(stack.order.size(), 16u);
  for (size_t k = 0; k < 16; ++k) EXPECT_EQ(stack.order[k], 15 - k);
  EXPECT_NEAR(stack.spacing, 0.625, 0.01);

  slices.resize(1);
  EXPECT_EQ(order_slices(slices, 0.5, 4.0, "test").spacing, 4.0);
}

TEST(Dicom, HeadersGdcmWouldAbortOnAreErrors) {
  // Debian's GDCM asserts on these; the reader must answer with a message.
  iotest::TempDir zero;
  Slice s = ct_slice(0);
  s.slope = 0.0;
  dicomtest::write_slice(zero.file("a.dcm"), s);
  iotest::expect_error<VolumeError>([&] { load_volume(zero.path()); }, {"a.dcm", "RescaleSlope", "non-zero"});

  iotest::TempDir half;
  s = ct_slice(0);
  s.slope.reset();
  dicomtest::write_slice(half.file("a.dcm"), s);
  iotest::expect_error<VolumeError>([&] { load_volume(half.path()); }, {"RescaleIntercept", "without RescaleSlope"});

  // A VR the image reader's attributes cannot take (PlanarConfiguration is
  // US) is an error; one in a module it does not read (PatientName) is not.
  iotest::TempDir vr;
  s = ct_slice(0);
  s.extra = {{0x0028, 0x0006, gdcm::VR::LO, "0"}};
  dicomtest::write_slice(vr.file("a.dcm"), s);
  iotest::expect_error<VolumeError>([&] { load_volume(vr.path()); }, {"a.dcm", "0028|0006", "VR LO", "US"});
  iotest::TempDir sloppy;
  s = ct_slice(0);
  s.extra = {{0x0010, 0x0010, gdcm::VR::CS, "ANON"}};
  dicomtest::write_slice(sloppy.file("a.dcm"), s);
  EXPECT_EQ(load_volume(sloppy.path()).nz, 1);

  iotest::TempDir bits;
  s = ct_slice(0);
  s.bits_allocated = 12;
  dicomtest::write_slice(bits.file("a.dcm"), s);
  iotest::expect_error<VolumeError>([&] { load_volume(bits.path()); }, {"BitsAllocated 12", "not supported"});

  iotest::TempDir seven;  // fuzz_dicom's regress-8-bits-7-stored
  s = ct_slice(0);
  s.bits_allocated = 8;
  s.bits_stored = 7;
  s.pixel_representation = 0;
  s.pixels.resize(kN * kN);
  dicomtest::write_slice(seven.file("a.dcm"), s);
  iotest::expect_error<VolumeError>([&] { load_volume(seven.path()); }, {"BitsAllocated 8, BitsStored 7"});
}

TEST(DicomPreflight, LengthsVrsAndPrefix) {
  using balance::io_detail::dicom_file_problem;
  iotest::TempDir tmp;
  dicomtest::write_slice(tmp.file("a.dcm"), ct_slice(0));
  const iotest::Bytes good = iotest::read_file(tmp.file("a.dcm"));
  EXPECT_EQ(dicom_file_problem(good.data(), good.size()), "");

  // Find (0028,0010) Rows (explicit VR little endian: tag, "US", length 2).
  const uint8_t rows_tag[] = {0x28, 0x00, 0x10, 0x00, 'U', 'S'};
  const auto at = std::search(good.begin(), good.end(), std::begin(rows_tag), std::end(rows_tag)) - good.begin();
  ASSERT_LT(size_t(at), good.size());

  iotest::Bytes bad = good;
  bad[size_t(at) + 4] = 'L';  // "LS" is no VR: GDCM would guess a 4-byte length
  EXPECT_NE(dicom_file_problem(bad.data(), bad.size()).find("no valid VR"), std::string::npos);

  bad = good;
  bad[size_t(at) + 6] = 0xff;  // a length past the end of the file
  bad[size_t(at) + 7] = 0xff;
  EXPECT_NE(dicom_file_problem(bad.data(), bad.size()).find("past the end of the file"), std::string::npos);

  bad = good;
  bad.resize(bad.size() - 10);  // the pixel data cut short
  EXPECT_NE(dicom_file_problem(bad.data(), bad.size()).find("(7FE0,0010) claims 512 bytes"), std::string::npos);

  bad = good;
  bad[128] = 'X';
  EXPECT_NE(dicom_file_problem(bad.data(), bad.size()).find("no DICM prefix"), std::string::npos);
  EXPECT_NE(dicom_file_problem(good.data(), 100).find("shorter than"), std::string::npos);
}

// Real files from python3-pydicom (tests/data/fetch.sh).  The expected figures
// were computed independently (a few lines of Python reading the elements and
// samples, sorting by ImagePositionPatient along the normal).
TEST(DicomReal, CtSeriesInPositionNotNameOrder) {
  REQUIRE_CACHE_FILE(dir, "pydicom-ct5n");
  const Volume v = load_volume(dir);
  ASSERT_EQ(v.nx, 16);
  ASSERT_EQ(v.ny, 16);
  ASSERT_EQ(v.nz, 5);
  EXPECT_FLOAT_EQ(v.spacing.x, 0.488281f);
  EXPECT_FLOAT_EQ(v.spacing.y, 0.488281f);
  EXPECT_NEAR(v.spacing.z, 2.5f, 1e-3f);
  EXPECT_EQ(v.min_value, -888.0f);  // HU: stored values with RescaleIntercept -1024
  EXPECT_EQ(v.max_value, 85.0f);
  double sum = 0;
  for (float x : v.data) sum += x;
  EXPECT_EQ(sum, -177320.0);
  // File 3353 is the lowest slice, 2062 (the first name) the highest.
  EXPECT_EQ(v.at(0, 0, 0), -33.0f);
  EXPECT_EQ(v.at(3, 5, 2), 50.0f);
  EXPECT_EQ(v.at(15, 15, 4), -729.0f);
  EXPECT_EQ(load_volume(dir + "/2693").data, v.data);
}

TEST(DicomReal, EveryEncodingGivesTheSameVoxels) {
  REQUIRE_CACHE_FILE(native, "pydicom-mr");
  const Volume ref = load_volume(native);
  ASSERT_EQ(ref.nx, 64);
  ASSERT_EQ(ref.ny, 64);
  ASSERT_EQ(ref.nz, 1);
  EXPECT_FLOAT_EQ(ref.spacing.x, 0.3125f);
  EXPECT_EQ(ref.min_value, 127.0f);
  EXPECT_EQ(ref.max_value, 2145.0f);
  EXPECT_EQ(ref.at(0, 0, 0), 905.0f);
  double sum = 0;
  for (float x : ref.data) sum += x;
  EXPECT_EQ(sum, 2125338.0);
  for (const char *name : {"pydicom-mr-bigendian", "pydicom-mr-rle", "pydicom-mr-jpeg-ls", "pydicom-mr-jpeg2000"}) {
    REQUIRE_CACHE_FILE(dir, name);
    const Volume v = load_volume(dir);
    EXPECT_EQ(v.data, ref.data) << name;
    EXPECT_EQ(v.window_low, ref.window_low) << name;
    EXPECT_EQ(v.window_high, ref.window_high) << name;
  }

  REQUIRE_CACHE_FILE(ct, "pydicom-ct-small/CT_small.dcm");
  const Volume c = load_volume(ct);
  EXPECT_EQ(c.nx * c.ny * c.nz, 128 * 128);
  EXPECT_EQ(c.min_value, -896.0f);
  EXPECT_EQ(c.max_value, 1167.0f);
  sum = 0;
  for (float x : c.data) sum += x;
  EXPECT_EQ(sum, -1950906.0);
}
