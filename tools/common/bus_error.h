// SPDX-License-Identifier: LGPL-2.1-or-later
// The text of a bus error message for the command-line tools: "error from
// SOURCE: MESSAGE" and the debug details on the next line.
#pragma once

#include <gst/gst.h>

#include <string>

namespace balance {

inline std::string bus_error_text(GstMessage *msg) {
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(msg, &err, &dbg);
  std::string text = std::string("error from ") + GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)) + ": " +
                     (err ? err->message : "?") + "\n" + (dbg ? dbg : "");
  if (err) g_error_free(err);
  g_free(dbg);
  return text;
}

}  // namespace balance
