// SPDX-License-Identifier: LGPL-2.1-or-later
// NRRD reader on synthetic files: encodings, byte/line skip, detached headers,
// spacing fields, and each kind of broken header or data.
#include "io_test_util.h"
#include "render/io/nrrd_header.h"
#include "render/io/volume.h"

using balance::load_volume;
using balance::Volume;
using balance::VolumeError;
using iotest::Bytes;

namespace {

const std::vector<float> kRamp = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};  // 3x2x2

Bytes text_bytes(const std::string &s) { return Bytes(s.begin(), s.end()); }

std::string header(const std::string &fields) { return "NRRD0004\n" + fields; }

std::string write_attached(const iotest::TempDir &tmp, const std::string &name, const std::string &fields,
                           const Bytes &data) {
  const std::string path = tmp.file(name);
  iotest::write_file(path, iotest::concat(text_bytes(header(fields) + "\n"), data));
  return path;
}

Bytes ramp_u16(bool big) {
  std::vector<uint16_t> v;
  for (float f : kRamp) v.push_back(uint16_t(f * 1000));
  return iotest::pack(v, big);
}

std::vector<float> ramp_times(float k) {
  std::vector<float> v;
  for (float f : kRamp) v.push_back(f * k);
  return v;
}

const char *kU16Fields = "type: unsigned short\ndimension: 3\nsizes: 3 2 2\n";

}  // namespace

TEST(Nrrd, AttachedRawBothEndians) {
  iotest::TempDir tmp;
  for (bool big : {false, true}) {
    const std::string p = write_attached(
        tmp, big ? "b.nrrd" : "l.nrrd",
        std::string(kU16Fields) + "encoding: raw\nendian: " + (big ? "big" : "little") + "\n", ramp_u16(big));
    const Volume v = load_volume(p);
    EXPECT_EQ(v.nx, 3);
    EXPECT_EQ(v.ny, 2);
    EXPECT_EQ(v.nz, 2);
    EXPECT_EQ(v.data, ramp_times(1000)) << p;
  }
}

TEST(Nrrd, GzipAndZlibStreams) {
  iotest::TempDir tmp;
  const std::string f = std::string(kU16Fields) + "encoding: gzip\nendian: little\n";
  EXPECT_EQ(load_volume(write_attached(tmp, "g.nrrd", f, iotest::gzip_bytes(ramp_u16(false)))).data, ramp_times(1000));
  EXPECT_EQ(load_volume(write_attached(tmp, "z.nrrd", f, iotest::zlib_bytes(ramp_u16(false)))).data, ramp_times(1000));
}

TEST(Nrrd, ByteSkipAppliesAfterDecompressionForGzip) {
  iotest::TempDir tmp;
  const Bytes junk(10, 0xAB);
  const std::string f = std::string(kU16Fields) + "encoding: gzip\nendian: little\nbyte skip: 10\n";
  EXPECT_EQ(
      load_volume(write_attached(tmp, "g.nrrd", f, iotest::gzip_bytes(iotest::concat(junk, ramp_u16(false))))).data,
      ramp_times(1000));
}

TEST(Nrrd, ByteSkipMinusOneReadsTheTail) {
  iotest::TempDir tmp;
  const std::string f = std::string(kU16Fields) + "encoding: raw\nendian: little\nbyte skip: -1\n";
  EXPECT_EQ(load_volume(write_attached(tmp, "t.nrrd", f, iotest::concat(Bytes(37, 1), ramp_u16(false)))).data,
            ramp_times(1000));
  const std::string g = std::string(kU16Fields) + "encoding: gzip\nendian: little\nbyte skip: -1\n";
  iotest::expect_error<VolumeError>([&] { load_volume(write_attached(tmp, "g.nrrd", g, Bytes(4, 0))); },
                                    {"g.nrrd", "byte skip -1", "raw"});
}

TEST(Nrrd, DetachedHeaderWithRelativeDataFileLineAndByteSkip) {
  iotest::TempDir tmp;
  std::filesystem::create_directory(tmp.file("sub"));
  // Two text lines, then 5 bytes, then the samples.
  iotest::write_file(tmp.file("sub/data.bin"), iotest::concat(text_bytes("line one\nline two\nxxxxx"), ramp_u16(true)));
  iotest::write_text(tmp.file("d.nhdr"),
                     header(std::string(kU16Fields) + "encoding: raw\nendian: big\n"
                                                      "data file: sub/data.bin\nline skip: 2\nbyte skip: 5\n"));
  EXPECT_EQ(load_volume(tmp.file("d.nhdr")).data, ramp_times(1000));
  // Absolute data file, Windows line endings, ignorable fields and comments.
  iotest::write_text(tmp.file("a.nhdr"), "NRRD0005\r\n# a comment\r\ncontent: test\r\n" +
                                             std::string("type: uint16\r\n") +
                                             "dimension: 3\r\nsizes: 3 2 2\r\nkinds: domain domain domain\r\n"
                                             "space origin: (0,0,0)\r\nkey:=value with: colon\r\n"
                                             "encoding: raw\r\nendian: big\r\nlineskip: 2\r\nbyteskip: 5\r\n"
                                             "data file: " +
                                             tmp.file("sub/data.bin") + "\r\n");
  EXPECT_EQ(load_volume(tmp.file("a.nhdr")).data, ramp_times(1000));
}

