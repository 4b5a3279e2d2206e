// SPDX-License-Identifier: LGPL-2.1-or-later
// The "balanceeval" plugin: balanceshaper, the test-only link model, built for the tests and
// benches, not installed.
// Registers its elements; nothing else lives here (cf. ext/jpeg/gstjpeg.c).
#include <gst/gst.h>

#include "gst/gstbalanceelements.h"

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ret = FALSE;
  ret |= GST_ELEMENT_REGISTER(balanceshaper, plugin);
  return ret;
}

// "LGPL" is GStreamer's name for the LGPL-2.1-or-later of meson.build.
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, balanceeval,
                  "Bottleneck-link model for tests and evaluation (not installed)", plugin_init, VERSION, "LGPL",
                  PACKAGE, GST_PACKAGE_ORIGIN)
