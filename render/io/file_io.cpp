// SPDX-License-Identifier: LGPL-2.1-or-later
// File access for the readers: sizes, ranges, gzip streams, line skipping.
// Everything is checked against the real file length before it is read, so a
// truncated file gives a message instead of a short read.
#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>

#include "render/io/io_internal.h"

namespace balance::io_detail {
namespace {

struct FileCloser {
  void operator()(FILE *f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

FilePtr open_at(const std::string &path, uint64_t offset) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw VolumeError(path + ": cannot open: " + std::strerror(errno));
  if (fseeko(f.get(), off_t(offset), SEEK_SET) != 0)
    throw VolumeError(path + ": cannot seek to byte " + std::to_string(offset) + ": " + std::strerror(errno));
  return f;
}

}  // namespace

uint64_t file_size(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) throw VolumeError(path + ": no such file");
    throw VolumeError(path + ": cannot access: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw VolumeError(path + ": is a directory, expected a volume file");
  if (!S_ISREG(st.st_mode)) throw VolumeError(path + ": not a regular file");
  return uint64_t(st.st_size);
}

std::vector<uint8_t> read_file_range(const std::string &path, uint64_t offset, uint64_t count) {
  FilePtr f = open_at(path, offset);
  std::vector<uint8_t> out(count);
  size_t got = count ? std::fread(out.data(), 1, count, f.get()) : 0;
  if (got != count)
    throw VolumeError(path + ": read " + std::to_string(got) + " of " + std::to_string(count) + " bytes at offset " +
                      std::to_string(offset) + " (file truncated?)");
  return out;
}

std::vector<uint8_t> inflate_file_range(const std::string &path, uint64_t offset, uint64_t out_bytes) {
  FilePtr f = open_at(path, offset);
  // Grow the output as data arrives: a corrupt header that claims gigabytes
  // fails when the stream ends instead of allocating them up front.
  std::vector<uint8_t> out(size_t(std::min<uint64_t>(out_bytes, uint64_t(16) << 20)));
  std::vector<uint8_t> in(1 << 18);

  z_stream zs{};
  // 15 + 32: accept a gzip or a zlib header (NRRD writers use both).
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw VolumeError(path + ": cannot initialise zlib");
  struct Ender {
    z_stream *z;
    ~Ender() { inflateEnd(z); }
  } ender{&zs};

  uint64_t produced = 0;
  while (produced < out_bytes) {
    if (zs.avail_in == 0) {
      size_t n = std::fread(in.data(), 1, in.size(), f.get());
      if (n == 0) break;  // compressed input exhausted
      zs.next_in = in.data();
      zs.avail_in = uInt(n);
    }
    if (produced == out.size()) out.resize(size_t(std::min<uint64_t>(out_bytes, uint64_t(out.size()) * 2)));
    const uint64_t want = out.size() - produced;
    zs.next_out = out.data() + produced;
    zs.avail_out = uInt(want > (1u << 30) ? (1u << 30) : want);
    uInt before = zs.avail_out;
    int rc = inflate(&zs, Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (rc == Z_STREAM_END) {
      // Another gzip member may follow (concatenated .gz files are valid); if
      // none does, the next read finds no input and the loop ends short.
      if (produced < out_bytes) inflateReset(&zs);
    } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
      throw VolumeError(path + ": gzip data is corrupt (" + (zs.msg ? zs.msg : "zlib error") + ") after " +
                        std::to_string(produced) + " decompressed bytes");
    }
  }
  if (produced < out_bytes)
    throw VolumeError(path + ": gzip data ends after " + std::to_string(produced) + " decompressed bytes, expected " +
                      std::to_string(out_bytes) + " (file truncated or sizes/type wrong)");
  return out;
}

uint64_t skip_lines(const std::string &path, uint64_t offset, uint64_t lines) {
  if (lines == 0) return offset;
  FilePtr f = open_at(path, offset);
  uint64_t pos = offset, seen = 0;
  int c;
  while ((c = std::fgetc(f.get())) != EOF) {
    ++pos;
    if (c == '\n' && ++seen == lines) return pos;
  }
  throw VolumeError(path + ": line skip " + std::to_string(lines) + " goes past the end of the file (" +
                    std::to_string(seen) + " lines found)");
}

std::string to_lower(std::string s) {
  for (char &c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with_ci(const std::string &s, const std::string &suffix) {
  if (s.size() < suffix.size()) return false;
  return to_lower(s.substr(s.size() - suffix.size())) == to_lower(suffix);
}

std::string trim(const std::string &s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string directory_of(const std::string &path) {
  size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::vector<FieldLine> split_field_lines(const std::string &text, const std::string &name) {
  std::vector<FieldLine> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    FieldLine fl;
    std::string tok;
    while (fields >> tok) fl.tokens.push_back(tok);
    if (fl.tokens.empty()) continue;
    fl.where = name + ":" + std::to_string(line_no);
    out.push_back(std::move(fl));
  }
  return out;
}

bool parse_number(const std::string &tok, double &out) {
  char *end = nullptr;
  out = std::strtod(tok.c_str(), &end);
  return !tok.empty() && end == tok.c_str() + tok.size();
}

std::string shown(const std::string &s) {
  std::string out = s;
  for (char &c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}

}  // namespace balance::io_detail