TEST(Nrrd, DetachedGzipDataFile) {
  iotest::TempDir tmp;
  iotest::write_file(tmp.file("data.raw.gz"), iotest::gzip_bytes(ramp_u16(false)));
  iotest::write_text(tmp.file("g.nhdr"),
                     header(std::string(kU16Fields) + "encoding: gz\nendian: little\ndata file: ./data.raw.gz\n"));
  EXPECT_EQ(load_volume(tmp.file("g.nhdr")).data, ramp_times(1000));
}

TEST(Nrrd, TextEncodingAndTypes) {
  iotest::TempDir tmp;
  const std::string p = write_attached(tmp, "t.nrrd", "type: float\ndimension: 3\nsizes: 3 2 2\nencoding: text\n",
                                       text_bytes("0 1 2\n3, 4, 5\n6 7 8 9 10 11\n"));
  EXPECT_EQ(load_volume(p).data, kRamp);
  const std::string q = write_attached(tmp, "s.nrrd", "type: signed char\ndimension: 3\nsizes: 2 1 1\nencoding: raw\n",
                                       Bytes{0xFF, 0x7F});
  EXPECT_EQ(load_volume(q).data, (std::vector<float>{-1, 127}));
  const std::string d =
      write_attached(tmp, "d.nrrd", "type: double\ndimension: 3\nsizes: 2 1 1\nencoding: raw\nendian: little\n",
                     iotest::pack<double>({0.25, -8}));
  EXPECT_EQ(load_volume(d).data, (std::vector<float>{0.25f, -8.0f}));
  const std::string i =
      write_attached(tmp, "i.nrrd", "type: int\ndimension: 3\nsizes: 2 1 1\nencoding: raw\nendian: big\n",
                     iotest::pack<int32_t>({-70000, 5}, true));
  EXPECT_EQ(load_volume(i).data, (std::vector<float>{-70000, 5}));
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(tmp, "short.nrrd", "type: float\ndimension: 3\nsizes: 3 2 2\nencoding: text\n",
                                   text_bytes("1 2 3")));
      },
      {"short.nrrd", "5 bytes cannot hold 12 values"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(tmp, "few.nrrd", "type: float\ndimension: 3\nsizes: 3 2 2\nencoding: text\n",
                                   text_bytes("1          2           3         ")));
      },
      {"few.nrrd", "holds 3 values, expected 12"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(tmp, "nan.nrrd", "type: float\ndimension: 3\nsizes: 2 1 1\nencoding: text\n",
                                   text_bytes("1 x2")));
      },
      {"nan.nrrd", "'x2' (value 2) is not a number"});
}

TEST(Nrrd, SpacingsAndSpaceDirections) {
  iotest::TempDir tmp;
  const Bytes data(12, 1);
  const char *f = "type: uchar\ndimension: 3\nsizes: 3 2 2\nencoding: raw\n";
  EXPECT_EQ(load_volume(write_attached(tmp, "s.nrrd", std::string(f) + "spacings: 0.5 2 nan\n", data)).spacing,
            glm::vec3(0.5f, 2.0f, 1.0f));
  EXPECT_EQ(load_volume(write_attached(tmp, "d.nrrd",
                                       std::string(f) + "space: left-posterior-superior\n"
                                                        "space directions: (0,-1.5,0) (3, 0, 4) (0,0,0.25)\n",
                                       data))
                .spacing,
            glm::vec3(1.5f, 5.0f, 0.25f));
  EXPECT_EQ(load_volume(write_attached(tmp, "n.nrrd", f, data)).spacing, glm::vec3(1, 1, 1));
}

