// SPDX-License-Identifier: LGPL-2.1-or-later
// volraynav: the client side of a remote session (docs/user/remote-sessions.md).
#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS
#define GST_TYPE_VOLRAY_NAV (gst_volray_nav_get_type())
G_DECLARE_FINAL_TYPE(GstVolrayNav, gst_volray_nav, GST, VOLRAY_NAV, GstBaseTransform)
G_END_DECLS
