// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's client connection (rtsp_client.h).
#include "tools/volray-server/rtsp_client.h"

#include <condition_variable>
#include <mutex>
#include <set>
#include <string>

#include "tools/volray-server/set_parameter_body.h"

GST_DEBUG_CATEGORY_EXTERN(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

using balance::ServerCounters;
using balance::SessionRegistry;

namespace {

struct ClientPrivate {
  std::shared_ptr<SessionRegistry> registry;
  std::mutex lock;                  // sessions, context, watch_gone
  std::set<std::string> sessions;   // ids of the sessions this connection made
  GMainContext *context = nullptr;  // of the thread serving the connection (a reference)
  // The connection's watch is gone and GstRTSPServer stopped its thread
  // ("closed"): nothing reads the connection any more, and nothing iterates
  // the context.
  bool watch_gone = false;
};

// One close handed to the client's thread; the waiter may give up first, so
// the flag it waits on is shared with the call.
struct CloseDone {
  std::mutex lock;
  std::condition_variable cv;
  bool done = false;
};

struct CloseCall {
  GstRTSPClient *client;  // a reference
  std::shared_ptr<CloseDone> done;
};

gboolean close_in_this_thread(gpointer data) {
  auto *call = static_cast<CloseCall *>(data);
  gst_rtsp_client_close(call->client);
  {
    std::lock_guard<std::mutex> guard(call->done->lock);
    call->done->done = true;
  }
  call->done->cv.notify_all();
  return G_SOURCE_REMOVE;
}

void free_close_call(gpointer data) {
  auto *call = static_cast<CloseCall *>(data);
  g_object_unref(call->client);
  delete call;
}

}  // namespace

struct _VolrayRtspClient {
  GstRTSPClient parent;
  ClientPrivate *priv;
};

G_DEFINE_TYPE(VolrayRtspClient, volray_rtsp_client, GST_TYPE_RTSP_CLIENT)

static void volray_rtsp_client_new_session(GstRTSPClient *client, GstRTSPSession *session) {
  ClientPrivate *priv = VOLRAY_RTSP_CLIENT(client)->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  priv->sessions.insert(gst_rtsp_session_get_sessionid(session));
}

static bool client_owns(GstRTSPClient *client, GstRTSPSession *session) {
  ClientPrivate *priv = VOLRAY_RTSP_CLIENT(client)->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  return priv->sessions.count(gst_rtsp_session_get_sessionid(session)) != 0;
}

// gst-rtsp-server finds a session by its id from any connection and then
// watches it from that connection too: closing that connection would tear the
// session down, a TEARDOWN or PAUSE on it would stop it.  Every request that
// names a session this connection did not set up is refused (454) and the
// session is unwatched again, so the owner's session goes on untouched.
static GstRTSPFilterResult unwatch_foreign(GstRTSPClient *client, GstRTSPSession *session, gpointer) {
  return client_owns(client, session) ? GST_RTSP_FILTER_KEEP : GST_RTSP_FILTER_REMOVE;
}

static GstRTSPStatusCode volray_rtsp_client_check_session(GstRTSPClient *client, GstRTSPContext *ctx) {
  if (ctx->session == nullptr || client_owns(client, ctx->session)) return GST_RTSP_STS_OK;
  GST_WARNING("request for session %s from a connection that did not set it up: 454",
              gst_rtsp_session_get_sessionid(ctx->session));
  VOLRAY_RTSP_CLIENT(client)->priv->registry->count(&ServerCounters::foreign_session);
  gst_rtsp_client_session_filter(client, unwatch_foreign, nullptr);
  return GST_RTSP_STS_SESSION_NOT_FOUND;
}

static GstRTSPFilterResult collect_media(GstRTSPSession *, GstRTSPSessionMedia *, gpointer) {
  return GST_RTSP_FILTER_REF;
}

// The volraysrc of the (only) media of `session` (a new reference) or nullptr.
static GstElement *session_source(const SessionRegistry &registry, GstRTSPSession *session) {
  GList *list = gst_rtsp_session_filter(session, collect_media, nullptr);
  GstElement *src = nullptr;
  for (GList *l = list; l && !src; l = l->next)
    src = registry.source_of(gst_rtsp_session_media_get_media(GST_RTSP_SESSION_MEDIA(l->data)));
  g_list_free_full(list, g_object_unref);
  return src;
}

static GstRTSPResult respond(GstRTSPContext *ctx, GstRTSPStatusCode code) {
  gst_rtsp_message_init_response(ctx->response, code, gst_rtsp_status_as_text(code), ctx->request);
  return GST_RTSP_OK;
}

static GstRTSPResult volray_rtsp_client_params_set(GstRTSPClient *client, GstRTSPContext *ctx) {
  SessionRegistry &registry = *VOLRAY_RTSP_CLIENT(client)->priv->registry;
  guint8 *data = nullptr;
  guint size = 0;
  gst_rtsp_message_get_body(ctx->request, &data, &size);
  // (A session of another connection was refused before: check_session.)
  if (ctx->session == nullptr || !client_owns(client, ctx->session))
    return respond(ctx, GST_RTSP_STS_SESSION_NOT_FOUND);
  GstElement *src = session_source(registry, ctx->session);
  if (src == nullptr) return respond(ctx, GST_RTSP_STS_METHOD_NOT_VALID_IN_THIS_STATE);
  const std::string peer = std::string("rtsp session ") + gst_rtsp_session_get_sessionid(ctx->session);
  const balance::SetParameterBody body = balance::parse_set_parameter_body(data, size);
  // Counted where every request is counted: volraysrc sees an oversized message.
  if (body.oversized) registry.count(&ServerCounters::oversized);
  bool all_accepted = true;
  for (const std::string &m : body.messages) {
    GBytes *b = g_bytes_new(m.data(), m.size());
    gboolean ok = FALSE;
    g_signal_emit_by_name(src, "submit-request", b, peer.c_str(), &ok);
    g_bytes_unref(b);
    registry.count(ok ? &ServerCounters::requests_applied : &ServerCounters::requests_refused);
    all_accepted = all_accepted && ok;
  }
  gst_object_unref(src);
  const auto code = static_cast<GstRTSPStatusCode>(balance::set_parameter_status(body, all_accepted));
  respond(ctx, code);
  if (code == GST_RTSP_STS_PARAMETER_NOT_UNDERSTOOD) {
    gst_rtsp_message_add_header(ctx->response, GST_RTSP_HDR_CONTENT_TYPE, "text/parameters");
    gst_rtsp_message_set_body(ctx->response, reinterpret_cast<const guint8 *>(body.not_understood.data()),
                              static_cast<guint>(body.not_understood.size()));
  }
  return GST_RTSP_OK;
}

// GstRTSPClient's "closed": the watch was destroyed and the client's
// sessions cleaned up, in the client's thread; the server stops that thread.
static void volray_rtsp_client_closed(GstRTSPClient *client) {
  ClientPrivate *priv = VOLRAY_RTSP_CLIENT(client)->priv;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    priv->watch_gone = true;
    if (priv->context) g_main_context_unref(priv->context);
    priv->context = nullptr;
  }
  auto *parent = GST_RTSP_CLIENT_CLASS(volray_rtsp_client_parent_class);
  if (parent->closed) parent->closed(client);
}