// Regression (fuzz_nrrd): a spacing that is a positive double but no positive
// float (1e300 became an infinite spacing, 1e-300 a zero one; a direction of
// length 1e39 too) takes unit spacing, as "nan" and 0 do.
TEST(Nrrd, SpacingsBeyondTheFloatRangeAreUnit) {
  iotest::TempDir tmp;
  const Bytes data(12, 1);
  const std::string f = "type: uchar\ndimension: 3\nsizes: 3 2 2\nencoding: raw\n";
  EXPECT_EQ(load_volume(write_attached(tmp, "s.nrrd", f + "spacings: 1e300 1e-300 0\n", data)).spacing,
            glm::vec3(1, 1, 1));
  EXPECT_EQ(load_volume(write_attached(tmp, "m.nrrd", f + "spacings: -1e300 3e38 -2\n", data)).spacing,
            glm::vec3(1, 3e38f, 2));
  EXPECT_EQ(load_volume(write_attached(tmp, "d.nrrd", f + "space directions: (1e39,0,0) (0,1e-50,0) (0,0,2)\n", data))
                .spacing,
            glm::vec3(1, 1, 2));
}

// Regression (fuzz_nrrd): a NUL inside a number ends strtol / strtod, not the
// token: "3\0" "9" is no size (it was read as 3), nor "2\0" "7" a spacing; the
// message shows the NUL as '?'.
TEST(Nrrd, NulInsideANumberIsNoNumber) {
  const std::string nul(1, '\0');
  const std::string sizes =
      header("type: uchar\ndimension: 3\nsizes: 3" + nul + "9 2 2\nencoding: raw\n\n") + std::string(12, 'x');
  iotest::expect_error<VolumeError>([&] { balance::io_detail::parse_nrrd_header(sizes, sizes.size(), "z.nrrd"); },
                                    {"z.nrrd:4", "sizes: '3?9' is not a positive integer"});
  const std::string spacing =
      header("type: uchar\ndimension: 3\nsizes: 3 2 2\nspacings: 2" + nul + "7 1 1\nencoding: raw\n\n") +
      std::string(12, 'x');
  iotest::expect_error<VolumeError>([&] { balance::io_detail::parse_nrrd_header(spacing, spacing.size(), "z.nrrd"); },
                                    {"z.nrrd:5", "spacings: '2?7' is not a number"});
}

TEST(Nrrd, TruncatedData) {
  iotest::TempDir tmp;
  const std::string raw = std::string(kU16Fields) + "encoding: raw\nendian: little\n";
  const Bytes full = ramp_u16(false);
  const Bytes part(full.begin(), full.begin() + 20);
  iotest::expect_error<VolumeError>([&] { load_volume(write_attached(tmp, "t.nrrd", raw, part)); },
                                    {"t.nrrd", "needs 24 bytes", "truncated"});
  const Bytes gz = iotest::gzip_bytes(ramp_u16(false));
  const Bytes gz_part(gz.begin(), gz.begin() + long(gz.size() / 2));
  const std::string gzf = std::string(kU16Fields) + "encoding: gzip\nendian: little\n";
  EXPECT_THROW(load_volume(write_attached(tmp, "g.nrrd", gzf, gz_part)), VolumeError);
  // Gzip stream complete but for fewer samples than the sizes say.
  const Bytes small = iotest::gzip_bytes(Bytes(10, 0));
  iotest::expect_error<VolumeError>([&] { load_volume(write_attached(tmp, "s.nrrd", gzf, small)); },
                                    {"s.nrrd", "ends after 10 decompressed bytes, expected 24"});
  const Bytes corrupt = {0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff};
  iotest::expect_error<VolumeError>([&] { load_volume(write_attached(tmp, "c.nrrd", gzf, corrupt)); },
                                    {"c.nrrd", "corrupt"});
}

TEST(Nrrd, WrongDimensionsAgainstFile) {
  iotest::TempDir tmp;
  // sizes say 4x4x4 u16 = 128 bytes; the file has 24.
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(tmp, "w.nrrd",
                                   "type: ushort\ndimension: 3\nsizes: 4 4 4\nencoding: raw\nendian: little\n",
                                   ramp_u16(false)));
      },
      {"w.nrrd", "4x4x4 u16", "needs 128 bytes"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(tmp, "c.nrrd", "type: uchar\ndimension: 3\nsizes: 3 2\nencoding: raw\n", Bytes(6)));
      },
      {"c.nrrd", "'sizes' has 2 entries, expected 3"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(
            write_attached(tmp, "4d.nrrd", "type: uchar\ndimension: 4\nsizes: 1 2 2 2\nencoding: raw\n", Bytes(8)));
      },
      {"4d.nrrd", "dimension is 4, expected 3"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(
            write_attached(tmp, "0.nrrd", "type: uchar\ndimension: 3\nsizes: 3 0 2\nencoding: raw\n", Bytes(8)));
      },
      {"0.nrrd", "'0' is not a positive integer"});
  iotest::expect_error<VolumeError>(
      [&] {
        load_volume(write_attached(
            tmp, "huge.nrrd", "type: uchar\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n", Bytes(8)));
      },
      {"huge.nrrd", "exceed the limit"});
}

