// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancedepay: RTP packets of rtpbalancepay -> balance frames, a frame's
// lost slices marked missing in its slice table (codec/rtp_format.h).
#pragma once

#include <gst/rtp/gstrtpbasedepayload.h>

G_BEGIN_DECLS

#define GST_TYPE_RTP_BALANCE_DEPAY (gst_rtp_balance_depay_get_type())
G_DECLARE_FINAL_TYPE(GstRtpBalanceDepay, gst_rtp_balance_depay, GST, RTP_BALANCE_DEPAY, GstRTPBaseDepayload)

G_END_DECLS
