// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's core (see volray_server.h): the GstRTSPServer with its
// authentication, TLS and one media factory per mount.
#include "tools/volray-server/volray_server.h"

#include <gst/rtsp-server/rtsp-server.h>

#include <chrono>
#include <map>

#include "tools/volray-server/media_factory.h"
#include "tools/volray-server/rtsp_client.h"
#include "tools/volray-server/rtsp_thread_pool.h"
#ifdef VOLRAY_HAVE_WEB
#include "tools/volray-server/web_server.h"
#endif

GST_DEBUG_CATEGORY(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

namespace {

const char *kRole = "viewer";
// How long the server's end waits for its media to unprepare: one takes
// milliseconds (its pipeline to NULL, its GL context released).
constexpr std::chrono::milliseconds kUnprepareWait{5000};
// How long it waits for a connection's thread to close it: that thread runs
// only the connection's watch and the requests it handles.
constexpr std::chrono::milliseconds kCloseWait{2000};

// A GstRTSPServer that makes VolrayRtspClients.
struct ServerPrivate {
  std::shared_ptr<balance::SessionRegistry> registry;
};

}  // namespace

G_BEGIN_DECLS
#define VOLRAY_TYPE_RTSP_SERVER (volray_rtsp_server_get_type())
G_DECLARE_FINAL_TYPE(VolrayRtspServer, volray_rtsp_server, VOLRAY, RTSP_SERVER, GstRTSPServer)
G_END_DECLS

struct _VolrayRtspServer {
  GstRTSPServer parent;
  ServerPrivate *priv;
};

G_DEFINE_TYPE(VolrayRtspServer, volray_rtsp_server, GST_TYPE_RTSP_SERVER)

// GstRTSPServer's own create_client, making our client type.
static GstRTSPClient *volray_rtsp_server_create_client(GstRTSPServer *server) {
  GstRTSPClient *c = volray_rtsp_client_new(VOLRAY_RTSP_SERVER(server)->priv->registry);
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(server);
  gst_rtsp_client_set_session_pool(c, pool);
  g_object_unref(pool);
  GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(server);
  gst_rtsp_client_set_mount_points(c, mounts);
  g_object_unref(mounts);
  if (GstRTSPAuth *auth = gst_rtsp_server_get_auth(server)) {
    gst_rtsp_client_set_auth(c, auth);
    g_object_unref(auth);
  }
  GstRTSPThreadPool *threads = gst_rtsp_server_get_thread_pool(server);
  gst_rtsp_client_set_thread_pool(c, threads);
  g_object_unref(threads);
  gst_rtsp_client_set_content_length_limit(c, 4 * balance::kMaxSetParameterBody);
  return c;
}

static void volray_rtsp_server_finalize(GObject *object) {
  delete VOLRAY_RTSP_SERVER(object)->priv;
  G_OBJECT_CLASS(volray_rtsp_server_parent_class)->finalize(object);
}

static void volray_rtsp_server_class_init(VolrayRtspServerClass *klass) {
  G_OBJECT_CLASS(klass)->finalize = volray_rtsp_server_finalize;
  GST_RTSP_SERVER_CLASS(klass)->create_client = volray_rtsp_server_create_client;
}

static void volray_rtsp_server_init(VolrayRtspServer *self) { self->priv = new ServerPrivate; }

namespace balance {

struct VolrayServer::Impl {
  ServerConfig config;
  GstRTSPServer *server = nullptr;
  GstRTSPAuth *auth = nullptr;
  GMainContext *context = nullptr;
  guint server_source = 0;
  GSource *cleanup_source = nullptr;
  // Shared with the clients and the media callbacks: a media may go after the server.
  std::shared_ptr<SessionRegistry> registry = std::make_shared<SessionRegistry>();
#ifdef VOLRAY_HAVE_WEB
  std::unique_ptr<WebServer> web;  // --http
#endif
  ~Impl() {
    g_clear_object(&auth);
    g_clear_object(&server);
  }
};

namespace {

// Basic and digest logins of the users file, or (TLS without a login) everyone
// who connects as a viewer; a certificate for rtsps.  Throws ServerError.
GstRTSPAuth *make_auth(const ServerConfig &config) {
  const bool login = !config.users_file.empty(), tls = !config.cert_file.empty();
  // Read before anything is made: nothing to undo when it is bad.
  const auto users = login ? parse_users(read_text_file(config.users_file), config.users_file)
                           : std::vector<std::pair<std::string, std::string>>();
  GTlsCertificate *cert = nullptr;
  if (tls) {
    GError *err = nullptr;
    cert = g_tls_certificate_new_from_files(config.cert_file.c_str(), config.key_file.c_str(), &err);
    if (!cert) {
      std::string msg = "TLS certificate " + config.cert_file + " / key " + config.key_file + ": " + err->message;
      g_error_free(err);
      throw ServerError(msg);
    }
  }
  GstRTSPAuth *auth = gst_rtsp_auth_new();
  GstRTSPToken *token = gst_rtsp_token_new(GST_RTSP_TOKEN_MEDIA_FACTORY_ROLE, G_TYPE_STRING, kRole, nullptr);
  if (login) {
    for (const auto &u : users) {
      gchar *basic = gst_rtsp_auth_make_basic(u.first.c_str(), u.second.c_str());
      gst_rtsp_auth_add_basic(auth, basic, token);
      g_free(basic);
      gst_rtsp_auth_add_digest(auth, u.first.c_str(), u.second.c_str(), token);
    }
    gst_rtsp_auth_set_supported_methods(auth,
                                        static_cast<GstRTSPAuthMethod>(GST_RTSP_AUTH_BASIC | GST_RTSP_AUTH_DIGEST));
    gst_rtsp_auth_set_realm(auth, "volray-server");
  } else {
    gst_rtsp_auth_set_default_token(auth, token);
  }
  gst_rtsp_token_unref(token);
  if (cert) {
    gst_rtsp_auth_set_tls_certificate(auth, cert);
    g_object_unref(cert);
  }
  return auth;
}

GstRTSPFilterResult collect_media(GstRTSPSession *, GstRTSPSessionMedia *, gpointer) { return GST_RTSP_FILTER_REF; }

}  // namespace

const ServerConfig &VolrayServer::config() const { return impl_->config; }

VolrayServer::VolrayServer(const ServerConfig &config) : impl_(new Impl) {
  impl_->config = config;
  const ServerConfig &c = impl_->config;
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(volray_server_debug, "volrayserver", 0, "volray-server");
    g_once_init_leave(&once, 1);
  }
  check_config(c);
  for (const char *e : {"volraysrc", "balanceenc", "rtpbalancepay"})
    if (GstElementFactory *f = gst_element_factory_find(e))
      gst_object_unref(f);
    else
      throw ServerError(std::string("the element ") + e + " is not found (GST_PLUGIN_PATH?)");

  auto *srv = static_cast<VolrayRtspServer *>(g_object_new(VOLRAY_TYPE_RTSP_SERVER, nullptr));
  srv->priv->registry = impl_->registry;
  impl_->server = GST_RTSP_SERVER(srv);
  gst_rtsp_server_set_address(impl_->server, c.address.c_str());
  gst_rtsp_server_set_service(impl_->server, std::to_string(c.port).c_str());
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
  gst_rtsp_session_pool_set_max_sessions(pool, static_cast<guint>(c.max_sessions));
  g_object_unref(pool);
  // A thread per client connection (the default is one for all): preparing a
  // media (EGL context, shaders, the volume) must not hold up the others.
  GstRTSPThreadPool *threads = volray_rtsp_thread_pool_new(c.max_sessions + 2);
  gst_rtsp_server_set_thread_pool(impl_->server, threads);
  g_object_unref(threads);

  tls_ = !c.cert_file.empty();
  if (!c.users_file.empty() || tls_) {
    impl_->auth = make_auth(c);
    gst_rtsp_server_set_auth(impl_->server, impl_->auth);
  }

  if (c.http_port >= 0) {
#ifdef VOLRAY_HAVE_WEB
    impl_->web.reset(new WebServer(c, impl_->registry));
#else
    throw ServerError("--http: this volray-server was built without web support (libsoup-3.0-dev)");
#endif
  }

  GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(impl_->server);
  try {
    for (const ServerMount &m : c.mounts) {
      GstRTSPMediaFactory *f = GST_RTSP_MEDIA_FACTORY(volray_media_factory_new(c, m, impl_->registry));
      if (impl_->auth)
        gst_rtsp_media_factory_add_role(f, kRole, GST_RTSP_PERM_MEDIA_FACTORY_ACCESS, G_TYPE_BOOLEAN, TRUE,
                                        GST_RTSP_PERM_MEDIA_FACTORY_CONSTRUCT, G_TYPE_BOOLEAN, TRUE, nullptr);
      if (tls_)
        gst_rtsp_media_factory_set_protocols(
            f, static_cast<GstRTSPLowerTrans>(GST_RTSP_LOWER_TRANS_TCP | GST_RTSP_LOWER_TRANS_UDP));
      gst_rtsp_mount_points_add_factory(mounts, ("/" + m.name).c_str(), f);  // takes f
    }
  } catch (...) {
    g_object_unref(mounts);
    throw;
  }
  g_object_unref(mounts);
}

VolrayServer::~VolrayServer() {
  if (impl_->cleanup_source) {
    g_source_destroy(impl_->cleanup_source);
    g_source_unref(impl_->cleanup_source);
  }
  if (impl_->server_source) {
    GSource *s = g_main_context_find_source_by_id(impl_->context, impl_->server_source);
    if (s) g_source_destroy(s);
  }
#ifdef VOLRAY_HAVE_WEB
  impl_->web.reset();  // its sessions end, their sockets close
#endif
  if (impl_->server) {
    // Close every connection, each in the thread that serves it
    // (rtsp_client.h says why): their sessions and media go.
    GList *clients = gst_rtsp_server_client_filter(impl_->server, nullptr, nullptr);
    for (GList *l = clients; l; l = l->next) {
      auto *c = GST_RTSP_CLIENT(l->data);
      if (!VOLRAY_IS_RTSP_CLIENT(c) || !volray_rtsp_client_close_in_context(VOLRAY_RTSP_CLIENT(c), kCloseWait)) {
        GST_WARNING("closing a connection from outside its thread");
        gst_rtsp_client_close(c);
      }
    }
    g_list_free_full(clients, g_object_unref);
    GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
    gst_rtsp_session_pool_filter(
        pool, [](GstRTSPSessionPool *, GstRTSPSession *, gpointer) { return GST_RTSP_FILTER_REMOVE; }, nullptr);
    g_object_unref(pool);
    GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(impl_->server);
    for (const ServerMount &m : impl_->config.mounts)
      gst_rtsp_mount_points_remove_factory(mounts, ("/" + m.name).c_str());
    g_object_unref(mounts);
    // A closed connection's media unprepares on that connection's pool
    // thread, which nobody joins: without this wait its volraysrc could still
    // be in EGL and the driver after the server is gone, as the process
    // exits.
    if (!impl_->registry->wait_until_empty(kUnprepareWait))
      GST_WARNING("media still not unprepared after %lld ms", static_cast<long long>(kUnprepareWait.count()));
  }
  g_clear_object(&impl_->auth);
  g_clear_object(&impl_->server);
  if (impl_->context) g_main_context_unref(impl_->context);
  impl_->registry->clear();
}

void VolrayServer::attach(GMainContext *context) {
  GError *err = nullptr;
  impl_->context = context ? g_main_context_ref(context) : g_main_context_ref(g_main_context_default());
  GSource *source = gst_rtsp_server_create_source(impl_->server, nullptr, &err);
  if (!source) {
    std::string msg = "cannot listen on " + impl_->config.address + ":" + std::to_string(impl_->config.port) + ": " +
                      (err ? err->message : "unknown error");
    g_clear_error(&err);
    throw ServerError(msg);
  }
  impl_->server_source = g_source_attach(source, impl_->context);
  g_source_unref(source);
  // Sessions of clients that vanished (UDP, no TEARDOWN) time out here.
  impl_->cleanup_source = g_timeout_source_new_seconds(2);
  g_source_set_callback(
      impl_->cleanup_source,
      [](gpointer pool) -> gboolean {
        gst_rtsp_session_pool_cleanup(GST_RTSP_SESSION_POOL(pool));
        return G_SOURCE_CONTINUE;
      },
      gst_rtsp_server_get_session_pool(impl_->server), g_object_unref);
  g_source_attach(impl_->cleanup_source, impl_->context);
#ifdef VOLRAY_HAVE_WEB
  if (impl_->web) impl_->web->listen(impl_->context);
#endif
}

int VolrayServer::http_port() const {
#ifdef VOLRAY_HAVE_WEB
  if (impl_->web) return impl_->web->port();
#endif
  return -1;
}

int VolrayServer::port() const { return gst_rtsp_server_get_bound_port(impl_->server); }

std::vector<SessionInfo> VolrayServer::sessions() const {
  // Which RTSP session shows which media (none before SETUP).
  std::map<const void *, std::string> ids;
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
  GList *list = gst_rtsp_session_pool_filter(
      pool, [](GstRTSPSessionPool *, GstRTSPSession *, gpointer) { return GST_RTSP_FILTER_REF; }, nullptr);
  for (GList *l = list; l; l = l->next) {
    GstRTSPSession *session = GST_RTSP_SESSION(l->data);
    GList *medias = gst_rtsp_session_filter(session, collect_media, nullptr);
    for (GList *m = medias; m; m = m->next)
      ids[gst_rtsp_session_media_get_media(GST_RTSP_SESSION_MEDIA(m->data))] = gst_rtsp_session_get_sessionid(session);
    g_list_free_full(medias, g_object_unref);
  }
  g_list_free_full(list, g_object_unref);
  g_object_unref(pool);
  std::vector<SessionInfo> out;
  for (auto &entry : impl_->registry->snapshot()) {
    SessionInfo s;
    static_cast<MediaFigures &>(s) = entry.second;  // the snapshot's references
    auto it = ids.find(entry.first);
    if (it != ids.end()) s.session_id = it->second;
    out.push_back(s);
  }
  return out;
}

void VolrayServer::release(std::vector<SessionInfo> &sessions) {
  for (auto &s : sessions) {
    if (s.source) gst_object_unref(s.source);
    if (s.encoder) gst_object_unref(s.encoder);
  }
  sessions.clear();
}

VolrayServer::Counters VolrayServer::counters() const { return impl_->registry->counters(); }

}  // namespace balance
