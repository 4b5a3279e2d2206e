// SPDX-License-Identifier: LGPL-2.1-or-later
// The mouse and keyboard bindings of the orbit camera, in one place: volraysrc
// (events from a local window) and volraynav (a remote client's window) use the
// same navigator, so a drag or a key does the same on both ends.
//
// Bindings: drag with button 1 rotates half a degree per pixel (a full turn
// across 720 pixels); drag with button 2, or button 1 with shift held, pans:
// the focal point moves in the view plane so that the point under the pointer
// at the focal distance follows the pointer (2 d tan(fov/2) / height world
// units per pixel, for a view `height` pixels high); scroll zooms by 1.1 per
// step; Left/Right turn 5 degrees, Up/Down tilt 5 degrees, and with shift
// they pan by a tenth of the view's height; plus/KP_Add/equal and
// minus/KP_Subtract zoom; r/Home resets (the focal point back to the box
// centre).  Elevation stays within +-89.5 degrees, distance within
// [0.05, 100], each focal point component within +-kMaxFocal.
#pragma once

#include <string>

#include "render/scene.h"

namespace balance {

// How far from the box centre the focal point may go, per component, in
// largest box sides (the frame request's bound, control/frame_request.h).
constexpr double kMaxFocal = 10.0;

class CameraNavigator {
 public:
  // The view's height in pixels, for the pan's scale (0: unknown, taken as
  // kDefaultViewHeight).
  static constexpr int kDefaultViewHeight = 600;
  void set_view_height(int height) { height_ = height; }

  // pan: shift was held (button 1 then pans instead of rotating).
  void press(int button, double x, double y, bool pan = false);
  void release(int button);
  // Each returns true if the camera changed.
  bool move(double x, double y, OrbitCamera &cam);
  static bool scroll(double dy, OrbitCamera &cam);
  static bool key(const std::string &key, OrbitCamera &cam, bool shift = false);  // false: not a camera key

  // World units per pixel of a pan in a view `height` pixels high.
  static double pan_per_pixel(const OrbitCamera &cam, int height);

 private:
  enum class Drag { None, Rotate, Pan };
  Drag drag_ = Drag::None;
  int button_ = 0;
  int height_ = 0;
  double x_ = 0.0, y_ = 0.0;
};

}  // namespace balance
