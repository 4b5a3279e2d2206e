// SPDX-License-Identifier: LGPL-2.1-or-later
// volraynav's socket transport: one request per UDP datagram, or requests back
// to back on one TCP connection, to volraysrc's request-port.  TCP connects
// lazily, again after an error or when the route changes.
#pragma once

#include <gio/gio.h>

#include "gst/volraynav_transport.h"

namespace balance {

class SocketTransport : public RequestTransport {
 public:
  SocketTransport() = default;
  ~SocketTransport() override { close(); }
  SocketTransport(const SocketTransport &) = delete;
  SocketTransport &operator=(const SocketTransport &) = delete;

  bool send(const RequestRoute &route, const guint8 *data, gsize size, std::string &error,
            bool &connected_now) override;

 private:
  void close();
  bool open(const std::string &host, guint port, bool tcp, std::string &error);

  GSocket *socket_ = nullptr;
  GSocketAddress *address_ = nullptr;
  std::string host_;
  guint port_ = 0;
  bool tcp_ = false;
};

}  // namespace balance
