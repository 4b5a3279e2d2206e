// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's browser side (web_server.h).
#include "tools/volray-server/web_server.h"

#include <libsoup/soup.h>

#include <map>
#include <utility>
#include <vector>

#include "tools/volray-server/media_factory.h"
#include "tools/volray-server/web_session.h"

GST_DEBUG_CATEGORY_EXTERN(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

namespace balance {

namespace {

const char *kRealm = "volray-server";

// Uninstalled use (this program in the build tree) serves the source tree's
// page and the build's module; an installed one its data directory.
bool uninstalled() {
  gchar *exe = g_file_read_link("/proc/self/exe", nullptr);
  const bool in_build = exe && g_str_has_prefix(exe, VOLRAY_BUILD_ROOT "/");
  g_free(exe);
  return in_build;
}

const char *content_type(const std::string &name) {
  static const std::pair<const char *, const char *> types[] = {{".html", "text/html; charset=utf-8"},
                                                                {".js", "text/javascript; charset=utf-8"},
                                                                {".mjs", "text/javascript; charset=utf-8"},
                                                                {".css", "text/css; charset=utf-8"},
                                                                {".json", "application/json"},
                                                                {".wasm", "application/wasm"}};
  for (const auto &t : types)
    if (g_str_has_suffix(name.c_str(), t.first)) return t.second;
  return "application/octet-stream";
}

void respond_text(SoupServerMessage *msg, guint status, const char *type, const std::string &body) {
  soup_server_message_set_status(msg, status, nullptr);
  soup_server_message_set_response(msg, type, SOUP_MEMORY_COPY, body.data(), body.size());
}

void respond_file(SoupServerMessage *msg, const std::string &path) {
  gchar *data = nullptr;
  gsize size = 0;
  if (!g_file_get_contents(path.c_str(), &data, &size, nullptr)) {
    respond_text(msg, SOUP_STATUS_NOT_FOUND, "text/plain", "not found\n");
    return;
  }
  soup_server_message_set_status(msg, SOUP_STATUS_OK, nullptr);
  soup_server_message_set_response(msg, content_type(path), SOUP_MEMORY_TAKE, data, size);
  // The page is a development build's: never a stale copy after a rebuild.
  soup_message_headers_replace(soup_server_message_get_response_headers(msg), "Cache-Control", "no-cache");
}

std::string escape(const std::string &s) {
  gchar *e = g_markup_escape_text(s.c_str(), -1);
  std::string out(e);
  g_free(e);
  return out;
}

std::string uri_escape(const std::string &s) {
  gchar *e = g_uri_escape_string(s.c_str(), nullptr, FALSE);
  std::string out(e);
  g_free(e);
  return out;
}

// "/PREFIX/NAME" -> NAME (unescaped), or "" when the path is anything else.
std::string path_name(const char *path, const char *prefix) {
  if (!g_str_has_prefix(path, prefix)) return {};
  const char *rest = path + strlen(prefix);
  if (*rest == '\0' || strchr(rest, '/')) return {};
  gchar *u = g_uri_unescape_string(rest, nullptr);
  std::string out(u ? u : "");
  g_free(u);
  return out;
}

std::string peer_of(SoupServerMessage *msg) {
  GSocketAddress *a = soup_server_message_get_remote_address(msg);
  if (!G_IS_INET_SOCKET_ADDRESS(a)) return "?";
  gchar *host = g_inet_address_to_string(g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(a)));
  std::string out = std::string(host) + ":" + std::to_string(g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(a)));
  g_free(host);
  return out;
}

}  // namespace

struct Drop;

struct WebServer::Impl {
  ServerConfig config;
  std::shared_ptr<SessionRegistry> registry;
  ElementOptions source_options, encoder_options;
  std::map<std::string, std::string> users;  // name -> password
  GTlsCertificate *cert = nullptr;
  SoupServer *server = nullptr;
  GMainContext *context = nullptr;
  std::map<WebSession *, std::shared_ptr<WebSession>> sessions;
  std::shared_ptr<bool> alive = std::make_shared<bool>(true);  // for idle callbacks after the server

  const ServerMount *mount(const std::string &name) const {
    for (const ServerMount &m : config.mounts)
      if (m.name == name) return &m;
    return nullptr;
  }
  void on_http(SoupServerMessage *msg, const char *path);
  void on_websocket(SoupServerMessage *msg, const char *path, SoupWebsocketConnection *ws);
};

// A session to drop once it has ended (while the server lives).
struct Drop {
  std::weak_ptr<bool> server;
  WebServer::Impl *impl;
  std::shared_ptr<WebSession *> key;
};

