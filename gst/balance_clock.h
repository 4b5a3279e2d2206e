// SPDX-License-Identifier: LGPL-2.1-or-later
// The clocks of balanceenc's glue in seconds: the controller and the link
// estimate run on g_get_monotonic_time(); GStreamer times enter as seconds
// (an invalid time as 0).
#pragma once

#include <gst/gst.h>

namespace balance {

inline double monotonic_s() { return static_cast<double>(g_get_monotonic_time()) / 1e6; }

inline double ns_to_s(GstClockTime t) { return GST_CLOCK_TIME_IS_VALID(t) ? static_cast<double>(t) / 1e9 : 0.0; }

}  // namespace balance
