// SPDX-License-Identifier: LGPL-2.1-or-later
// The mouse and keyboard bindings of the orbit camera, in one place: volraysrc
// (events from a local window) and volraynav (a remote client's window) use the
// same navigator, so a drag or a key does the same on both ends.
//
// Bindings: drag with button 1 rotates half a degree per pixel (a full turn
// across 720 pixels); scroll zooms by 1.1 per step; Left/Right turn 5 degrees,
// Up/Down tilt 5 degrees; plus/KP_Add/equal and minus/KP_Subtract zoom; r/Home
// resets.  Elevation stays within +-89.5 degrees, distance within [0.05, 100].
#pragma once

#include <string>

#include "render/scene.h"

namespace balance {

class CameraNavigator {
 public:
  void press(int button, double x, double y);
  void release(int button);
  // Each returns true if the camera changed.
  bool move(double x, double y, OrbitCamera &cam);
  static bool scroll(double dy, OrbitCamera &cam);
  static bool key(const std::string &key, OrbitCamera &cam);  // false: not a camera key

 private:
  bool dragging_ = false;
  double x_ = 0.0, y_ = 0.0;
};

}  // namespace balance
