// SPDX-License-Identifier: LGPL-2.1-or-later
// How volraynav's requests reach the server: a transport sends one encoded
// frame request (control/frame_request.h) along a route.  Implementations:
// gst/volraynav_socket.h (UDP datagrams, a TCP connection) and
// gst/volraynav_rtsp.h (RTSP SET_PARAMETER in an rtspsrc's session).  Only the
// sender thread (gst/volraynav_sender.h) calls them.
#pragma once

#include <gst/gst.h>

#include <memory>
#include <string>

namespace balance {

enum class NavProtocol { Udp = 0, Tcp = 1, Rtsp = 2 };  // the values of volraynav's protocol property

// Where a request goes; read from the element's properties under its lock.
struct RequestRoute {
  NavProtocol protocol = NavProtocol::Udp;
  std::string host;
  guint port = 0;
  // protocol=rtsp: the source element to send through (the rtsp-source
  // property), or null to find it upstream.
  std::shared_ptr<GstElement> rtsp_source;
};

class RequestTransport {
 public:
  virtual ~RequestTransport() = default;
  // Sends one whole message; false with the reason in `error`.  `connected_now`
  // tells a connection was made for it (the connects statistic).
  virtual bool send(const RequestRoute &route, const guint8 *data, gsize size, std::string &error,
                    bool &connected_now) = 0;
};

}  // namespace balance
