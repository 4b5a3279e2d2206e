// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's client connection: a GstRTSPClient that remembers the
// sessions it set up, refuses (454) every request that names another
// connection's session, and takes frame requests in SET_PARAMETER for its own
// sessions only (set_parameter_body.h), handing them to that session's
// volraysrc (its "submit-request" action signal).
#pragma once

#include <gst/rtsp-server/rtsp-server.h>

#include <chrono>
#include <memory>

#include "tools/volray-server/session_registry.h"

G_BEGIN_DECLS

#define VOLRAY_TYPE_RTSP_CLIENT (volray_rtsp_client_get_type())
G_DECLARE_FINAL_TYPE(VolrayRtspClient, volray_rtsp_client, VOLRAY, RTSP_CLIENT, GstRTSPClient)

G_END_DECLS

// A new client that counts into and finds the sessions' volraysrc in
// `registry`; the caller gives it the server's pools, mount points and auth.
GstRTSPClient *volray_rtsp_client_new(std::shared_ptr<balance::SessionRegistry> registry);

// The main context of the pool thread that serves the client's connection
// (rtsp_thread_pool.h tells it when it hands the client a thread).
void volray_rtsp_client_set_context(VolrayRtspClient *client, GMainContext *context);

// Closes the client's connection (gst_rtsp_client_close) in the thread that
// serves it, and waits up to `timeout` for that.  gst_rtsp_client_close from
// any other thread closes the connection's streams while that thread may be
// reading them for the connection's watch: a peer that hung up at the same
// moment made the watch read a stream already gone (GLib's
// g_pollable_input_stream_read_nonblocking critical) and, once, a crash.
// True at once where the connection's watch is gone already (the peer hung
// up and the thread ended).  False where the close could not be done (no
// thread known, or it did not run the close in time): the caller closes it
// itself.
bool volray_rtsp_client_close_in_context(VolrayRtspClient *client, std::chrono::milliseconds timeout);
