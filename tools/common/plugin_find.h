// SPDX-License-Identifier: LGPL-2.1-or-later
// This project's elements for a tool run straight from the build tree.  A
// tool started without GST_PLUGIN_PATH (not from `meson devenv`, the plugin
// not installed) would find no volraysrc and fail deep inside (a harness
// aborting with a GStreamer-Check error, an exception from a pipeline).
// find_project_plugin() looks first: when the registry lacks `element`, it
// scans the build's plugin directory (known to the build); when that does not
// have it either, it prints how to make it found.
#pragma once

namespace balance {

// Call after gst_init.  False (the reason printed as "TOOL: ...") when
// `element` cannot be had.
bool find_project_plugin(const char *tool, const char *element = "volraysrc");

}  // namespace balance
