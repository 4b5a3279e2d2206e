// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceshaper: a bottleneck link in a pipeline.  Each buffer occupies the link for
// size / rate seconds after the previous one has left it (a token bucket with a
// bucket of one buffer); it then arrives `delay` later.  Nothing is dropped: a
// buffer that finds the link busy waits, and upstream blocks (back-pressure).
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_BALANCE_SHAPER (gst_balance_shaper_get_type())
G_DECLARE_FINAL_TYPE(GstBalanceShaper, gst_balance_shaper, GST, BALANCE_SHAPER, GstElement)

G_END_DECLS
