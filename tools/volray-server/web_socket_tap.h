// SPDX-License-Identifier: LGPL-2.1-or-later
// The TCP socket of a web session, as balanceenc's TCP feedback reads it.
//
// balanceenc measures a TCP link from TCP_INFO of the client sockets of the
// element in its `tcp-sink` property (gst/balance_tcp_feedback.h): any element
// with multisocketsink's "client-added" (GObject *handle) and
// "client-socket-removed" (GSocket *) signals.  A web session sends its frames
// from an appsink through libsoup, not through a tcpserversink, so this
// element stands in for one: it is never linked into a pipeline, it only
// announces the WebSocket connection's GSocket.  balanceenc then runs its
// TCP estimate exactly as for RTP over TCP.
#pragma once

#include <gio/gio.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define VOLRAY_TYPE_WEB_SOCKET_TAP (volray_web_socket_tap_get_type())
G_DECLARE_FINAL_TYPE(VolrayWebSocketTap, volray_web_socket_tap, VOLRAY, WEB_SOCKET_TAP, GstElement)

G_END_DECLS

// A new tap (floating reference, as gst_element_factory_make gives).
GstElement *volray_web_socket_tap_new(const char *name);
// Announces `socket` ("client-added") / takes it back ("client-socket-removed").
void volray_web_socket_tap_add(GstElement *tap, GSocket *socket);
void volray_web_socket_tap_remove(GstElement *tap, GSocket *socket);