static void volray_rtsp_client_finalize(GObject *object) {
  ClientPrivate *priv = VOLRAY_RTSP_CLIENT(object)->priv;
  if (priv->context) g_main_context_unref(priv->context);
  delete priv;
  G_OBJECT_CLASS(volray_rtsp_client_parent_class)->finalize(object);
}

static void volray_rtsp_client_class_init(VolrayRtspClientClass *klass) {
  G_OBJECT_CLASS(klass)->finalize = volray_rtsp_client_finalize;
  GstRTSPClientClass *client_class = GST_RTSP_CLIENT_CLASS(klass);
  client_class->params_set = volray_rtsp_client_params_set;
  client_class->closed = volray_rtsp_client_closed;
  client_class->new_session = volray_rtsp_client_new_session;
  client_class->pre_options_request = volray_rtsp_client_check_session;
  client_class->pre_describe_request = volray_rtsp_client_check_session;
  client_class->pre_setup_request = volray_rtsp_client_check_session;
  client_class->pre_play_request = volray_rtsp_client_check_session;
  client_class->pre_pause_request = volray_rtsp_client_check_session;
  client_class->pre_teardown_request = volray_rtsp_client_check_session;
  client_class->pre_set_parameter_request = volray_rtsp_client_check_session;
  client_class->pre_get_parameter_request = volray_rtsp_client_check_session;
  client_class->pre_announce_request = volray_rtsp_client_check_session;
  client_class->pre_record_request = volray_rtsp_client_check_session;
}

static void volray_rtsp_client_init(VolrayRtspClient *self) { self->priv = new ClientPrivate; }

GstRTSPClient *volray_rtsp_client_new(std::shared_ptr<SessionRegistry> registry) {
  auto *client = static_cast<VolrayRtspClient *>(g_object_new(VOLRAY_TYPE_RTSP_CLIENT, nullptr));
  client->priv->registry = std::move(registry);
  return GST_RTSP_CLIENT(client);
}

void volray_rtsp_client_set_context(VolrayRtspClient *client, GMainContext *context) {
  ClientPrivate *priv = client->priv;
  std::lock_guard<std::mutex> guard(priv->lock);
  if (priv->context) g_main_context_unref(priv->context);
  priv->context = context ? g_main_context_ref(context) : nullptr;
}

bool volray_rtsp_client_close_in_context(VolrayRtspClient *client, std::chrono::milliseconds timeout) {
  ClientPrivate *priv = client->priv;
  GMainContext *context = nullptr;
  {
    std::lock_guard<std::mutex> guard(priv->lock);
    if (priv->watch_gone) return true;  // nothing left to close in its thread
    if (priv->context) context = g_main_context_ref(priv->context);
  }
  if (!context) return false;
  auto done = std::make_shared<CloseDone>();
  // Queued to the thread that iterates the context (or run here if none
  // owns it).  A thread whose loop ended went with the client's watch:
  // watch_gone above, since nothing would run the call then.
  g_main_context_invoke_full(context, G_PRIORITY_DEFAULT, close_in_this_thread,
                             new CloseCall{GST_RTSP_CLIENT(g_object_ref(client)), done}, free_close_call);
  g_main_context_unref(context);
  std::unique_lock<std::mutex> wait(done->lock);
  return done->cv.wait_for(wait, timeout, [&] { return done->done; });
}
