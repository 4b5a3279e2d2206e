// SPDX-License-Identifier: LGPL-2.1-or-later
// Writes the committed binary seeds of four fuzz targets under DIR (run by hand
// when a format changes; the outputs are committed in fuzz/corpus):
//   rtp_depay/      key and delta frames of the real encoder, packed by
//                   rtpbalancepay's packer (whole slices, or fragments when a
//                   slice does not fit), in fuzz_rtp_depay's input format; also
//                   with a packet lost, the marker lost, and reordered; and
//                   regress-lost-frame-reordered (fuzz_rtp_depay's finding)
//   frame_request/  valid requests with each flag, and one of version 1
//   nifti/          small .nii files of several types and byte orders, scaled,
//                   4-D, with an extension, and one .nii.gz; and
//                   regress-constant-flt-max.nii (fuzz_nifti's finding)
//   dicom/          fuzz_dicom inputs: a 3-slice int16 series (12 bits stored,
//                   rescaled, files in reverse order), one uint8 slice, an
//                   implicit-VR series, and two series in one directory
//   usage: make_seeds DIR
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "codec/block_levels.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/rtp_format.h"
#include "codec/rtp_packetizer.h"
#include "control/frame_request.h"

namespace {
using Bytes = std::vector<uint8_t>;

void write(const std::string &path, const Bytes &bytes) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::fclose(f);
}

// One frame's payloads as rtpbalancepay makes them for `room` bytes.
std::vector<Bytes> packetize(const Bytes &frame, size_t room) {
  return balance::rtp_packetize(balance::parse_header(frame.data(), frame.size()), frame.data(), room);
}

// fuzz_rtp_depay's input: per packet a control byte (bit 0 marker, bits 3..5
// the timestamp step), its length, its payload.
struct Session {
  Bytes bytes;
  void add(const Bytes &payload, bool marker, int step) {
    bytes.push_back(static_cast<uint8_t>((marker ? 1 : 0) | (step << 3)));
    bytes.push_back(static_cast<uint8_t>(payload.size()));
    bytes.push_back(static_cast<uint8_t>(payload.size() >> 8));
    bytes.insert(bytes.end(), payload.begin(), payload.end());
  }
  // A frame's packets; `lose` drops one (-1: none), `last_marker` false loses the marker.
  void frame(const std::vector<Bytes> &packets, int lose = -1, bool last_marker = true) {
    for (size_t i = 0; i < packets.size(); ++i)
      if (static_cast<int>(i) != lose) add(packets[i], last_marker && i + 1 == packets.size(), i == 0 ? 1 : 0);
  }
};

