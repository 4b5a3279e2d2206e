// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/camera_navigation.h"

#include <algorithm>
#include <cmath>

namespace balance {

double CameraNavigator::pan_per_pixel(const OrbitCamera &cam, int height) {
  // The view's height at the focal distance is 2 d tan(fov / 2).
  const double fov = glm::radians(std::clamp(cam.fov, 1.0, 170.0));
  return 2.0 * std::max(cam.distance, 1e-3) * std::tan(fov / 2.0) / (height > 0 ? height : kDefaultViewHeight);
}

void CameraNavigator::press(int button, double x, double y, bool pan) {
  if (button == 1)
    drag_ = pan ? Drag::Pan : Drag::Rotate;
  else if (button == 2)
    drag_ = Drag::Pan;
  else
    return;
  button_ = button;
  x_ = x;
  y_ = y;
}

void CameraNavigator::release(int button) {
  if (button == button_) drag_ = Drag::None;
}

bool CameraNavigator::move(double x, double y, OrbitCamera &cam) {
  if (drag_ == Drag::None || (x == x_ && y == y_)) return false;
  if (drag_ == Drag::Rotate) {
    cam.azimuth -= 0.5 * (x - x_);
    cam.elevation = std::clamp(cam.elevation + 0.5 * (y - y_), -89.5, 89.5);
  } else {
    // The volume follows the pointer: the focal point moves against it (image
    // y grows downwards, the view's up axis upwards).
    const double s = pan_per_pixel(cam, height_);
    pan_camera(cam, -s * (x - x_), s * (y - y_), kMaxFocal);
  }
  x_ = x;
  y_ = y;
  return true;
}

bool CameraNavigator::scroll(double dy, OrbitCamera &cam) {
  if (dy == 0.0) return false;
  cam.distance = std::clamp(cam.distance * std::pow(1.1, -dy), 0.05, 100.0);
  return true;
}

bool CameraNavigator::key(const std::string &k, OrbitCamera &cam, bool shift) {
  const bool arrow = k == "Left" || k == "Right" || k == "Up" || k == "Down";
  if (shift && arrow) {
    // A tenth of the view's height at the focal distance.
    const double step = pan_per_pixel(cam, 10);
    const double right = k == "Left" ? -step : k == "Right" ? step : 0.0;
    const double up = k == "Down" ? -step : k == "Up" ? step : 0.0;
    pan_camera(cam, right, up, kMaxFocal);
  } else if (k == "Left")
    cam.azimuth += 5.0;
  else if (k == "Right")
    cam.azimuth -= 5.0;
  else if (k == "Up")
    cam.elevation = std::min(cam.elevation + 5.0, 89.5);
  else if (k == "Down")
    cam.elevation = std::max(cam.elevation - 5.0, -89.5);
  else if (k == "plus" || k == "KP_Add" || k == "equal")
    cam.distance = std::max(cam.distance / 1.1, 0.05);
  else if (k == "minus" || k == "KP_Subtract")
    cam.distance = std::min(cam.distance * 1.1, 100.0);
  else if (k == "r" || k == "Home")
    cam = OrbitCamera{};
  else
    return false;
  return true;
}

}  // namespace balance
