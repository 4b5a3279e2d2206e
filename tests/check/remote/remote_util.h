// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers of the remote-session tests: loopback sockets, request messages,
// waiting on element statistics with a bound (never on wall-clock speed).
#pragma once

#include <gio/gio.h>
#include <gst/check/gstcheck.h>

#include <string>

#include "control/frame_request.h"

// A port that was free a moment ago on 127.0.0.1.
static inline guint free_port(GSocketType type) {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, type, G_SOCKET_PROTOCOL_DEFAULT, nullptr);
  fail_unless(s != nullptr);
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *sa = g_inet_socket_address_new(lo, 0);
  fail_unless(g_socket_bind(s, sa, FALSE, nullptr));
  GSocketAddress *local = g_socket_get_local_address(s, nullptr);
  const guint port = g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(local));
  g_object_unref(local);
  g_object_unref(sa);
  g_object_unref(lo);
  g_socket_close(s, nullptr);
  g_object_unref(s);
  return port;
}

static inline GSocketAddress *loopback(guint port) {
  GInetAddress *lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
  GSocketAddress *sa = g_inet_socket_address_new(lo, static_cast<guint16>(port));
  g_object_unref(lo);
  return sa;
}

static inline void send_udp(guint port, const void *data, gsize size) {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, nullptr);
  GSocketAddress *sa = loopback(port);
  fail_unless_equals_int(static_cast<int>(size), static_cast<int>(g_socket_send_to(
                                                     s, sa, static_cast<const gchar *>(data), size, nullptr, nullptr)));
  g_object_unref(sa);
  g_socket_close(s, nullptr);
  g_object_unref(s);
}

static inline GSocket *tcp_connect(guint port) {
  GSocket *s = g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_STREAM, G_SOCKET_PROTOCOL_TCP, nullptr);
  GSocketAddress *sa = loopback(port);
  GError *err = nullptr;
  fail_unless(g_socket_connect(s, sa, nullptr, &err), "connect: %s", err ? err->message : "");
  g_object_unref(sa);
  return s;
}

static inline void tcp_send(GSocket *s, const void *data, gsize size) {
  fail_unless_equals_int(static_cast<int>(size),
                         static_cast<int>(g_socket_send(s, static_cast<const gchar *>(data), size, nullptr, nullptr)));
}

static inline void tcp_close(GSocket *s) {
  g_socket_close(s, nullptr);
  g_object_unref(s);
}

static inline balance::FrameRequest camera_request(guint32 client, guint32 seq, double azimuth) {
  balance::FrameRequest r;
  r.client_id = client;
  r.sequence = seq;
  r.flags = balance::kRequestCamera;
  r.azimuth = azimuth;
  r.elevation = -10.0;
  r.distance = 2.5;
  return r;
}

// A guint64/guint field of a stats structure property.
static inline guint64 stat(GstElement *e, const char *property, const char *field) {
  GstStructure *st = nullptr;
  g_object_get(e, property, &st, nullptr);
  fail_unless(st != nullptr);
  guint64 v = 0;
  guint u = 0;
  if (!gst_structure_get_uint64(st, field, &v)) {
    fail_unless(gst_structure_get_uint(st, field, &u), "no field %s", field);
    v = u;
  }
  gst_structure_free(st);
  return v;
}

// Waits (at most 20 s, polling) until stat(...) >= want; returns the value.
static inline guint64 wait_stat(GstElement *e, const char *property, const char *field, guint64 want) {
  guint64 v = 0;
  for (int i = 0; i < 4000; ++i) {
    v = stat(e, property, field);
    if (v >= want) return v;
    g_usleep(5000);
  }
  return v;
}
