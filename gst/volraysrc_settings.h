// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's settings: everything a user sets, one struct copied once per
// frame under the element's lock, and the property table (gst/volray_property_table.h)
// that installs, sets and reads it.  The camera's four properties are
// gst/volray_camera_props.h's (shared with volraynav); is-live and the
// read-only properties are the element's own.
#pragma once

#include <gst/gst.h>

#include <string>

#include "gst/volray_property_table.h"
#include "render/scene_cache.h"

namespace balance {

enum VolraySrcProp {
  PROP_0,
  PROP_LOCATION,
  PROP_DATASET,
  PROP_DATASET_SIZE,
  PROP_RAW_WIDTH,
  PROP_RAW_HEIGHT,
  PROP_RAW_DEPTH,
  PROP_RAW_TYPE,
  PROP_RAW_BIG_ENDIAN,
  PROP_RAW_SKIP,
  PROP_RAW_SPACING,
  PROP_TIMESTEP,
  PROP_WINDOW_MIN,
  PROP_WINDOW_MAX,
  PROP_TRANSFER_FUNCTION,
  PROP_SHADING,
  PROP_JITTER,
  PROP_CLIP_BOX,
  PROP_STEP,
  PROP_CAMERA_PATH,
  PROP_FRAME_TIME,
  PROP_PLAN_TIMEOUT,
  PROP_EGL_DEVICE,
  PROP_BACKGROUND,
  PROP_REQUEST_PORT,
  PROP_REQUEST_ADDRESS,
  PROP_REQUEST_PROTOCOL,
  // The element's own (not in the table):
  PROP_IS_LIVE,
  PROP_REQUEST_ID,
  PROP_REQUEST_STATS,
  PROP_VOLUME_CACHE,
  PROP_CAMERA,  // the first of CameraProps::kCount
};

#define DEFAULT_LOCATION nullptr
#define DEFAULT_DATASET "marschner-lobb"
#define DEFAULT_DATASET_SIZE 64
#define DEFAULT_RAW_TYPE VoxelType::u8
#define DEFAULT_TIMESTEP 0
#define DEFAULT_WINDOW 0.0
#define DEFAULT_TRANSFER_FUNCTION "auto"
#define DEFAULT_SHADING TRUE
#define DEFAULT_JITTER FALSE
#define DEFAULT_STEP 0.5
#define DEFAULT_FRAME_TIME 100
#define DEFAULT_PLAN_TIMEOUT 1000
#define DEFAULT_IS_LIVE FALSE
#define DEFAULT_EGL_DEVICE -1
#define DEFAULT_BACKGROUND 0x000000
#define DEFAULT_REQUEST_PORT 0
#define DEFAULT_REQUEST_ADDRESS "0.0.0.0"
enum { GST_VOLRAY_REQUEST_UDP, GST_VOLRAY_REQUEST_TCP };  // request-protocol
#define DEFAULT_REQUEST_PROTOCOL GST_VOLRAY_REQUEST_UDP

// What describes the scene is SceneSettings' (render/scene_cache.h); the rest
// is the element's.
struct VolraySrcSettings : SceneSettings {
  std::string camera_path;
  guint frame_time_ms = DEFAULT_FRAME_TIME;
  guint plan_timeout_ms = DEFAULT_PLAN_TIMEOUT;
  int egl_device = DEFAULT_EGL_DEVICE;
  guint request_port = DEFAULT_REQUEST_PORT;
  std::string request_address = DEFAULT_REQUEST_ADDRESS;
  int request_protocol = DEFAULT_REQUEST_PROTOCOL;

  VolraySrcSettings();
};

using VolraySrcRow = PropRow<VolraySrcSettings>;
// The table; one row per property of the settings.
extern const VolraySrcRow kVolraySrcRows[];
extern const size_t kVolraySrcRowCount;

// The GEnum types of dataset (the built-in datasets, nicks their names),
// raw-type (voxel types, nicks their short names) and request-protocol.
GType volray_dataset_get_type();
GType volray_raw_type_get_type();
GType volray_request_protocol_get_type();

}  // namespace balance
