// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volray_camera_props.h"

#include <gst/video/navigation.h>

#include <cmath>
#include <vector>

#include "control/frame_request.h"
#include "gst/volray_vector.h"

namespace balance {

static_assert(kMaxFocal == kMaxFocalPoint, "the navigator keeps the focal point where a request can carry it");

namespace {

constexpr guint kFocalPoint = 4;  // the index of focal-point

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

// Shift held during the event (GstNavigation's modifier state, GStreamer 1.22).
bool shift_held(GstEvent *event) {
  GstNavigationModifierType state = GST_NAVIGATION_MODIFIER_NONE;
  return gst_navigation_event_parse_modifier_state(event, &state) && (state & GST_NAVIGATION_MODIFIER_SHIFT_MASK);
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
      g_param_spec_double("distance", "Distance",
                          "Eye to focal point (the volume centre unless panned), in units of the volume's largest side",
                          0.01, 100.0, DEFAULT_CAMERA_DISTANCE, live));
  g_object_class_install_property(klass, first_id + 3,
                                  g_param_spec_double("fov", "Field of view", "Vertical field of view (degrees)", 1.0,
                                                      170.0, DEFAULT_CAMERA_FOV, live));
  g_object_class_install_property(
      klass, first_id + kFocalPoint,
      g_param_spec_boxed("focal-point", "Focal point",
                         "The point the orbit camera turns around and looks at, <x, y, z> in units of the volume's "
                         "largest side from its centre (y up), each within +-10; a pan moves it. "
                         "Default: " DEFAULT_CAMERA_FOCAL_POINT ", the centre",
                         GST_TYPE_VOLRAY_VECTOR, live));
}

bool CameraProps::set(guint first_id, guint prop_id, const GValue *value, OrbitCamera &cam) {
  if (prop_id == first_id + kFocalPoint) {
    const std::vector<double> f = volray_vector_values(value);
    bool ok = f.size() == 3;
    for (size_t i = 0; ok && i < 3; ++i) ok = std::isfinite(f[i]) && std::fabs(f[i]) <= kMaxFocalPoint;
    if (ok)
      cam.focal = glm::dvec3(f[0], f[1], f[2]);
    else
      GST_WARNING("focal-point must be three numbers <x, y, z> within +-%g; keeping <%g, %g, %g>", kMaxFocalPoint,
                  cam.focal.x, cam.focal.y, cam.focal.z);
    return true;
  }
  double *m = prop_id >= first_id ? member(prop_id - first_id, cam) : nullptr;
  if (!m) return false;
  *m = g_value_get_double(value);
  return true;
}

bool CameraProps::get(guint first_id, guint prop_id, GValue *value, const OrbitCamera &cam) {
  if (prop_id == first_id + kFocalPoint) {
    volray_vector_set(value, {cam.focal.x, cam.focal.y, cam.focal.z});
    return true;
  }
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
      if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y))
        navigator_.press(button, x, y, shift_held(event));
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
      moved = CameraNavigator::key(key, cam, shift_held(event));
      if (!moved && other_key) *other_key = key;
      break;
    default:
      break;
  }
  if (moved) cam.azimuth = std::fmod(cam.azimuth, 360.0);
  return moved;
}

}  // namespace balance
