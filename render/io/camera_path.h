// SPDX-License-Identifier: LGPL-2.1-or-later
// Scripted orbit-camera sessions: key frames interpolated over time.
// The file format (docs/user/volumes.md): lines
// "t azimuth elevation distance [fov [focal_x focal_y focal_z]]", '#' comments.
// Angles in degrees, t in seconds (strictly increasing), distance from the
// focal point and the focal point (world: the box centre is 0, its largest
// side 1) in units of the normalised volume box.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace balance {

class CameraPathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr double kDefaultFov = 30.0;  // degrees, when the first key frame has none

// Bounds on key frames beyond the ranges of the pose.  They keep the
// interpolation finite: with unbounded values or key times a hair apart, the
// secants overflow and the pose becomes NaN (fuzz_camera_path found both).
constexpr double kMaxPathAzimuth = 1e6;   // |azimuth|, degrees (as frame requests)
constexpr double kMaxPathDistance = 1e6;  // volume sides
constexpr double kMaxPathTime = 1e9;      // seconds
constexpr double kMinKeyInterval = 1e-6;  // seconds between two key frames
constexpr double kMaxPathFocal = 10.0;    // |focal point component| (render/camera_navigation.h's kMaxFocal)

struct CameraPose {
  double azimuth = 0.0;               // degrees around the vertical axis
  double elevation = 0.0;             // degrees above the horizontal plane, [-90, 90]
  double distance = 2.0;              // from the box centre, > 0
  double fov = kDefaultFov;           // vertical field of view, degrees, (0, 180)
  double focal[3] = {0.0, 0.0, 0.0};  // the point the orbit turns around (world), |c| <= kMaxPathFocal
};

struct CameraKey {
  double t = 0.0;  // seconds, >= 0
  CameraPose pose;
};

class CameraPath {
 public:
  // Reads a key-frame file.  Throws CameraPathError naming file and line.
  static CameraPath load(const std::string &path);
  static CameraPath parse(const std::string &text, const std::string &name);
  // Validates keys (times finite, in [0, kMaxPathTime], increasing by at least
  // kMinKeyInterval; poses in range, |azimuth| and distance within the bounds).
  static CameraPath from_keys(std::vector<CameraKey> keys, const std::string &name = "camera path");

  // Pose at time t: the keys' values at the key times, a monotone C1 cubic
  // (PCHIP) between them, the first/last key before/after the ends.  Azimuth is
  // interpolated on the values as written (so 350 -> 370 turns through 0) and
  // returned wrapped to [0, 360).
  CameraPose at(double t_seconds) const;
  // Time of the last key frame.
  double duration() const { return keys_.back().t; }
  const std::vector<CameraKey> &keys() const { return keys_; }

 private:
  std::vector<CameraKey> keys_;
  // Hermite tangents per key for azimuth, elevation, distance, fov and the
  // focal point's three components.
  static constexpr int kComponents = 7;
  std::vector<double> slopes_[kComponents];
};

}  // namespace balance
