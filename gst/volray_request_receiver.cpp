// SPDX-License-Identifier: LGPL-2.1-or-later
// RequestReceiver (volray_request_receiver.h): a GSocket server in one thread.
// The thread polls its sockets and a GCancellable's fd together, so stop()
// wakes it at once; all sockets are non-blocking, so a slow or silent peer
// never stalls the others.
#include "gst/volray_request_receiver.h"

#include <memory>
#include <stdexcept>
#include <vector>

GST_DEBUG_CATEGORY_STATIC(volray_request_debug);
#define GST_CAT_DEFAULT volray_request_debug

namespace balance {

namespace {

void init_debug() {
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(volray_request_debug, "volrayrequest", 0, "volraysrc frame request receiver");
    g_once_init_leave(&once, 1);
  }
}

std::string peer_name(GSocket *socket) {
  GSocketAddress *addr = g_socket_get_remote_address(socket, nullptr);
  if (!addr) return "?";
  std::string name = "?";
  if (G_IS_INET_SOCKET_ADDRESS(addr)) {
    gchar *ip = g_inet_address_to_string(g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(addr)));
    name = std::string(ip) + ":" + std::to_string(g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(addr)));
    g_free(ip);
  }
  g_object_unref(addr);
  return name;
}

struct TcpClient {
  GSocket *socket;
  std::string peer;
  std::vector<guint8> pending;  // bytes of an incomplete message
};

}  // namespace

RequestReceiver::RequestReceiver(GObject *owner, Callback callback) : owner_(owner), callback_(std::move(callback)) {
  init_debug();
}

RequestReceiver::~RequestReceiver() { stop(); }

void RequestReceiver::start(const std::string &address, guint16 port, RequestProtocol protocol) {
  stop();
  protocol_ = protocol;
  GError *err = nullptr;
  GInetAddress *inet = g_inet_address_new_from_string(address.c_str());
  if (!inet) {
    // A host name: resolve it (synchronously; this runs in start()).
    GResolver *resolver = g_resolver_get_default();
    GList *list = g_resolver_lookup_by_name(resolver, address.c_str(), nullptr, &err);
    g_object_unref(resolver);
    if (!list) {
      std::string msg = "cannot resolve \"" + address + "\": " + (err ? err->message : "no address");
      g_clear_error(&err);
      throw std::runtime_error(msg);
    }
    inet = G_INET_ADDRESS(g_object_ref(list->data));
    g_resolver_free_addresses(list);
  }
  GSocketAddress *sa = g_inet_socket_address_new(inet, port);
  const GSocketFamily family = g_inet_address_get_family(inet);
  g_object_unref(inet);
  const bool tcp = protocol == RequestProtocol::Tcp;
  socket_ = g_socket_new(family, tcp ? G_SOCKET_TYPE_STREAM : G_SOCKET_TYPE_DATAGRAM,
                         tcp ? G_SOCKET_PROTOCOL_TCP : G_SOCKET_PROTOCOL_UDP, &err);
  bool ok = socket_ != nullptr;
  if (ok) {
    g_socket_set_blocking(socket_, FALSE);
    ok = g_socket_bind(socket_, sa, TRUE, &err) && (!tcp || g_socket_listen(socket_, &err));
  }
  g_object_unref(sa);
  if (!ok) {
    std::string msg = "cannot listen on " + address + ":" + std::to_string(port) + " (" + (tcp ? "tcp" : "udp") +
                      "): " + (err ? err->message : "unknown error");
    g_clear_error(&err);
    g_clear_object(&socket_);
    throw std::runtime_error(msg);
  }
  GSocketAddress *local = g_socket_get_local_address(socket_, nullptr);
  bound_port_ = local ? g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(local)) : port;
  if (local) g_object_unref(local);
  cancel_ = g_cancellable_new();
  {
    std::lock_guard<std::mutex> decide(filter_lock_);
    filter_ = SequenceFilter();
  }
  {
    std::lock_guard<std::mutex> guard(stats_lock_);
    stats_ = RequestReceiverStats();
  }
  thread_ = std::thread([this] { run(); });
  GST_INFO_OBJECT(owner_, "frame requests on %s:%u (%s)", address.c_str(), bound_port_, tcp ? "tcp" : "udp");
}

