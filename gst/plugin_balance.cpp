// SPDX-License-Identifier: LGPL-2.1-or-later
// The "balance" plugin: the codec and RTP elements; they need no EGL or GL.
// Registers its elements; nothing else lives here (cf. ext/jpeg/gstjpeg.c).
#include <gst/gst.h>

#include "gst/gstbalanceelements.h"

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ret = FALSE;
  ret |= GST_ELEMENT_REGISTER(balanceenc, plugin);
  ret |= GST_ELEMENT_REGISTER(balancedec, plugin);
  ret |= GST_ELEMENT_REGISTER(rtpbalancepay, plugin);
  ret |= GST_ELEMENT_REGISTER(rtpbalancedepay, plugin);
  return ret;
}

// "LGPL" is GStreamer's name for the LGPL-2.1-or-later of meson.build.
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, balance,
                  "Balanced block-DCT video codec, its rate and refinement controller, and its RTP "
                  "payloader and depayloader",
                  plugin_init, VERSION, "LGPL", PACKAGE, GST_PACKAGE_ORIGIN)
