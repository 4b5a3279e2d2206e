// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/scene.h"

#include <algorithm>
#include <cmath>

namespace balance {

CameraFrame camera_frame(const OrbitCamera &cam, int width, int height) {
  const double az = glm::radians(cam.azimuth);
  const double el = glm::radians(std::clamp(cam.elevation, -89.5, 89.5));
  const double dist = std::max(cam.distance, 1e-3);
  // The eye's offset from the focal point; the view direction depends on it
  // alone, so a pan moves the eye and keeps the rotation.
  const glm::dvec3 offset(dist * std::cos(el) * std::sin(az), dist * std::sin(el), dist * std::cos(el) * std::cos(az));
  const glm::dvec3 eye = cam.focal + offset;
  const glm::dvec3 forward = glm::normalize(-offset);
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

void pan_camera(OrbitCamera &cam, double right, double up, double max_focal) {
  const CameraFrame f = camera_frame(cam, 1, 1);
  const glm::dvec3 moved = cam.focal + right * glm::dvec3(f.rotation[0]) + up * glm::dvec3(f.rotation[1]);
  cam.focal = glm::clamp(moved, glm::dvec3(-max_focal), glm::dvec3(max_focal));
}

}  // namespace balance
