// SPDX-License-Identifier: LGPL-2.1-or-later
// Shared helpers of the render/io tests: a private temporary directory, file
// writers for synthetic NIfTI-1 / NRRD / raw files (written byte by byte here,
// independently of the readers), the real-volume cache, and error matching.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace iotest {

using Bytes = std::vector<uint8_t>;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const char *base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/balance-io-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
    path_ = buf.data();
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir &) = delete;
  TempDir &operator=(const TempDir &) = delete;
  std::string file(const std::string &name) const { return path_ + "/" + name; }
  const std::string &path() const { return path_; }

 private:
  std::string path_;
};

inline void write_file(const std::string &path, const Bytes &bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char *>(bytes.data()), std::streamsize(bytes.size()));
  if (!f) throw std::runtime_error("cannot write " + path);
}

inline void write_text(const std::string &path, const std::string &text) {
  write_file(path, Bytes(text.begin(), text.end()));
}

inline Bytes read_file(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

inline Bytes concat(Bytes a, const Bytes &b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Appends value `v` of type T in the given byte order.
template <typename T>
void put(Bytes &out, T v, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian)
    for (size_t i = 0; i < sizeof(T); ++i) out.push_back(b[sizeof(T) - 1 - i]);
  else
    for (size_t i = 0; i < sizeof(T); ++i) out.push_back(b[i]);
}

template <typename T>
Bytes pack(const std::vector<T> &values, bool big_endian = false) {
  Bytes out;
  for (T v : values) put(out, v, big_endian);
  return out;
}

// gzip-format stream of `data` (what `gzip` writes).
inline Bytes gzip_bytes(const Bytes &data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  Bytes out(deflateBound(&zs, uLong(data.size())) + 64);
  zs.next_in = const_cast<Bytef *>(data.data());
  zs.avail_in = uInt(data.size());
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// zlib-format stream (what some NRRD writers produce for "gzip").
inline Bytes zlib_bytes(const Bytes &data) {
  uLongf len = compressBound(uLong(data.size()));
  Bytes out(len);
  compress2(out.data(), &len, data.data(), uLong(data.size()), 6);
  out.resize(len);
  return out;
}

// A NIfTI-1 single-file header (348 bytes + 4 zero extension bytes) written
// field by field at the offsets of the NIfTI-1 standard.
struct NiftiSpec {
  int16_t dim[8] = {3, 2, 2, 2, 1, 1, 1, 1};
  int16_t datatype = 2;  // DT_UINT8
  int16_t bitpix = 8;
  float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  float vox_offset = 352;
  float scl_slope = 1, scl_inter = 0;
  int32_t sizeof_hdr = 348;
  char magic[4] = {'n', '+', '1', '\0'};
  bool big_endian = false;
};

inline Bytes nifti_header(const NiftiSpec &s) {
  Bytes h;
  const bool be = s.big_endian;
  put<int32_t>(h, s.sizeof_hdr, be);
  h.resize(40, 0);
  for (int16_t d : s.dim) put<int16_t>(h, d, be);  // 40..55
  h.resize(70, 0);                                 // intent_p1..3, intent_code
  put<int16_t>(h, s.datatype, be);                 // 70
  put<int16_t>(h, s.bitpix, be);                   // 72
  put<int16_t>(h, 0, be);                          // 74 slice_start
  for (float p : s.pixdim) put<float>(h, p, be);   // 76..107
  put<float>(h, s.vox_offset, be);                 // 108
  put<float>(h, s.scl_slope, be);                  // 112
  put<float>(h, s.scl_inter, be);                  // 116
  h.resize(344, 0);
  h.insert(h.end(), s.magic, s.magic + 4);  // 344
  h.resize(352, 0);                         // no extensions
  return h;
}

// Runs `fn`, expects it to throw E, and checks what() contains every part.
template <typename E>
void expect_error(const std::function<void()> &fn, std::initializer_list<std::string> parts) {
  try {
    fn();
  } catch (const E &e) {
    const std::string msg = e.what();
    for (const std::string &p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "message '" << msg << "' lacks '" << p << "'";
    return;
  } catch (const std::exception &e) {
    ADD_FAILURE() << "threw the wrong exception type: " << e.what();
    return;
  }
  ADD_FAILURE() << "no exception thrown";
}

// Path of a file fetched by tests/data/fetch.sh, or "" when it is absent.
inline std::string cache_file(const std::string &name) {
  const char *dir = std::getenv("BALANCE_TEST_CACHE");
  if (!dir || !*dir) return "";
  const std::string path = std::string(dir) + "/" + name;
  return std::filesystem::exists(path) ? path : "";
}

}  // namespace iotest

// Skips the test when a real volume is not in the cache.
#define REQUIRE_CACHE_FILE(var, name)               \
  const std::string var = iotest::cache_file(name); \
  if (var.empty()) GTEST_SKIP() << name << " not found in BALANCE_TEST_CACHE; run tests/data/fetch.sh"
