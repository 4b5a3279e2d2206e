// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/camera_navigation.h"

#include <algorithm>
#include <cmath>

namespace balance {

void CameraNavigator::press(int button, double x, double y) {
  if (button != 1) return;
  dragging_ = true;
  x_ = x;
  y_ = y;
}

void CameraNavigator::release(int button) {
  if (button == 1) dragging_ = false;
}

bool CameraNavigator::move(double x, double y, OrbitCamera &cam) {
  if (!dragging_ || (x == x_ && y == y_)) return false;
  cam.azimuth -= 0.5 * (x - x_);
  cam.elevation = std::clamp(cam.elevation + 0.5 * (y - y_), -89.5, 89.5);
  x_ = x;
  y_ = y;
  return true;
}

bool CameraNavigator::scroll(double dy, OrbitCamera &cam) {
  if (dy == 0.0) return false;
  cam.distance = std::clamp(cam.distance * std::pow(1.1, -dy), 0.05, 100.0);
  return true;
}

bool CameraNavigator::key(const std::string &k, OrbitCamera &cam) {
  if (k == "Left")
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
