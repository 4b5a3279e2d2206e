// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraysrc_view.h"

namespace balance {

namespace {

bool same_raw(const RawParams &a, const RawParams &b) {
  return a.nx == b.nx && a.ny == b.ny && a.nz == b.nz && a.type == b.type && a.big_endian == b.big_endian &&
         a.header_skip == b.header_skip && a.spacing == b.spacing;
}

}  // namespace

// Every row of the property table marked "a change asks for a new frame"
// (volraysrc_settings.cpp), and the camera.  Exact comparisons: a request
// that moves the camera by any amount is a new view.
bool same_view(const VolraySrcSettings &a, const VolraySrcSettings &b) {
  return a.location == b.location && a.dataset == b.dataset && a.dataset_size == b.dataset_size &&
         same_raw(a.raw, b.raw) && a.timestep == b.timestep && a.window_min == b.window_min &&
         a.window_max == b.window_max && a.transfer_function == b.transfer_function && a.features == b.features &&
         a.clip_lo == b.clip_lo && a.clip_hi == b.clip_hi && a.step == b.step && a.camera == b.camera &&
         a.background == b.background && a.camera_path == b.camera_path && a.egl_device == b.egl_device;
}

}  // namespace balance