void RequestReceiver::stop() {
  if (cancel_) g_cancellable_cancel(cancel_);
  if (thread_.joinable()) thread_.join();
  g_clear_object(&cancel_);
  if (socket_) g_socket_close(socket_, nullptr);
  g_clear_object(&socket_);
}

RequestReceiverStats RequestReceiver::stats() const {
  std::lock_guard<std::mutex> guard(stats_lock_);
  return stats_;
}

void RequestReceiver::count(guint64 RequestReceiverStats::*field, guint delta) {
  std::lock_guard<std::mutex> guard(stats_lock_);
  stats_.*field += delta;
}

bool RequestReceiver::submit(const guint8 *data, gsize size, const char *peer) {
  return handle_message(data, size, peer ? peer : "?");
}

bool RequestReceiver::handle_message(const guint8 *data, gsize size, const char *peer) {
  std::lock_guard<std::mutex> decide(filter_lock_);
  FrameRequest r;
  try {
    r = decode_frame_request(data, size);
  } catch (const RequestError &e) {
    count(&RequestReceiverStats::malformed);
    GST_WARNING_OBJECT(owner_, "dropping frame request from %s (%s): %s", peer, request_reject_name(e.reason()),
                       e.what());
    return false;
  }
  if (!filter_.accept(r.client_id, r.sequence)) {
    count(&RequestReceiverStats::replayed);
    GST_WARNING_OBJECT(owner_, "dropping replayed or late frame request %u of client %08x from %s", r.sequence,
                       r.client_id, peer);
    return false;
  }
  if (!callback_(r)) {
    count(&RequestReceiverStats::rejected);
    return false;
  }
  count(&RequestReceiverStats::accepted);
  return true;
}

void RequestReceiver::run() {
  if (protocol_ == RequestProtocol::Tcp)
    run_tcp();
  else
    run_udp();
}

void RequestReceiver::run_udp() {
  GPollFD fds[2];
  g_cancellable_make_pollfd(cancel_, &fds[1]);
  fds[0].fd = g_socket_get_fd(socket_);
  fds[0].events = G_IO_IN;
  // One byte more than a message: a longer datagram arrives truncated to this
  // and is rejected by its size.
  guint8 buf[kFrameRequestMaxSize + 1];
  while (!g_cancellable_is_cancelled(cancel_)) {
    fds[0].revents = fds[1].revents = 0;
    if (g_poll(fds, 2, -1) < 0) continue;  // EINTR
    if (fds[1].revents) break;
    for (;;) {
      GSocketAddress *from = nullptr;
      GError *err = nullptr;
      const gssize n = g_socket_receive_from(socket_, &from, reinterpret_cast<gchar *>(buf), sizeof buf, nullptr, &err);
      if (n < 0) {
        if (!g_error_matches(err, G_IO_ERROR, G_IO_ERROR_WOULD_BLOCK))
          GST_WARNING_OBJECT(owner_, "receiving a frame request: %s", err->message);
        g_clear_error(&err);
        break;
      }
      std::string peer = "?";
      if (from && G_IS_INET_SOCKET_ADDRESS(from)) {
        gchar *ip = g_inet_address_to_string(g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(from)));
        peer = std::string(ip) + ":" + std::to_string(g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(from)));
        g_free(ip);
      }
      if (from) g_object_unref(from);
      handle_message(buf, static_cast<gsize>(n), peer.c_str());
    }
  }
  g_cancellable_release_fd(cancel_);
}

