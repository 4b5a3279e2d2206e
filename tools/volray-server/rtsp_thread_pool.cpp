// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's thread pool (rtsp_thread_pool.h).
#include "tools/volray-server/rtsp_thread_pool.h"

#include "tools/volray-server/rtsp_client.h"

struct _VolrayRtspThreadPool {
  GstRTSPThreadPool parent;
};

G_DEFINE_TYPE(VolrayRtspThreadPool, volray_rtsp_thread_pool, GST_TYPE_RTSP_THREAD_POOL)

// GstRTSPServer asks for a client's thread with the client in ctx, just
// before it attaches the client's watch to the thread's context.
static GstRTSPThread *volray_rtsp_thread_pool_get_thread(GstRTSPThreadPool *pool, GstRTSPThreadType type,
                                                         GstRTSPContext *ctx) {
  GstRTSPThread *thread = GST_RTSP_THREAD_POOL_CLASS(volray_rtsp_thread_pool_parent_class)->get_thread(pool, type, ctx);
  if (thread && type == GST_RTSP_THREAD_TYPE_CLIENT && ctx && VOLRAY_IS_RTSP_CLIENT(ctx->client))
    volray_rtsp_client_set_context(VOLRAY_RTSP_CLIENT(ctx->client), thread->context);
  return thread;
}

static void volray_rtsp_thread_pool_class_init(VolrayRtspThreadPoolClass *klass) {
  GST_RTSP_THREAD_POOL_CLASS(klass)->get_thread = volray_rtsp_thread_pool_get_thread;
}

static void volray_rtsp_thread_pool_init(VolrayRtspThreadPool *) {}

GstRTSPThreadPool *volray_rtsp_thread_pool_new(int max_threads) {
  auto *pool = GST_RTSP_THREAD_POOL(g_object_new(VOLRAY_TYPE_RTSP_THREAD_POOL, nullptr));
  gst_rtsp_thread_pool_set_max_threads(pool, max_threads);
  return pool;
}
