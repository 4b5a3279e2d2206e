// SPDX-License-Identifier: LGPL-2.1-or-later
// This project's elements for a tool run from the build tree (plugin_find.h).
#include "tools/common/plugin_find.h"

#include <gst/gst.h>

#include <cstdio>

#ifndef BALANCE_PLUGIN_BUILD_DIR
#error "BALANCE_PLUGIN_BUILD_DIR: the build's plugin directory (tools/meson.build)"
#endif

namespace balance {

namespace {

bool has(const char *element) {
  GstElementFactory *f = gst_element_factory_find(element);
  if (f) gst_object_unref(f);
  return f != nullptr;
}

}  // namespace

bool find_project_plugin(const char *tool, const char *element) {
  if (has(element)) return true;
  gst_registry_scan_path(gst_registry_get(), BALANCE_PLUGIN_BUILD_DIR);
  if (has(element)) return true;
  std::fprintf(stderr,
               "%s: no element %s: this project's plugins are neither installed nor built in %s.\n"
               "  Build it (ninja -C build), run the tool from `meson devenv -C build`, or set\n"
               "  GST_PLUGIN_PATH to the directory that holds libgstbalance.so and libgstvolray.so.\n",
               tool, element, BALANCE_PLUGIN_BUILD_DIR);
  return false;
}

}  // namespace balance
