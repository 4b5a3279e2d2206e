// SPDX-License-Identifier: LGPL-2.1-or-later
// The "volray" plugin: the rendering elements: EGL, OpenGL and the volume readers.
// Registers its elements; nothing else lives here (cf. ext/jpeg/gstjpeg.c).
#include <gst/gst.h>

#include "gst/gstbalanceelements.h"

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ret = FALSE;
  ret |= GST_ELEMENT_REGISTER(volraysrc, plugin);
  ret |= GST_ELEMENT_REGISTER(volraynav, plugin);
  return ret;
}

// "LGPL" is GStreamer's name for the LGPL-2.1-or-later of meson.build.
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, volray,
                  "Progressive volume raycasting on EGL/OpenGL and the client-side camera navigation "
                  "that steers it remotely",
                  plugin_init, VERSION, "LGPL", PACKAGE, GST_PACKAGE_ORIGIN)
