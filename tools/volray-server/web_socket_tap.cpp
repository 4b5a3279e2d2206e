// SPDX-License-Identifier: LGPL-2.1-or-later
// A stand-in for a tcpserversink's client signals (web_socket_tap.h).
#include "tools/volray-server/web_socket_tap.h"

struct _VolrayWebSocketTap {
  GstElement parent;
};

G_DEFINE_TYPE(VolrayWebSocketTap, volray_web_socket_tap, GST_TYPE_ELEMENT)

namespace {

enum { SIGNAL_CLIENT_ADDED, SIGNAL_CLIENT_SOCKET_REMOVED, N_SIGNALS };
guint tap_signals[N_SIGNALS];

}  // namespace

static void volray_web_socket_tap_class_init(VolrayWebSocketTapClass *klass) {
  // multisocketsink's signatures: what gst/balance_tcp_feedback.cpp connects to.
  tap_signals[SIGNAL_CLIENT_ADDED] = g_signal_new("client-added", G_TYPE_FROM_CLASS(klass), G_SIGNAL_RUN_LAST, 0,
                                                  nullptr, nullptr, nullptr, G_TYPE_NONE, 1, G_TYPE_OBJECT);
  tap_signals[SIGNAL_CLIENT_SOCKET_REMOVED] =
      g_signal_new("client-socket-removed", G_TYPE_FROM_CLASS(klass), G_SIGNAL_RUN_LAST, 0, nullptr, nullptr, nullptr,
                   G_TYPE_NONE, 1, G_TYPE_SOCKET);
  gst_element_class_set_static_metadata(GST_ELEMENT_CLASS(klass), "WebSocket TCP tap", "Sink/Network",
                                        "Announces a web session's socket to balanceenc's TCP feedback", "gst-balance");
}

static void volray_web_socket_tap_init(VolrayWebSocketTap *) {}

GstElement *volray_web_socket_tap_new(const char *name) {
  return GST_ELEMENT(g_object_new(VOLRAY_TYPE_WEB_SOCKET_TAP, "name", name, nullptr));
}

void volray_web_socket_tap_add(GstElement *tap, GSocket *socket) {
  g_signal_emit(tap, tap_signals[SIGNAL_CLIENT_ADDED], 0, G_OBJECT(socket));
}

void volray_web_socket_tap_remove(GstElement *tap, GSocket *socket) {
  g_signal_emit(tap, tap_signals[SIGNAL_CLIENT_SOCKET_REMOVED], 0, socket);
}
