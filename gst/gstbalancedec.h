// SPDX-License-Identifier: LGPL-2.1-or-later
// balancedec: video/x-balance frames -> RGBA (codec/decoder.h).
#pragma once

#include <gst/video/video.h>

G_BEGIN_DECLS

#define GST_TYPE_BALANCE_DEC (gst_balance_dec_get_type())
G_DECLARE_FINAL_TYPE(GstBalanceDec, gst_balance_dec, GST, BALANCE_DEC, GstVideoDecoder)

G_END_DECLS
