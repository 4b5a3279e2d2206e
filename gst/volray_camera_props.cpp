// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volray_camera_props.h"

#include <gst/video/navigation.h>

#include <cmath>

#include "control/frame_request.h"

namespace balance {

namespace {

double *member(guint index, OrbitCamera &cam) {
  switch (index) {
    case 0:
      return &cam.azimuth;
    case 1:
      return &cam.elevation;
    case 2:
      return &cam.distance;
    case 3:
      return &cam.fov;
    default:
      return nullptr;
  }
}

}  // namespace

void CameraProps::install(GObjectClass *klass, guint first_id) {
  const auto live = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
  // The azimuth's bound is the frame request's: any value set here can be sent.
  g_object_class_install_property(klass, first_id,
                                  g_param_spec_double("azimuth", "Azimuth", "Orbit camera azimuth (degrees)",
                                                      -kMaxAzimuth, kMaxAzimuth, DEFAULT_CAMERA_AZIMUTH, live));
  g_object_class_install_property(klass, first_id + 1,
                                  g_param_spec_double("elevation", "Elevation", "Orbit camera elevation (degrees)",
                                                      -90.0, 90.0, DEFAULT_CAMERA_ELEVATION, live));
  g_object_class_install_property(
      klass, first_id + 2,
      g_param_spec_double("distance", "Distance", "Eye to volume centre, in units of the volume's largest side", 0.01,
                          100.0, DEFAULT_CAMERA_DISTANCE, live));
  g_object_class_install_property(klass, first_id + 3,
                                  g_param_spec_double("fov", "Field of view", "Vertical field of view (degrees)", 1.0,
                                                      170.0, DEFAULT_CAMERA_FOV, live));
}

bool CameraProps::set(guint first_id, guint prop_id, const GValue *value, OrbitCamera &cam) {
  double *m = prop_id >= first_id ? member(prop_id - first_id, cam) : nullptr;
  if (!m) return false;
  *m = g_value_get_double(value);
  return true;
}

bool CameraProps::get(guint first_id, guint prop_id, GValue *value, const OrbitCamera &cam) {
  const double *m = prop_id >= first_id ? member(prop_id - first_id, const_cast<OrbitCamera &>(cam)) : nullptr;
  if (!m) return false;
  g_value_set_double(value, *m);
  return true;
}

bool CameraNavigation::apply(GstEvent *event, OrbitCamera &cam, std::string *other_key) {
  gint button = 0;
  gdouble x = 0, y = 0, dx = 0, dy = 0;
  const gchar *key = nullptr;
  bool moved = false;
  switch (gst_navigation_event_get_type(event)) {
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_PRESS:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) navigator_.press(button, x, y);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_BUTTON_RELEASE:
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) navigator_.release(button);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_MOVE:
      moved = gst_navigation_event_parse_mouse_move_event(event, &x, &y) && navigator_.move(x, y, cam);
      break;
    case GST_NAVIGATION_EVENT_MOUSE_SCROLL:
      moved =
          gst_navigation_event_parse_mouse_scroll_event(event, &x, &y, &dx, &dy) && CameraNavigator::scroll(dy, cam);
      break;
    case GST_NAVIGATION_EVENT_KEY_PRESS:
      if (!gst_navigation_event_parse_key_event(event, &key) || !key) break;
      moved = CameraNavigator::key(key, cam);
      if (!moved && other_key) *other_key = key;
      break;
    default:
      break;
  }
  if (moved) cam.azimuth = std::fmod(cam.azimuth, 360.0);
  return moved;
}

}  // namespace balance
