// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's thread pool: GstRTSPThreadPool, which also tells each
// VolrayRtspClient the main context of the thread it is given, so that the
// server can close a connection in the thread that serves it
// (volray_rtsp_client_close_in_context, rtsp_client.h).
#pragma once

#include <gst/rtsp-server/rtsp-server.h>

G_BEGIN_DECLS

#define VOLRAY_TYPE_RTSP_THREAD_POOL (volray_rtsp_thread_pool_get_type())
G_DECLARE_FINAL_TYPE(VolrayRtspThreadPool, volray_rtsp_thread_pool, VOLRAY, RTSP_THREAD_POOL, GstRTSPThreadPool)

G_END_DECLS

// A pool of at most `max_threads` threads (gst_rtsp_thread_pool_set_max_threads).
GstRTSPThreadPool *volray_rtsp_thread_pool_new(int max_threads);
