// SPDX-License-Identifier: LGPL-2.1-or-later
// The orbit camera as element properties and navigation events, in one place
// for volraysrc (the local window) and volraynav (a remote client's window):
// azimuth, elevation, distance, fov and focal-point with one set of ranges and
// defaults, and GstNavigation events turned into camera moves by the bindings
// of render/camera_navigation.h.  The camera math stays there.
#pragma once

#include <gst/gst.h>

#include <string>

#include "render/camera_navigation.h"
#include "render/scene.h"

namespace balance {

#define DEFAULT_CAMERA_AZIMUTH 30.0
#define DEFAULT_CAMERA_ELEVATION 20.0
#define DEFAULT_CAMERA_DISTANCE 2.2
#define DEFAULT_CAMERA_FOV 35.0
#define DEFAULT_CAMERA_FOCAL_POINT "<0, 0, 0>"  // the box centre

class CameraProps {
 public:
  static constexpr guint kCount = 5;  // azimuth, elevation, distance, fov, focal-point

  // Installs the camera properties as ids first_id .. first_id + kCount - 1,
  // all GST_PARAM_MUTABLE_PLAYING.
  static void install(GObjectClass *klass, guint first_id);
  // FALSE when prop_id is none of them.  A focal point that is not three
  // numbers within +-kMaxFocalPoint is refused with a warning (the camera kept).
  static bool set(guint first_id, guint prop_id, const GValue *value, OrbitCamera &cam);
  static bool get(guint first_id, guint prop_id, GValue *value, const OrbitCamera &cam);
};

// A window's drags, scrolls and keys as camera moves (the press state between
// events is this object's).  The azimuth stays within one turn, so it stays
// within the property's range and a request's (control/frame_request.h).
class CameraNavigation {
 public:
  // Applies a navigation event to `cam`; true when it moved the camera.  A key
  // press that is no camera key is left in `other_key` (when given) for the
  // element's own bindings.
  bool apply(GstEvent *event, OrbitCamera &cam, std::string *other_key = nullptr);
  // The view's height in pixels, the scale of a pan drag (0: unknown).
  void set_view_height(int height) { navigator_.set_view_height(height); }

 private:
  CameraNavigator navigator_;
};

}  // namespace balance
