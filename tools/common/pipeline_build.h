// SPDX-License-Identifier: LGPL-2.1-or-later
// Building a pipeline in code for a command-line tool: every step that can
// fail throws std::runtime_error with a message saying what (and GStreamer's
// own error), so that a constructor can build the pipeline straight through
// and the tool prints one line.
#pragma once

#include <gst/gst.h>

#include <stdexcept>
#include <string>

namespace balance {

// Throws `what` (": " and err's message when given; err is freed).
[[noreturn]] inline void pipeline_fail(const std::string &what, GError *err = nullptr) {
  std::string msg = what;
  if (err != nullptr) {
    msg += ": ";
    msg += err->message;
    g_error_free(err);
  }
  throw std::runtime_error(msg);
}

inline void link_pads_or_fail(GstElement *a, const char *a_pad, GstElement *b, const char *b_pad) {
  if (!gst_element_link_pads(a, a_pad, b, b_pad))
    pipeline_fail(std::string("cannot link ") + GST_ELEMENT_NAME(a) + "." + a_pad + " to " + GST_ELEMENT_NAME(b) + "." +
                  b_pad);
}

}  // namespace balance
