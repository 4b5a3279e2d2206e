// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc: RGBA frames -> video/x-balance frames (codec/encoder.h).
#pragma once

#include <gst/video/video.h>

G_BEGIN_DECLS

#define GST_TYPE_BALANCE_ENC (gst_balance_enc_get_type())
G_DECLARE_FINAL_TYPE(GstBalanceEnc, gst_balance_enc, GST, BALANCE_ENC, GstVideoEncoder)

G_END_DECLS
