// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/scene.h"

#include <algorithm>
#include <cmath>

namespace balance {

CameraFrame camera_frame(const OrbitCamera &cam, int width, int height) {
  const double az = glm::radians(cam.azimuth);
  const double el = glm::radians(std::clamp(cam.elevation, -89.5, 89.5));
  const double dist = std::max(cam.distance, 1e-3);
  const glm::dvec3 eye(dist * std::cos(el) * std::sin(az), dist * std::sin(el), dist * std::cos(el) * std::cos(az));
  const glm::dvec3 forward = glm::normalize(-eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0, 1, 0)));
  const glm::dvec3 up = glm::cross(right, forward);
  CameraFrame f;
  f.eye = glm::vec3(eye);
  f.rotation = glm::mat3(glm::vec3(right), glm::vec3(up), glm::vec3(-forward));
  const double t = std::tan(glm::radians(std::clamp(cam.fov, 1.0, 170.0)) / 2.0);
  const double aspect = height > 0 ? static_cast<double>(width) / height : 1.0;
  f.tan_half_fov = glm::vec2(static_cast<float>(t * aspect), static_cast<float>(t));
  return f;
}

}  // namespace balance
