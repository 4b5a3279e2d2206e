// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc: progressive GLSL volume raycasting through a headless EGL context.
#pragma once

#include <gst/base/gstpushsrc.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_VOLRAY_SRC (gst_volray_src_get_type())
G_DECLARE_FINAL_TYPE(GstVolraySrc, gst_volray_src, GST, VOLRAY_SRC, GstPushSrc)

G_END_DECLS