void WebServer::Impl::on_http(SoupServerMessage *msg, const char *path) {
  const char *method = soup_server_message_get_method(msg);
  if (strcmp(method, "GET") != 0 && strcmp(method, "HEAD") != 0) {
    respond_text(msg, SOUP_STATUS_METHOD_NOT_ALLOWED, "text/plain", "GET only\n");
    return;
  }
  if (strcmp(path, "/") == 0) {
    std::string body =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>volray-server</title></head>\n"
        "<body><h1>Volumes</h1>\n<ul>\n";
    for (const ServerMount &m : config.mounts)
      body += "<li><a href=\"/view/" + escape(uri_escape(m.name)) + "\">" + escape(m.name) + "</a> (" +
              escape(m.location.empty() ? "dataset " + m.dataset : m.location) + ")</li>\n";
    body += "</ul>\n</body></html>\n";
    respond_text(msg, SOUP_STATUS_OK, "text/html; charset=utf-8", body);
    return;
  }
  std::string name = path_name(path, "/view/");
  if (!name.empty()) {
    if (!mount(name))
      respond_text(msg, SOUP_STATUS_NOT_FOUND, "text/plain", "no volume " + name + "\n");
    else
      respond_file(msg, page_dir() + "/index.html");
    return;
  }
  name = path_name(path, "/web/");
  // Only plain file names of the page's folder (no "..", no hidden files).
  if (!name.empty() && name[0] != '.' && name.find('/') == std::string::npos) {
    respond_file(msg, name == "balance_decoder.wasm" ? wasm_path() : page_dir() + "/" + name);
    return;
  }
  respond_text(msg, SOUP_STATUS_NOT_FOUND, "text/plain", "not found\n");
}

void WebServer::Impl::on_websocket(SoupServerMessage *msg, const char *path, SoupWebsocketConnection *ws) {
  const std::string name = path_name(path, "/ws/");
  const ServerMount *m = mount(name);
  if (!m) {
    soup_websocket_connection_close(ws, SOUP_WEBSOCKET_CLOSE_POLICY_VIOLATION, "no such volume");
    return;
  }
  if (registry->snapshot().size() >= static_cast<size_t>(config.max_sessions)) {
    // snapshot()'s references go with it.
    soup_websocket_connection_close(ws, 1013, "too many sessions");  // RFC 6455's "try again later"
    return;
  }
  // The TCP socket under the connection (under TLS too): its TCP_INFO is
  // the session's own link.
  GSocket *socket = soup_server_message_get_socket(msg);
  if (!socket) {
    GIOStream *io = soup_websocket_connection_get_io_stream(ws);
    if (G_IS_TLS_CONNECTION(io)) {
      GIOStream *base = nullptr;
      g_object_get(io, "base-io-stream", &base, nullptr);
      if (G_IS_SOCKET_CONNECTION(base)) socket = g_socket_connection_get_socket(G_SOCKET_CONNECTION(base));
      if (base) g_object_unref(base);
    } else if (G_IS_SOCKET_CONNECTION(io)) {
      socket = g_socket_connection_get_socket(G_SOCKET_CONNECTION(io));
    }
  }
  // The page sends 120-byte requests and short texts; libsoup closes the
  // socket (1009) on a message over this, rather than buffering megabytes.
  soup_websocket_connection_set_max_incoming_payload_size(ws, 64 * 1024);
  WebSession::Setup setup{&config, m, &source_options, &encoder_options, registry, context, peer_of(msg)};
  auto holder = std::make_shared<WebSession *>(nullptr);
  auto drop = std::make_shared<Drop>(Drop{alive, this, holder});
  auto session = std::make_shared<WebSession>(setup, ws, socket, [drop]() {
    // Dropped from the context's next iteration: not inside its own signal.
    GSource *s = g_idle_source_new();
    g_source_set_callback(
        s,
        [](gpointer d) -> gboolean {
          auto &dr = **static_cast<std::shared_ptr<Drop> *>(d);
          if (!dr.server.expired()) dr.impl->sessions.erase(*dr.key);
          return G_SOURCE_REMOVE;
        },
        new std::shared_ptr<Drop>(drop), [](gpointer d) { delete static_cast<std::shared_ptr<Drop> *>(d); });
    g_source_attach(s, drop->impl->context);
    g_source_unref(s);
  });
  *holder = session.get();
  registry->count(&ServerCounters::web_sessions);
  if (session->start()) sessions[session.get()] = session;
}

WebServer::WebServer(const ServerConfig &config, std::shared_ptr<SessionRegistry> registry) : impl_(new Impl) {
  Impl &p = *impl_;
  p.config = config;
  p.registry = std::move(registry);
  p.source_options = parse_element_options("volraysrc", config.source_options, "--source-options");
  p.encoder_options = parse_element_options("balanceenc", config.encoder_options, "--encoder-options");
  if (!config.users_file.empty())
    for (const auto &u : parse_users(read_text_file(config.users_file), config.users_file)) p.users[u.first] = u.second;
  if (!config.cert_file.empty()) {
    GError *err = nullptr;
    p.cert = g_tls_certificate_new_from_files(config.cert_file.c_str(), config.key_file.c_str(), &err);
    if (!p.cert) {
      std::string msg = "TLS certificate " + config.cert_file + " / key " + config.key_file + ": " + err->message;
      g_error_free(err);
      throw ServerError(msg);
    }
  }
}

