// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers for the tests that run a sender and a receiver rtpbin on loopback
// RTP with TWCC (test_twcc_loopback, test_rate_change): sockets bound by the
// test on 127.0.0.1 port 0, so that parallel runs cannot collide, and the
// elements that use them.
#pragma once

#include <gio/gio.h>
#include <gst/check/gstcheck.h>

#include <cstring>

namespace steer_test {

constexpr const char *kTwccUri = "http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01";

inline GSocket *bound_socket(guint *port) {
  GError *err = nullptr;
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, &err);
  fail_unless(s != nullptr, "%s", err ? err->message : "");
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *addr = g_inet_socket_address_new(lo, 0);
  fail_unless(g_socket_bind(s, addr, TRUE, &err), "%s", err ? err->message : "");
  g_object_unref(addr);
  g_object_unref(lo);
  GSocketAddress *local = g_socket_get_local_address(s, &err);
  fail_unless(local != nullptr);
  *port = g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(local));
  g_object_unref(local);
  return s;
}

// A udpsrc (or udpsink) named `name` in `bin` uses `socket`.
inline void set_socket(GstElement *bin, const char *name, GSocket *socket) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(bin), name);
  fail_unless(e != nullptr, "%s", name);
  g_object_set(e, "socket", socket, "close-socket", FALSE, nullptr);
  gst_object_unref(e);
}

// A udpsink named `name` in `bin` sends to 127.0.0.1:port.
inline void set_port(GstElement *bin, const char *name, guint port) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(bin), name);
  fail_unless(e != nullptr, "%s", name);
  g_object_set(e, "host", "127.0.0.1", "port", static_cast<gint>(port), nullptr);
  gst_object_unref(e);
}

// The frame number of a balance frame (codec/frame_header.h: magic "BLNC",
// the number little endian at byte 12); false for anything else.
inline bool balance_frame_number(GstBuffer *buf, guint64 *number) {
  guint8 h[16];
  if (gst_buffer_extract(buf, 0, h, sizeof h) != sizeof h || std::memcmp(h, "BLNC", 4) != 0) return false;
  *number = static_cast<guint64>(h[12]) | static_cast<guint64>(h[13]) << 8 | static_cast<guint64>(h[14]) << 16 |
            static_cast<guint64>(h[15]) << 24;
  return true;
}

}  // namespace steer_test
