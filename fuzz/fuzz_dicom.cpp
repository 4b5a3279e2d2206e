// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the DICOM series reader (render/io/dicom_reader.cpp,
// dicom_preflight.cpp, dicom_slices.cpp).  The input is a directory: up to
// kMaxFiles files, each a 16-bit little-endian length and that many bytes
// (a short last file takes what is left).  Each file is checked from memory
// (dicom_file_problem, which must answer for any bytes); then the
// files are written as f0.dcm, f1.dcm, ... into a private scratch directory
// and the directory is loaded, which reaches the preflight, GDCM's scanner
// and image reader, the series grouping, the slice order and spacing checks,
// the stored-bit masking, the rescale and the volume statistics.  A
// VolumeError is the right answer for bad bytes; a loaded volume must pass
// check_volume and have one slice per file.
#include <stdlib.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz/fuzz_volume_file.h"
#include "render/io/dicom_preflight.h"
#include "render/io/dicom_reader.h"

namespace {

constexpr size_t kMaxFiles = 4;

// A directory in $TMPDIR, else /dev/shm, else /tmp, removed at exit.
class ScratchDir {
 public:
  ScratchDir() {
    const char *env = std::getenv("TMPDIR");
    const std::string base = env && *env ? env : access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string tmpl = base + "/balance-fuzz-dicom-XXXXXX";
    if (!mkdtemp(tmpl.data())) fuzzvol::finding("cannot create the scratch directory");
    path_ = tmpl;
  }
  ~ScratchDir() {
    clear();
    rmdir(path_.c_str());
  }
  ScratchDir(const ScratchDir &) = delete;
  ScratchDir &operator=(const ScratchDir &) = delete;

  const std::string &path() const { return path_; }
  std::string file(size_t i) const { return path_ + "/f" + std::to_string(i) + ".dcm"; }
  void clear() const {
    for (size_t i = 0; i < kMaxFiles; ++i) unlink(file(i).c_str());
  }
  void write(size_t i, const uint8_t *data, size_t size) const {
    FILE *f = std::fopen(file(i).c_str(), "wb");
    if (!f || (size && std::fwrite(data, 1, size, f) != size)) fuzzvol::finding("cannot write a scratch file");
    std::fclose(f);
  }

 private:
  std::string path_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const ScratchDir dir;
  dir.clear();
  size_t files = 0, pos = 0;
  while (files < kMaxFiles && pos + 2 <= size) {
    const size_t want = size_t(data[pos]) | (size_t(data[pos + 1]) << 8);
    pos += 2;
    const size_t len = std::min(want, size - pos);
    balance::io_detail::dicom_file_problem(data + pos, len);
    dir.write(files++, data + pos, len);
    pos += len;
  }
  if (files == 0) return 0;
  try {
    const balance::Volume v = balance::io_detail::load_dicom(dir.path());
    if (v.nz < 1 || size_t(v.nz) > files) fuzzvol::finding("more slices than files");
    fuzzvol::check_volume(v);
  } catch (const balance::VolumeError &) {
  }
  return 0;
}
