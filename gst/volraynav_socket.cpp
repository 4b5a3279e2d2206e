// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraynav_socket.h"

namespace balance {

void SocketTransport::close() {
  if (socket_) g_socket_close(socket_, nullptr);
  g_clear_object(&socket_);
  g_clear_object(&address_);
}

bool SocketTransport::send(const RequestRoute &route, const guint8 *data, gsize size, std::string &error,
                           bool &connected_now) {
  const bool tcp = route.protocol == NavProtocol::Tcp;
  connected_now = false;
  if (!socket_ || route.host != host_ || route.port != port_ || tcp != tcp_) {
    close();
    if (!open(route.host, route.port, tcp, error)) return false;
    connected_now = tcp;
  }
  GError *err = nullptr;
  gsize done = 0;
  while (done < size) {
    const auto *chunk = reinterpret_cast<const gchar *>(data + done);
    const gssize n = tcp ? g_socket_send(socket_, chunk, size - done, nullptr, &err)
                         : g_socket_send_to(socket_, address_, chunk, size - done, nullptr, &err);
    if (n <= 0) {
      error = err ? err->message : "connection closed";
      g_clear_error(&err);
      close();
      return false;
    }
    done += static_cast<gsize>(n);
  }
  return true;
}

bool SocketTransport::open(const std::string &host, guint port, bool tcp, std::string &error) {
  GError *err = nullptr;
  GResolver *resolver = g_resolver_get_default();
  GList *list = g_resolver_lookup_by_name(resolver, host.c_str(), nullptr, &err);
  g_object_unref(resolver);
  if (!list) {
    error = std::string("cannot resolve ") + host + ": " + (err ? err->message : "no address");
    g_clear_error(&err);
    return false;
  }
  GInetAddress *inet = G_INET_ADDRESS(list->data);
  address_ = g_inet_socket_address_new(inet, static_cast<guint16>(port));
  socket_ = g_socket_new(g_inet_address_get_family(inet), tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM,
                         tcp ? G_SOCKET_PROTOCOL_TCP : G_SOCKET_PROTOCOL_UDP, &err);
  g_resolver_free_addresses(list);
  if (socket_) {
    g_socket_set_timeout(socket_, 2);  // seconds: a dead server must not hang the sender
    if (tcp && !g_socket_connect(socket_, address_, nullptr, &err)) g_clear_object(&socket_);
  }
  if (!socket_) {
    error = std::string("cannot ") + (tcp ? "connect to " : "open a socket for ") + host + ":" + std::to_string(port) +
            ": " + (err ? err->message : "unknown error");
    g_clear_error(&err);
    g_clear_object(&address_);
    return false;
  }
  host_ = host;
  port_ = port;
  tcp_ = tcp;
  return true;
}

}  // namespace balance
