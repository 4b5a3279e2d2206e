// Registers the plugin's elements; nothing else lives here (cf. ext/jpeg/gstjpeg.c).
#include <gst/gst.h>

#include "gst/gstbalanceelements.h"

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ret = FALSE;
  ret |= GST_ELEMENT_REGISTER(volraysrc, plugin);
  ret |= GST_ELEMENT_REGISTER(balanceenc, plugin);
  ret |= GST_ELEMENT_REGISTER(balancedec, plugin);
  ret |= GST_ELEMENT_REGISTER(rtpbalancepay, plugin);
  ret |= GST_ELEMENT_REGISTER(rtpbalancedepay, plugin);
  ret |= GST_ELEMENT_REGISTER(volraynav, plugin);
  ret |= GST_ELEMENT_REGISTER(balanceshaper, plugin);  // evaluation link model
  return ret;
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, balance,
                  "Balanced progressive volume rendering and compression for remote "
                  "visualization",
                  plugin_init, VERSION, "LGPL", PACKAGE, "https://example.invalid/gst-balance")