Bytes pattern(int w, int h, int phase) {
  Bytes img(static_cast<size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t *p = &img[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = static_cast<uint8_t>(x * 7 + phase);
      p[1] = static_cast<uint8_t>(y * 5 + x * x / 3);
      p[2] = static_cast<uint8_t>((x ^ y) * 3 + phase);
      p[3] = 255;
    }
  return img;
}

void rtp_seeds(const std::string &dir) {
  int n = 0;
  for (auto [w, h] : {std::pair{8, 8}, {17, 9}, {32, 24}, {64, 48}}) {
    balance::Encoder enc(w, h);
    enc.set_slice_rows(1);
    Bytes levels(enc.block_count());
    for (size_t b = 0; b < levels.size(); ++b) levels[b] = static_cast<uint8_t>((b + n) % balance::kNumLevels);
    std::vector<Bytes> frames(3);
    for (int i = 0; i < 3; ++i)
      enc.encode(pattern(w, h, 3 * i).data(), static_cast<size_t>(w) * 4, levels.data(), 0.5f, i == 0, frames[i]);
    // Whole slices in few packets, and fragments of every slice.
    for (size_t room : {size_t{1400}, balance::kPacketHeaderSize + balance::kChunkHeaderSize + 24}) {
      Session clean, lossy, reordered;
      for (int i = 0; i < 3; ++i) {
        const std::vector<Bytes> packets = packetize(frames[i], room);
        clean.frame(packets);
        lossy.frame(packets, i == 1 ? 0 : -1, i != 2);
      }
      const std::vector<Bytes> first = packetize(frames[0], room), second = packetize(frames[1], room);
      reordered.frame(first);
      if (second.size() > 1) reordered.add(second.back(), true, 1);
      reordered.frame(second);
      reordered.add(first.front(), false, 0);  // late: dropped
      const std::string base = dir + "/" + std::to_string(w) + "x" + std::to_string(h) + "-" + std::to_string(room);
      write(base + "-clean", clean.bytes);
      write(base + "-lossy", lossy.bytes);
      write(base + "-reordered", reordered.bytes);
      // Frame 1 lost but for one packet, which comes after frame 2's first (at
      // its RTP time): the depayloader pushed frame 2 unfinished, then frame 1
      // (fuzz_rtp_depay; fixed in 7c3cc6c).
      if (w == 32 && room != 1400) {
        const std::vector<Bytes> third = packetize(frames[2], room);
        Session s;
        s.frame(first);
        s.add(third.front(), false, 1);
        s.add(second.back(), false, 0);
        for (size_t i = 1; i < third.size(); ++i) s.add(third[i], i + 1 == third.size(), 0);
        write(dir + "/regress-lost-frame-reordered", s.bytes);
      }
    }
    ++n;
  }
}

void request_seeds(const std::string &dir) {
  balance::FrameRequest r;
  r.client_id = 0x1234567u;
  r.sequence = 1;
  r.flags = balance::kRequestCamera;
  auto emit = [&](const char *name) {
    const auto bytes = balance::encode_frame_request(r);
    write(dir + "/" + name, Bytes(bytes.begin(), bytes.end()));
  };
  emit("camera");
  r.sequence = 2;
  r.flags = balance::kRequestTransferFunction;
  r.transfer_function = "cool-warm";
  emit("transfer-function");
  r.sequence = 3;
  r.flags = balance::kRequestFlagsMask;
  r.azimuth = -719.5;
  r.elevation = -90.0;
  r.distance = 100.0;
  r.fov = 170.0;
  r.timestep = balance::kMaxTimestep;
  r.transfer_function = "a.b_c-0123456789012345678901234";
  r.answered_sequence = 2;
  r.answered_latency_us = 61234;
  r.focal = {-10.0, 0.25, 10.0};
  emit("all-fields");
  // A version-1 client's request: 88 bytes, no latency report.
  r = balance::FrameRequest();
  r.client_id = 0x1234567u;
  r.sequence = 4;
  r.flags = balance::kRequestCamera;
  const auto v3 = balance::encode_frame_request(r);
  Bytes v1(v3.begin(), v3.begin() + balance::kFrameRequestV1Size);
  v1[4] = 1;
  v1[6] = static_cast<uint8_t>(balance::kFrameRequestV1Size);
  write(dir + "/camera-v1", v1);
  // A version-2 client's: 96 bytes, no focal point.
  Bytes v2(v3.begin(), v3.begin() + balance::kFrameRequestV2Size);
  v2[4] = 2;
  v2[6] = static_cast<uint8_t>(balance::kFrameRequestV2Size);
  write(dir + "/camera-v2", v2);
}

// A NIfTI-1 header (348 bytes) with the fields the reader uses, then the
// 4-byte extension flag, an optional extension, and the voxels.
struct Nifti {
  int16_t dim[8] = {3, 3, 2, 2, 1, 1, 1, 1};
  int16_t datatype = 2, bitpix = 8;
  float pixdim[8] = {1, 1, 1.5f, 2, 1, 1, 1, 1};
  float slope = 0, inter = 0;
  bool big = false, extension = false;

  template <typename T>
  void put(Bytes &b, T v) const {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) b.push_back(raw[big ? sizeof(T) - 1 - i : i]);
  }
  Bytes file(const Bytes &voxels_le, size_t sample) const {
    Bytes b;
    put<int32_t>(b, 348);
    b.resize(40, 0);
    for (int16_t d : dim) put(b, d);
    b.resize(70, 0);
    put(b, datatype);
    put(b, bitpix);
    put<int16_t>(b, 0);
    for (float p : pixdim) put(b, p);
    const float vox_offset = extension ? 352 + 32 : 352;
    put(b, vox_offset);
    put(b, slope);
    put(b, inter);
    b.resize(344, 0);
    for (char c : {'n', '+', '1', '\0'}) b.push_back(static_cast<uint8_t>(c));
    b.push_back(extension ? 1 : 0);
    b.resize(352, 0);
    if (extension) {
      put<int32_t>(b, 32);  // esize
      put<int32_t>(b, 6);   // ecode: comment
      const char text[] = "fuzz seed extension\0\0\0\0";
      b.insert(b.end(), text, text + 24);
    }
    for (size_t i = 0; i < voxels_le.size(); i += sample)
      for (size_t k = 0; k < sample; ++k) b.push_back(voxels_le[i + (big ? sample - 1 - k : k)]);
    return b;
  }
};

