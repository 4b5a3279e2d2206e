// SPDX-License-Identifier: LGPL-2.1-or-later
// TCP_INFO of a tcpserversink's client sockets (see the header).
#include "gst/balance_tcp_feedback.h"

#include <gio/gio.h>

#include <algorithm>
#include <map>

#ifdef __linux__
#include <linux/tcp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#endif

GST_DEBUG_CATEGORY_STATIC(balance_tcp_debug);
#define GST_CAT_DEFAULT balance_tcp_debug

namespace balance {

// The connected clients, shared with the signal handlers.
struct TcpFeedback::Sockets {
  std::mutex lock;
  // What the last read of a socket saw: a rate sample is new only when
  // acknowledgements arrived since and the rate itself changed.  The kernel
  // keeps its latest sample until a backlogged one or a higher
  // application-limited one replaces it, so an unchanged rate after new
  // acknowledgements is the old sample (measured: one high sample repeated
  // over 40 acknowledgements).
  struct Seen {
    guint32 delivered = 0;
    guint64 rate = 0;
  };
  std::map<GSocket *, Seen> delivered;  // each socket holds a reference
  guint64 joined = 0;                   // clients added so far

  void add(GSocket *s) {
    std::lock_guard<std::mutex> g(lock);
    if (delivered.count(s) != 0) return;
    delivered[G_SOCKET(g_object_ref(s))] = Seen{};
    ++joined;
  }
  void remove(GSocket *s) {
    std::lock_guard<std::mutex> g(lock);
    auto it = delivered.find(s);
    if (it == delivered.end()) return;
    g_object_unref(it->first);
    delivered.erase(it);
  }
  ~Sockets() {
    for (auto &d : delivered) g_object_unref(d.first);
  }
};

namespace {

using SocketsRef = std::shared_ptr<TcpFeedback::Sockets>;

void free_ref(gpointer data, GClosure *) { delete static_cast<SocketsRef *>(data); }

void on_client_added(GstElement *, GObject *handle, gpointer data) {
  if (G_IS_SOCKET(handle)) (*static_cast<SocketsRef *>(data))->add(G_SOCKET(handle));
}

void on_client_removed(GstElement *, GSocket *socket, gint, gpointer data) {
  if (G_IS_SOCKET(socket)) (*static_cast<SocketsRef *>(data))->remove(socket);
}

void on_client_socket_removed(GstElement *, GSocket *socket, gpointer data) {
  if (G_IS_SOCKET(socket)) (*static_cast<SocketsRef *>(data))->remove(socket);
}

gulong connect(GstElement *sink, const char *signal, GCallback cb, const SocketsRef &sockets) {
  if (g_signal_lookup(signal, G_OBJECT_TYPE(sink)) == 0) return 0;
  return g_signal_connect_data(sink, signal, cb, new SocketsRef(sockets), free_ref, static_cast<GConnectFlags>(0));
}

}  // namespace

TcpFeedback::TcpFeedback(GstElement *owner) : owner_(owner), sockets_(std::make_shared<Sockets>()) {
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(balance_tcp_debug, "balancetcp", 0, "balanceenc TCP feedback");
    g_once_init_leave(&once, 1);
  }
}

TcpFeedback::~TcpFeedback() {
  std::lock_guard<std::mutex> g(lock_);
  disconnect();
}

// Under lock_.
void TcpFeedback::disconnect() {
  if (sink_ == nullptr) return;
  for (gulong id : {added_, removed_, socket_removed_})
    if (id != 0) g_signal_handler_disconnect(sink_, id);
  added_ = removed_ = socket_removed_ = 0;
  gst_object_unref(sink_);
  sink_ = nullptr;
  sockets_ = std::make_shared<Sockets>();  // the old list goes with its last handler
}

bool TcpFeedback::take_joined() {
  std::shared_ptr<Sockets> sockets;
  {
    std::lock_guard<std::mutex> g(lock_);
    sockets = sockets_;
  }
  std::lock_guard<std::mutex> g(sockets->lock);
  if (sockets.get() != joined_list_) joined_list_ = sockets.get(), joined_seen_ = 0;  // a new sink's list
  if (sockets->joined == joined_seen_) return false;
  joined_seen_ = sockets->joined;
  return true;
}