void RequestReceiver::run_tcp() {
  std::vector<std::unique_ptr<TcpClient>> clients;
  auto close_client = [&](size_t i) {
    g_socket_close(clients[i]->socket, nullptr);
    g_object_unref(clients[i]->socket);
    clients.erase(clients.begin() + static_cast<long>(i));
    std::lock_guard<std::mutex> guard(stats_lock_);
    stats_.connected = static_cast<guint>(clients.size());
  };
  GPollFD cancel_fd;
  g_cancellable_make_pollfd(cancel_, &cancel_fd);
  guint8 buf[4096];
  while (!g_cancellable_is_cancelled(cancel_)) {
    std::vector<GPollFD> fds(clients.size() + 2);
    fds[0] = cancel_fd;
    fds[1].fd = g_socket_get_fd(socket_);
    fds[1].events = G_IO_IN;
    for (size_t i = 0; i < clients.size(); ++i) {
      fds[i + 2].fd = g_socket_get_fd(clients[i]->socket);
      fds[i + 2].events = G_IO_IN | G_IO_HUP | G_IO_ERR;
    }
    for (auto &f : fds) f.revents = 0;
    if (g_poll(fds.data(), static_cast<guint>(fds.size()), -1) < 0) continue;
    if (fds[0].revents) break;

    // Read from existing clients first (indices in fds refer to them).
    for (size_t i = clients.size(); i-- > 0;) {
      if (!fds[i + 2].revents) continue;
      TcpClient &c = *clients[i];
      bool closed = false;
      for (;;) {
        GError *err = nullptr;
        const gssize n = g_socket_receive(c.socket, reinterpret_cast<gchar *>(buf), sizeof buf, nullptr, &err);
        if (n < 0) {
          const bool again = g_error_matches(err, G_IO_ERROR, G_IO_ERROR_WOULD_BLOCK);
          if (!again) GST_INFO_OBJECT(owner_, "request connection %s: %s", c.peer.c_str(), err->message);
          g_clear_error(&err);
          closed = !again;
          break;
        }
        if (n == 0) {
          GST_INFO_OBJECT(owner_, "request connection %s closed", c.peer.c_str());
          closed = true;
          break;
        }
        c.pending.insert(c.pending.end(), buf, buf + n);
        size_t used = 0;
        while (!closed && c.pending.size() - used >= kFrameRequestPrefix) {
          const size_t message = frame_request_message_size(c.pending.data() + used, c.pending.size() - used);
          if (message == 0) {
            count(&RequestReceiverStats::malformed);
            GST_WARNING_OBJECT(owner_, "closing request connection %s: bad message prefix (framing lost)",
                               c.peer.c_str());
            closed = true;
            break;
          }
          if (c.pending.size() - used < message) break;
          handle_message(c.pending.data() + used, message, c.peer.c_str());
          used += message;
        }
        c.pending.erase(c.pending.begin(), c.pending.begin() + static_cast<long>(used));
        if (closed) break;
      }
      if (closed) close_client(i);
    }

    if (fds[1].revents) {
      for (;;) {
        GError *err = nullptr;
        GSocket *s = g_socket_accept(socket_, nullptr, &err);
        if (!s) {
          if (!g_error_matches(err, G_IO_ERROR, G_IO_ERROR_WOULD_BLOCK))
            GST_WARNING_OBJECT(owner_, "accepting a request connection: %s", err->message);
          g_clear_error(&err);
          break;
        }
        const std::string peer = peer_name(s);
        if (clients.size() >= static_cast<size_t>(kMaxTcpClients)) {
          GST_WARNING_OBJECT(owner_, "refusing request connection %s: %d clients connected", peer.c_str(),
                             kMaxTcpClients);
          g_socket_close(s, nullptr);
          g_object_unref(s);
          continue;
        }
        g_socket_set_blocking(s, FALSE);
        clients.push_back(std::make_unique<TcpClient>(TcpClient{s, peer, {}}));
        GST_INFO_OBJECT(owner_, "request connection from %s", peer.c_str());
        std::lock_guard<std::mutex> guard(stats_lock_);
        stats_.connections++;
        stats_.connected = static_cast<guint>(clients.size());
      }
    }
  }
  while (!clients.empty()) close_client(clients.size() - 1);
  g_cancellable_release_fd(cancel_);
}

}  // namespace balance