WebServer::~WebServer() {
  Impl &p = *impl_;
  p.alive.reset();
  p.sessions.clear();  // their pipelines stop, their sockets close
  if (p.server) {
    soup_server_disconnect(p.server);
    g_object_unref(p.server);
  }
  if (p.cert) g_object_unref(p.cert);
  if (p.context) g_main_context_unref(p.context);
}

void WebServer::listen(GMainContext *context) {
  Impl &p = *impl_;
  p.context = g_main_context_ref(context);
  g_main_context_push_thread_default(context);
  p.server =
      SOUP_SERVER(g_object_new(SOUP_TYPE_SERVER, "server-header", "volray-server", "tls-certificate", p.cert, nullptr));
  if (!p.users.empty()) {
    // Basic (what a script puts in the URL) and Digest (what a browser
    // prefers) from the same users file, on every path.
    SoupAuthDomain *basic = soup_auth_domain_basic_new("realm", kRealm, nullptr);
    soup_auth_domain_basic_set_auth_callback(
        basic,
        [](SoupAuthDomain *, SoupServerMessage *, const char *user, const char *password, gpointer d) -> gboolean {
          auto *impl = static_cast<Impl *>(d);
          auto it = impl->users.find(user);
          const bool ok = it != impl->users.end() && it->second == password;
          if (!ok) impl->registry->count(&ServerCounters::web_refused);
          return ok;
        },
        &p, nullptr);
    SoupAuthDomain *digest = soup_auth_domain_digest_new("realm", kRealm, nullptr);
    soup_auth_domain_digest_set_auth_callback(
        digest,
        [](SoupAuthDomain *, SoupServerMessage *, const char *user, gpointer d) -> char * {
          auto *impl = static_cast<Impl *>(d);
          auto it = impl->users.find(user);
          if (it == impl->users.end()) {
            impl->registry->count(&ServerCounters::web_refused);
            return nullptr;
          }
          return soup_auth_domain_digest_encode_password(user, kRealm, it->second.c_str());
        },
        &p, nullptr);
    for (SoupAuthDomain *d : {basic, digest}) {
      soup_auth_domain_add_path(d, "/");
      soup_server_add_auth_domain(p.server, d);
      g_object_unref(d);
    }
  }
  soup_server_add_handler(
      p.server, nullptr,
      [](SoupServer *, SoupServerMessage *msg, const char *path, GHashTable *, gpointer d) {
        static_cast<Impl *>(d)->on_http(msg, path);
      },
      &p, nullptr);
  soup_server_add_websocket_handler(
      p.server, "/ws", nullptr, nullptr,
      [](SoupServer *, SoupServerMessage *msg, const char *path, SoupWebsocketConnection *ws, gpointer d) {
        static_cast<Impl *>(d)->on_websocket(msg, path, ws);
      },
      &p, nullptr);
  GError *err = nullptr;
  GSocketAddress *address = g_inet_socket_address_new_from_string(p.config.address.c_str(), p.config.http_port);
  const auto options = p.cert ? SOUP_SERVER_LISTEN_HTTPS : static_cast<SoupServerListenOptions>(0);
  const bool ok = address && soup_server_listen(p.server, address, options, &err);
  if (address) g_object_unref(address);
  g_main_context_pop_thread_default(context);
  if (!ok) {
    std::string msg = "cannot listen for HTTP on " + p.config.address + ":" + std::to_string(p.config.http_port) +
                      ": " + (err ? err->message : "bad address");
    g_clear_error(&err);
    throw ServerError(msg);
  }
}

int WebServer::port() const {
  if (!impl_->server) return -1;
  GSList *uris = soup_server_get_uris(impl_->server);
  const int port = uris ? g_uri_get_port(static_cast<GUri *>(uris->data)) : -1;
  g_slist_free_full(uris, reinterpret_cast<GDestroyNotify>(g_uri_unref));
  return port;
}

bool WebServer::tls() const { return impl_->cert != nullptr; }

std::string WebServer::page_dir() { return uninstalled() ? VOLRAY_WEB_SOURCE_DIR : VOLRAY_WEB_INSTALLED_DIR; }

std::string WebServer::wasm_path() {
  return std::string(uninstalled() ? VOLRAY_WEB_BUILD_DIR : VOLRAY_WEB_INSTALLED_DIR) + "/balance_decoder.wasm";
}

}  // namespace balance
