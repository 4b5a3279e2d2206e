// SPDX-License-Identifier: LGPL-2.1-or-later
// The elements of the project's plugins, by plugin (gst/plugin_*.cpp).
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS
// "balance" (gst/plugin_balance.cpp): the codec and RTP elements, no EGL or GL.
GST_ELEMENT_REGISTER_DECLARE(balanceenc);
GST_ELEMENT_REGISTER_DECLARE(balancedec);
GST_ELEMENT_REGISTER_DECLARE(rtpbalancepay);
GST_ELEMENT_REGISTER_DECLARE(rtpbalancedepay);
// "volray" (gst/plugin_volray.cpp): rendering and its client-side navigation.
GST_ELEMENT_REGISTER_DECLARE(volraysrc);
GST_ELEMENT_REGISTER_DECLARE(volraynav);
// "balanceeval" (gst/plugin_balanceeval.cpp): the test-only link model.
GST_ELEMENT_REGISTER_DECLARE(balanceshaper);
G_END_DECLS