TEST(Nrrd, BadHeaders) {
  iotest::TempDir tmp;
  auto expect_header_error = [&](const std::string &name, const std::string &text,
                                 std::initializer_list<std::string> parts) {
    iotest::write_text(tmp.file(name), text);
    iotest::expect_error<VolumeError>([&] { load_volume(tmp.file(name)); }, parts);
  };
  expect_header_error("magic.nrrd", "P5\n3 2\n255\n", {"magic.nrrd:1", "not a NRRD file", "'P5'"});
  expect_header_error("ver.nrrd", "NRRD0009\ntype: uchar\n", {"ver.nrrd:1", "unsupported NRRD version"});
  expect_header_error("type.nrrd", header("type: complex\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\nx"),
                      {"type.nrrd:2", "unknown type 'complex'"});
  expect_header_error("ll.nrrd", header("type: long long\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\nx"),
                      {"ll.nrrd:2", "64-bit"});
  expect_header_error("enc.nrrd", header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: bzip2\n\nx"),
                      {"enc.nrrd:5", "bzip2", "gzip"});
  expect_header_error("end.nrrd", header("type: short\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\nxx"),
                      {"end.nrrd", "missing 'endian'"});
  expect_header_error("notype.nrrd", header("dimension: 3\nsizes: 1 1 1\nencoding: raw\n\nx"),
                      {"notype.nrrd", "missing 'type'"});
  expect_header_error("noenc.nrrd", header("type: uchar\ndimension: 3\nsizes: 1 1 1\n\nx"),
                      {"noenc.nrrd", "missing 'encoding'"});
  expect_header_error("field.nrrd", header("type: uchar\ndimension: 3\nsizes: 1 1 1\nbyte skp: 4\nencoding: raw\n\nx"),
                      {"field.nrrd:5", "unknown field 'byte skp'"});
  expect_header_error("dup.nrrd", header("type: uchar\ntype: uchar\n"), {"dup.nrrd:3", "given twice"});
  expect_header_error("noc.nrrd", header("type uchar\n"), {"noc.nrrd:2", "expected 'field: value'"});
  expect_header_error("nodata.nhdr", header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"),
                      {"nodata.nhdr", "no 'data file'"});
  expect_header_error("missing.nhdr",
                      header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\ndata file: gone.raw\n"),
                      {"missing.nhdr", "gone.raw", "no such file"});
  expect_header_error("list.nhdr",
                      header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\ndata file: LIST\na.raw\n"),
                      {"list.nhdr", "LIST", "not supported"});
  expect_header_error(
      "dirs.nrrd",
      header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\nspace directions: (1,0,0) (0,1,0)\n\nx"),
      {"dirs.nrrd", "'space directions' has 2 entries"});
  expect_header_error("skip.nrrd", header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\nbyte skip: -5\n\nx"),
                      {"skip.nrrd:6", "byte skip '-5'"});
  expect_header_error("lines.nhdr",
                      header("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"
                             "line skip: 30\ndata file: lines.nhdr\n"),
                      {"lines.nhdr", "line skip 30 goes past the end"});
  expect_header_error("empty.nrrd", "", {"empty.nrrd", "empty file"});
}

TEST(Nrrd, BinaryFileWithoutHeaderEnd) {
  iotest::TempDir tmp;
  // "NRRD" magic, then 2 MiB without a blank line.
  Bytes b = text_bytes("NRRD0004\n");
  b.resize(2 << 20, 'a');
  iotest::write_file(tmp.file("big.nrrd"), b);
  iotest::expect_error<VolumeError>([&] { load_volume(tmp.file("big.nrrd")); }, {"big.nrrd", "1 MiB"});
}

// The header parser on bytes in memory (what fuzz/fuzz_nrrd.cpp drives): the
// same fields and errors as through a file, and the data offset.
TEST(Nrrd, HeaderFromMemory) {
  const std::string text = header(std::string(kU16Fields) + "endian: big\nencoding: raw\nbyte skip: 4\n\n") + "data";
  const balance::io_detail::NrrdHeader h = balance::io_detail::parse_nrrd_header(text, text.size() + 100, "m.nrrd");
  ASSERT_TRUE(h.type.has_value());
  EXPECT_EQ(*h.type, balance::VoxelType::u16);
  EXPECT_EQ(h.sizes, (std::vector<int64_t>{3, 2, 2}));
  EXPECT_EQ(h.endian, "big");
  EXPECT_EQ(h.byte_skip, 4);
  EXPECT_EQ(h.header_end, text.size() - 4);
  EXPECT_TRUE(h.has_data_after_header);
  iotest::expect_error<VolumeError>(
      [] { balance::io_detail::parse_nrrd_header("NRRD0004\ntype: uchar\n", 21, "m.nrrd"); },
      {"m.nrrd", "missing 'dimension' field"});
}