void TcpFeedback::set_sink(GstElement *sink) {
  std::lock_guard<std::mutex> g(lock_);
  if (sink == sink_) return;
  disconnect();
  if (sink == nullptr) return;
  sink_ = GST_ELEMENT(gst_object_ref(sink));
  added_ = connect(sink, "client-added", G_CALLBACK(on_client_added), sockets_);
  removed_ = connect(sink, "client-removed", G_CALLBACK(on_client_removed), sockets_);
  socket_removed_ = connect(sink, "client-socket-removed", G_CALLBACK(on_client_socket_removed), sockets_);
  if (added_ == 0)
    GST_WARNING_OBJECT(owner_,
                       "%s has no client-added signal (not a tcpserversink or multisocketsink): no TCP feedback",
                       GST_OBJECT_NAME(sink));
  else
    GST_INFO_OBJECT(owner_, "TCP feedback from the clients of %s", GST_OBJECT_NAME(sink));
}

GstElement *TcpFeedback::sink() const {
  std::lock_guard<std::mutex> g(lock_);
  return sink_ ? GST_ELEMENT(gst_object_ref(sink_)) : nullptr;
}

bool TcpFeedback::read(TransportReport *out) {
  SocketsRef sockets;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (sink_ == nullptr) return false;
    sockets = sockets_;
  }
#ifdef __linux__
  std::lock_guard<std::mutex> g(sockets->lock);
  bool any = false;
  TransportReport r;
  r.delivery_rate_Bps = 0.0;
  r.app_limited = true;
  for (auto &entry : sockets->delivered) {
    // Checked under the list's lock, which the removal takes: the sink closes
    // a socket only after it announced the removal.
    if (g_socket_is_closed(entry.first)) continue;
    struct tcp_info ti = {};
    socklen_t len = sizeof ti;
    if (getsockopt(g_socket_get_fd(entry.first), IPPROTO_TCP, TCP_INFO, &ti, &len) != 0) continue;
    any = true;
    const bool fresh = ti.tcpi_delivered != entry.second.delivered && ti.tcpi_delivery_rate != entry.second.rate;
    entry.second.delivered = ti.tcpi_delivered;
    entry.second.rate = ti.tcpi_delivery_rate;
    // The kernel counts delivered segments at the full MSS; a stream of
    // RTP packets and frame ends fills them less (measured 1402 of 1448
    // bytes, and partial last segments): scaled to the bytes a segment
    // carried on average.
    double rate = static_cast<double>(ti.tcpi_delivery_rate);
    if (ti.tcpi_data_segs_out > 0 && ti.tcpi_snd_mss > 0) {
      const double per_segment = static_cast<double>(ti.tcpi_bytes_sent) / ti.tcpi_data_segs_out;
      rate *= std::min(1.0, per_segment / ti.tcpi_snd_mss);
    }
    if (fresh && rate > 0.0) {
      const bool limited = ti.tcpi_delivery_rate_app_limited != 0;
      // The slowest backlogged client; an application-limited sample only
      // where no client has a backlogged one.
      if (!limited && (r.app_limited || rate < r.delivery_rate_Bps)) {
        r.delivery_rate_Bps = rate;
        r.app_limited = false;
      } else if (limited && r.app_limited && (r.delivery_rate_Bps == 0.0 || rate < r.delivery_rate_Bps)) {
        r.delivery_rate_Bps = rate;
      }
    }
    r.min_rtt_s = std::max(r.min_rtt_s, ti.tcpi_min_rtt / 1e6);
    const double backlog = static_cast<double>(ti.tcpi_notsent_bytes) +
                           static_cast<double>(ti.tcpi_unacked) * static_cast<double>(ti.tcpi_snd_mss);
    r.backlog_bytes = std::max(r.backlog_bytes, backlog);
    GST_LOG_OBJECT(owner_,
                   "fd %d: rate %u B/s%s%s, rtt %u us (min %u), notsent %u, unacked %u x %u, delivered %u, "
                   "%" G_GUINT64_FORMAT " B in %u segments",
                   g_socket_get_fd(entry.first), static_cast<guint>(ti.tcpi_delivery_rate),
                   ti.tcpi_delivery_rate_app_limited ? " (app-limited)" : "", fresh ? "" : " (seen)", ti.tcpi_rtt,
                   ti.tcpi_min_rtt, ti.tcpi_notsent_bytes, ti.tcpi_unacked, ti.tcpi_snd_mss, ti.tcpi_delivered,
                   static_cast<guint64>(ti.tcpi_bytes_sent), ti.tcpi_data_segs_out);
  }
  if (any) *out = r;
  return any;
#else
  (void)out;
  return false;
#endif
}

}  // namespace balance
