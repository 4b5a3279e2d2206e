// SPDX-License-Identifier: LGPL-2.1-or-later
// The command line of a tool: GOption entries plus GStreamer's own option
// group (--gst-debug, ...; parsing it initialises GStreamer), as gst-launch-1.0
// and the other GStreamer tools read theirs.  --help prints the entries and
// `description` and exits 0; a bad option is an error for the caller to print
// (exit status 2 by the tools' convention).
#pragma once

#include <gst/gst.h>

#include <string>

namespace balance {

// `main_group`, when given, replaces `entries` (a group carries user data for
// callback options) and is taken.  Returns false with the message in *error.
inline bool parse_tool_options(int &argc, char **&argv, const char *parameter_string, const GOptionEntry *entries,
                               const char *description, std::string *error, GOptionGroup *main_group = nullptr) {
  GOptionContext *ctx = g_option_context_new(parameter_string);
  if (main_group)
    g_option_context_set_main_group(ctx, main_group);
  else
    g_option_context_add_main_entries(ctx, entries, nullptr);
  if (description) g_option_context_set_description(ctx, description);
  g_option_context_add_group(ctx, gst_init_get_option_group());
  GError *err = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &err);
  if (!ok) {
    *error = err ? err->message : "bad options";
    g_clear_error(&err);
  }
  g_option_context_free(ctx);
  return ok;
}

}  // namespace balance
