// SPDX-License-Identifier: LGPL-2.1-or-later
// Shared by the volume-file fuzz targets: one scratch file per process (the
// readers take paths), and the checks every volume a reader returns must pass.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "render/io/volume.h"

namespace fuzzvol {

[[noreturn]] inline void finding(const char *what) {
  std::fprintf(stderr, "fuzz volume reader: %s\n", what);
  std::abort();
}

// A file in $TMPDIR, else in /dev/shm (memory: a run is half as long as on
// disk), else in /tmp, named ...suffix and removed at exit; write() replaces
// its contents.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string &suffix) {
    const char *env = std::getenv("TMPDIR");
    const std::string dir = env && *env ? env : access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string tmpl = dir + "/balance-fuzz-XXXXXX" + suffix;
    const int fd = mkstemps(tmpl.data(), static_cast<int>(suffix.size()));
    if (fd < 0) finding("cannot create a scratch file");
    close(fd);
    path_ = tmpl;
  }
  ~ScratchFile() { unlink(path_.c_str()); }
  ScratchFile(const ScratchFile &) = delete;
  ScratchFile &operator=(const ScratchFile &) = delete;

  const std::string &path() const { return path_; }
  void write(const uint8_t *data, size_t size) const {
    FILE *f = std::fopen(path_.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size) finding("cannot write the scratch file");
    std::fclose(f);
  }

 private:
  std::string path_;
};

// What volume.h promises of a loaded volume.
inline void check_volume(const balance::Volume &v) {
  if (v.nx < 1 || v.ny < 1 || v.nz < 1 || v.data.size() != v.voxel_count()) finding("volume size wrong");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(v.spacing[a]) || !(v.spacing[a] > 0.0f)) finding("spacing not finite and > 0");
  if (!(v.min_value <= v.max_value) || !(v.window_low < v.window_high)) finding("range or window inverted");
  if (!std::isfinite(v.window_low) || !std::isfinite(v.window_high)) finding("window not finite");
  for (float x : v.data)
    if (!(x >= v.min_value && x <= v.max_value)) finding("voxel outside the volume's range");
}

}  // namespace fuzzvol