Bytes gzip(const Bytes &data) {
  z_stream zs{};
  deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  Bytes out(deflateBound(&zs, static_cast<uLong>(data.size())) + 64);
  zs.next_in = const_cast<Bytef *>(data.data());
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

template <typename T>
Bytes samples(std::initializer_list<T> values) {
  Bytes b;
  for (T v : values) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
  }
  return b;
}

void nifti_seeds(const std::string &dir) {
  Nifti u8;
  const Bytes v8 = samples<uint8_t>({0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 255});
  write(dir + "/u8.nii", u8.file(v8, 1));
  Nifti ext = u8;
  ext.extension = true;
  write(dir + "/u8-extension.nii", ext.file(v8, 1));
  Nifti i16;
  i16.datatype = 4;
  i16.bitpix = 16;
  i16.big = true;
  i16.slope = 0.5f;
  i16.inter = -100;
  write(dir + "/i16-big-scaled.nii",
        i16.file(samples<int16_t>({-1024, -500, 0, 1, 2, 300, 400, 900, 1200, 2000, 3000, 32767}), 2));
  Nifti f32;
  f32.datatype = 16;
  f32.bitpix = 32;
  f32.dim[0] = 4;
  f32.dim[4] = 2;
  const float nan = std::nanf("");
  write(dir + "/f32-4d-nan.nii",
        f32.file(samples<float>({0.f,  1.f,  nan,  -3.f, 4.f,  5.f,  6.f,  7.f,  8.f,  9.f,  10.f, 11.f,
                                 12.f, 13.f, 14.f, 15.f, 16.f, 17.f, 18.f, 19.f, 20.f, 21.f, 22.f, 23.f}),
                 4));
  Nifti f64;
  f64.datatype = 64;
  f64.bitpix = 64;
  f64.dim[1] = 2;
  f64.dim[2] = 1;
  f64.dim[3] = 1;
  write(dir + "/f64.nii", f64.file(samples<double>({-1.5, 1e300}), 8));
  write(dir + "/u8.nii.gz", gzip(u8.file(v8, 1)));
  // A constant volume at -FLT_MAX (scl_slope): its window ended at -infinity
  // (fuzz_nifti; fixed in a93fe2c).
  Nifti flat = u8;
  flat.slope = -std::numeric_limits<float>::max();
  write(dir + "/regress-constant-flt-max.nii", flat.file(Bytes(12, 1), 1));
}
// DICOM slices written byte by byte (PS3.10 preamble and file meta
// information, then the data set in the transfer syntax), independently of
// GDCM; elements in ascending tag order.
struct DicomWriter {
  bool implicit = false;
  Bytes out;
  void element(uint16_t group, uint16_t elem, const char *vr, const Bytes &value, bool explicit_vr) {
    Bytes v = value;
    if (v.size() % 2) v.push_back(std::strcmp(vr, "UI") == 0 || std::strcmp(vr, "OB") == 0 ? 0 : ' ');
    const uint8_t tag[4] = {uint8_t(group), uint8_t(group >> 8), uint8_t(elem), uint8_t(elem >> 8)};
    out.insert(out.end(), tag, tag + 4);
    const uint32_t n = static_cast<uint32_t>(v.size());
    if (!explicit_vr) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(n >> (8 * i)));
    } else {
      out.push_back(uint8_t(vr[0]));
      out.push_back(uint8_t(vr[1]));
      if (!std::strcmp(vr, "OB") || !std::strcmp(vr, "OW")) {
        out.push_back(0);
        out.push_back(0);
        for (int i = 0; i < 4; ++i) out.push_back(uint8_t(n >> (8 * i)));
      } else {
        out.push_back(uint8_t(n));
        out.push_back(uint8_t(n >> 8));
      }
    }
    out.insert(out.end(), v.begin(), v.end());
  }
  void text(uint16_t g, uint16_t e, const char *vr, const std::string &s) {
    element(g, e, vr, Bytes(s.begin(), s.end()), !implicit);
  }
  void us(uint16_t g, uint16_t e, uint16_t v) { element(g, e, "US", Bytes{uint8_t(v), uint8_t(v >> 8)}, !implicit); }
};

struct DicomSlice {
  int columns = 4, rows = 4, bits = 16, is_signed = 1;
  double z = 0;
  std::string series = "1.2.3.4.5", rescale_slope = "2", rescale_intercept = "-1024";
  bool implicit = false;
  Bytes pixels;

