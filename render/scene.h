// SPDX-License-Identifier: LGPL-2.1-or-later
// What one frame request asks the renderer for: camera, classification and the
// effects the scene uses.  The shader variant is chosen from `features`, so a
// scene pays only for the effects it asks for.
#pragma once

#include <glm/glm.hpp>

#include <string>

namespace balance {

// World coordinates: the volume box is centred at the origin, its largest side
// 1 long, y up.  The eye orbits the focal point at `distance`, looking at it.
struct OrbitCamera {
  double azimuth = 30.0;    // degrees about the vertical axis
  double elevation = 20.0;  // degrees above the horizontal plane (clamped to +-89.5)
  double distance = 2.2;    // eye to focal point, in units of the box's largest side
  double fov = 35.0;        // vertical field of view, degrees
  glm::dvec3 focal{0.0};    // the point the orbit turns around (world); the box centre
  bool operator==(const OrbitCamera &o) const {
    return azimuth == o.azimuth && elevation == o.elevation && distance == o.distance && fov == o.fov &&
           focal == o.focal;
  }
  bool operator!=(const OrbitCamera &o) const { return !(*this == o); }
};

struct RenderFeatures {
  bool shading = true;  // gradients and Blinn-Phong lighting
  bool jitter = false;  // per-pixel ray start offset
  bool clip = false;    // clip box
  bool operator==(const RenderFeatures &o) const {
    return shading == o.shading && jitter == o.jitter && clip == o.clip;
  }
};

struct Scene {
  OrbitCamera camera;
  RenderFeatures features;
  glm::vec3 clip_lo{0.0f}, clip_hi{1.0f};       // fractions of the volume box
  float window_low = 0.0f, window_high = 1.0f;  // value window mapped to [0,1] of the TF
  double step_voxels = 0.5;                     // reference step h, in voxel lengths
  glm::vec3 background{0.0f};
  float termination = 0.99f;  // early ray termination opacity
};

// Camera frame derived from an OrbitCamera for a w x h image.
struct CameraFrame {
  glm::vec3 eye;
  glm::mat3 rotation;  // camera-to-world; the camera looks along -z
  glm::vec2 tan_half_fov;
};
CameraFrame camera_frame(const OrbitCamera &cam, int width, int height);

// Moves the focal point (and with it the eye) by `right` and `up` world units
// along the view plane's axes: a pan.  Each component of the focal point stays
// within +-max_focal.
void pan_camera(OrbitCamera &cam, double right, double up, double max_focal);

}  // namespace balance
