// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's client connection: a GstRTSPClient that remembers the
// sessions it set up, refuses (454) every request that names another
// connection's session, and takes frame requests in SET_PARAMETER for its own
// sessions only (set_parameter_body.h), handing them to that session's
// volraysrc (its "submit-request" action signal).
#pragma once

#include <gst/rtsp-server/rtsp-server.h>

#include <memory>

#include "tools/volray-server/session_registry.h"

G_BEGIN_DECLS

#define VOLRAY_TYPE_RTSP_CLIENT (volray_rtsp_client_get_type())
G_DECLARE_FINAL_TYPE(VolrayRtspClient, volray_rtsp_client, VOLRAY, RTSP_CLIENT, GstRTSPClient)

G_END_DECLS

// A new client that counts into and finds the sessions' volraysrc in
// `registry`; the caller gives it the server's pools, mount points and auth.
GstRTSPClient *volray_rtsp_client_new(std::shared_ptr<balance::SessionRegistry> registry);