  Bytes file() const {
    DicomWriter meta;
    const std::string ts = implicit ? "1.2.840.10008.1.2" : "1.2.840.10008.1.2.1";
    meta.element(0x0002, 0x0001, "OB", Bytes{0, 1}, true);
    meta.text(0x0002, 0x0002, "UI", "1.2.840.10008.5.1.4.1.1.2");
    meta.text(0x0002, 0x0003, "UI", "1.2.3.9." + std::to_string(int(z * 10)));
    meta.text(0x0002, 0x0010, "UI", ts);
    DicomWriter head;
    head.element(0x0002, 0x0000, "UL", Bytes{uint8_t(meta.out.size()), uint8_t(meta.out.size() >> 8), 0, 0}, true);
    Bytes f(128, 0);
    for (char c : std::string("DICM")) f.push_back(uint8_t(c));
    f.insert(f.end(), head.out.begin(), head.out.end());
    f.insert(f.end(), meta.out.begin(), meta.out.end());
    DicomWriter ds;
    ds.implicit = implicit;
    ds.text(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
    ds.text(0x0008, 0x0018, "UI", "1.2.3.9." + std::to_string(int(z * 10)));
    ds.text(0x0020, 0x000e, "UI", series);
    ds.text(0x0020, 0x0032, "DS", "-1.5\\2\\" + std::to_string(z));
    ds.text(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
    ds.us(0x0028, 0x0002, 1);
    ds.text(0x0028, 0x0004, "CS", "MONOCHROME2");
    ds.us(0x0028, 0x0010, uint16_t(rows));
    ds.us(0x0028, 0x0011, uint16_t(columns));
    ds.text(0x0028, 0x0030, "DS", "0.5\\0.75");
    ds.us(0x0028, 0x0100, uint16_t(bits));
    ds.us(0x0028, 0x0101, uint16_t(bits == 16 ? 12 : bits));
    ds.us(0x0028, 0x0102, uint16_t(bits == 16 ? 11 : bits - 1));
    ds.us(0x0028, 0x0103, uint16_t(is_signed));
    ds.text(0x0028, 0x1052, "DS", rescale_intercept);
    ds.text(0x0028, 0x1053, "DS", rescale_slope);
    ds.element(0x7fe0, 0x0010, bits == 8 ? "OB" : "OW", pixels, !implicit);
    f.insert(f.end(), ds.out.begin(), ds.out.end());
    return f;
  }
};

// fuzz_dicom's input: the files of one directory, each as a 16-bit
// little-endian length and its bytes.
Bytes dicom_input(const std::vector<Bytes> &files) {
  Bytes in;
  for (const Bytes &f : files) {
    in.push_back(uint8_t(f.size()));
    in.push_back(uint8_t(f.size() >> 8));
    in.insert(in.end(), f.begin(), f.end());
  }
  return in;
}

void dicom_seeds(const std::string &dir) {
  std::vector<Bytes> ct;
  for (int k = 0; k < 3; ++k) {
    DicomSlice s;
    s.z = 2.5 * (2 - k);  // written in reverse order
    Bytes px;
    for (int i = 0; i < 16; ++i) {
      const int v = i * 100 - 800 + k * 7;
      px.push_back(uint8_t(v));
      px.push_back(uint8_t((v >> 8) | (i % 3 == 0 ? 0xf0 : 0)));  // garbage above bit 12 on some
    }
    s.pixels = px;
    ct.push_back(s.file());
  }
  write(dir + "/ct-i16-3-slices", dicom_input(ct));
  DicomSlice u8;
  u8.bits = 8;
  u8.is_signed = 0;
  u8.rescale_slope = "1";
  u8.rescale_intercept = "0";
  for (int i = 0; i < 16; ++i) u8.pixels.push_back(uint8_t(i * 16));
  write(dir + "/u8-one-slice", dicom_input({u8.file()}));
  std::vector<Bytes> implicit;
  for (int k = 0; k < 2; ++k) {
    DicomSlice s = u8;
    s.implicit = true;
    s.z = 1.25 * k;
    implicit.push_back(s.file());
  }
  write(dir + "/u8-implicit-2-slices", dicom_input(implicit));
  std::vector<Bytes> two = {ct[0], u8.file()};
  DicomSlice other = u8;
  other.series = "1.2.3.4.6";
  two.push_back(other.file());
  write(dir + "/two-series", dicom_input(two));
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  rtp_seeds(dir + "/rtp_depay");
  request_seeds(dir + "/frame_request");
  nifti_seeds(dir + "/nifti");
  dicom_seeds(dir + "/dicom");
  return 0;
}
