// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for camera-path files (render/io/camera_path.h,
// CameraPath::parse: lines "t azimuth elevation distance [fov]", '#'
// comments).  A CameraPathError is the right answer for bad text.  A path that
// parses must give, at any time (at, between, before and after its keys, NaN
// and infinities included), a pose that camera_path.h promises: finite, azimuth
// in [0, 360), elevation in [-90, 90], distance > 0 and field of view in
// (0, 180) (the interpolation never leaves the range of its two keys).  And
// an accepted file has NUL bytes only in comments: no token with a NUL is a
// number (strtod stopped at one, which read "2\0" "5" as 2).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "fuzz/fuzz_text_file.h"
#include "render/io/camera_path.h"

namespace {
void check_pose(const balance::CameraPose &p) {
  const bool ok = std::isfinite(p.azimuth) && p.azimuth >= 0.0 && p.azimuth < 360.0 && p.elevation >= -90.0 &&
                  p.elevation <= 90.0 && std::isfinite(p.distance) && p.distance > 0.0 && p.fov > 0.0 && p.fov < 180.0;
  if (!ok) {
    std::fprintf(stderr, "fuzz_camera_path: pose out of range: %g %g %g %g\n", p.azimuth, p.elevation, p.distance,
                 p.fov);
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string text(reinterpret_cast<const char *>(data), size);
  try {
    const balance::CameraPath path = balance::CameraPath::parse(text, "fuzz.cam");
    if (fuzztext::nul_outside_comments(text)) {
      std::fprintf(stderr, "fuzz_camera_path: accepted a NUL outside a comment\n");
      std::abort();
    }
    const auto &keys = path.keys();
    const double inf = std::numeric_limits<double>::infinity();
    for (double t : {-1.0, std::nan(""), inf, -inf, path.duration() + 1.0}) check_pose(path.at(t));
    for (size_t k = 0; k < keys.size(); ++k) {
      check_pose(path.at(keys[k].t));
      if (k + 1 < keys.size())
        for (double s : {0.25, 0.5, 0.999}) check_pose(path.at(keys[k].t + s * (keys[k + 1].t - keys[k].t)));
    }
  } catch (const balance::CameraPathError &) {
  }
  return 0;
}
