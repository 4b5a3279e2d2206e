// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancepay: balance frames (video/x-balance, version 3) -> RTP packets of
// whole slices or slice fragments (codec/rtp_format.h).
#pragma once

#include <gst/rtp/gstrtpbasepayload.h>

G_BEGIN_DECLS

#define GST_TYPE_RTP_BALANCE_PAY (gst_rtp_balance_pay_get_type())
G_DECLARE_FINAL_TYPE(GstRtpBalancePay, gst_rtp_balance_pay, GST, RTP_BALANCE_PAY, GstRTPBasePayload)

G_END_DECLS
