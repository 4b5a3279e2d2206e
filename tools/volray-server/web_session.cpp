// SPDX-License-Identifier: LGPL-2.1-or-later
// One browser session of volray-server (web_session.h).
#include "tools/volray-server/web_session.h"

#include <gst/app/gstappsink.h>
#include <gst/video/video.h>

#include <mutex>
#include <vector>

#include "tools/volray-server/web_socket_tap.h"

GST_DEBUG_CATEGORY_EXTERN(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

namespace balance {

PageText parse_page_text(const std::string &text) {
  // Not a JSON parser: the one thing read is the object's "type", and
  // anything that is not {... "type": "WORD" ...} is malformed.
  static GRegex *object = g_regex_new("^\\s*\\{.*\\}\\s*$", G_REGEX_DOTALL, static_cast<GRegexMatchFlags>(0), nullptr);
  static GRegex *type = g_regex_new("[{,]\\s*\"type\"\\s*:\\s*\"([A-Za-z0-9_-]*)\"", static_cast<GRegexCompileFlags>(0),
                                    static_cast<GRegexMatchFlags>(0), nullptr);
  if (text.size() > 4096 || !g_utf8_validate(text.data(), static_cast<gssize>(text.size()), nullptr))
    return PageText::kMalformed;
  if (!g_regex_match(object, text.c_str(), static_cast<GRegexMatchFlags>(0), nullptr)) return PageText::kMalformed;
  GMatchInfo *m = nullptr;
  PageText out = PageText::kMalformed;
  if (g_regex_match(type, text.c_str(), static_cast<GRegexMatchFlags>(0), &m)) {
    gchar *word = g_match_info_fetch(m, 1);
    out = g_strcmp0(word, "key-frame") == 0 ? PageText::kKeyFrame : PageText::kUnknown;
    g_free(word);
  }
  g_match_info_free(m);
  return out;
}

struct WebSession::Impl {
  Setup setup;
  SoupWebsocketConnection *ws = nullptr;
  GSocket *socket = nullptr;
  std::function<void()> on_end;
  GstElement *pipeline = nullptr, *src = nullptr, *enc = nullptr, *tap = nullptr;
  gulong message_id = 0, closed_id = 0;
  GSource *bus_source = nullptr, *stats_source = nullptr;
  bool ended = false;
  std::weak_ptr<WebSession> self;
  // Requests that came before the first frame: volraysrc takes them once it
  // streams (a request before its start would set the camera but lose the
  // echo the page waits for).
  bool streaming = false;
  std::vector<GBytes *> early;
  static constexpr size_t kMaxEarly = 16;
  // The start (on a pool thread) and the stop: a session that ends while it
  // starts is not started again after its stop.
  struct Run {
    std::mutex lock;
    bool stopped = false;
  };
  std::shared_ptr<Run> run = std::make_shared<Run>();

  void end();
  void on_message(SoupWebsocketDataType type, GBytes *message);
  void send_stats();
};

namespace {

// A frame on its way from the streaming thread to the context.
struct Outgoing {
  std::weak_ptr<WebSession> session;
  SoupWebsocketConnection *ws;  // a reference
  GBytes *bytes;
};

gboolean send_frame(gpointer data) {
  auto *o = static_cast<Outgoing *>(data);
  // A frame that arrives after the session ended is dropped with it.
  if (std::shared_ptr<WebSession> session = o->session.lock()) session->deliver(o->bytes);
  return G_SOURCE_REMOVE;
}

void free_outgoing(gpointer data) {
  auto *o = static_cast<Outgoing *>(data);
  g_object_unref(o->ws);
  g_bytes_unref(o->bytes);
  delete o;
}

// The streaming thread: one encoded frame, one message.
struct SinkContext {
  std::weak_ptr<WebSession> session;
  SoupWebsocketConnection *ws;  // a reference
  GMainContext *context;
};

GstFlowReturn on_new_sample(GstAppSink *sink, gpointer data) {
  auto *c = static_cast<SinkContext *>(data);
  GstSample *sample = gst_app_sink_pull_sample(sink);
  if (!sample) return GST_FLOW_EOS;
  GstBuffer *buffer = gst_sample_get_buffer(sample);
  gpointer bytes = nullptr;
  gsize size = 0;
  gst_buffer_extract_dup(buffer, 0, gst_buffer_get_size(buffer), &bytes, &size);
  gst_sample_unref(sample);
  GSource *s = g_idle_source_new();
  g_source_set_priority(s, G_PRIORITY_DEFAULT);
  g_source_set_callback(
      s, send_frame,
      new Outgoing{c->session, SOUP_WEBSOCKET_CONNECTION(g_object_ref(c->ws)), g_bytes_new_take(bytes, size)},
      free_outgoing);
  g_source_attach(s, c->context);
  g_source_unref(s);
  return GST_FLOW_OK;
}

// balanceenc's per-frame figures into the registry, as for the RTSP media.
struct BusTap {
  std::shared_ptr<SessionRegistry> registry;
  const void *session;
};

GstBusSyncReply tap_frames(GstBus *, GstMessage *msg, gpointer data) {
  auto *t = static_cast<BusTap *>(data);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
    const GstStructure *st = gst_message_get_structure(msg);
    if (st && gst_structure_has_name(st, "balanceenc-frame")) t->registry->frame(t->session, st);
  }
  return GST_BUS_PASS;
}

}  // namespace

namespace {

// The bus on the context: an error ends the session.
gboolean on_bus_message(GstBus *, GstMessage *msg, gpointer d) {
  auto *impl = static_cast<WebSession::Impl *>(d);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError *err = nullptr;
    gst_message_parse_error(msg, &err, nullptr);
    GST_WARNING("ws %s: %s", impl->setup.peer.c_str(), err ? err->message : "error");
    g_clear_error(&err);
    impl->end();
  }
  return G_SOURCE_CONTINUE;
}

}  // namespace

void WebSession::Impl::on_message(SoupWebsocketDataType type, GBytes *message) {
  SessionRegistry &registry = *setup.registry;
  if (type == SOUP_WEBSOCKET_DATA_BINARY && !streaming) {
    if (early.size() == kMaxEarly) {
      g_bytes_unref(early.front());
      early.erase(early.begin());
      registry.count(&ServerCounters::web_dropped);
    }
    early.push_back(g_bytes_ref(message));
    return;
  }
  if (type == SOUP_WEBSOCKET_DATA_BINARY) {
    gboolean ok = FALSE;
    const std::string peer = "ws " + setup.peer;
    g_signal_emit_by_name(src, "submit-request", message, peer.c_str(), &ok);
    registry.count(ok ? &ServerCounters::requests_applied : &ServerCounters::requests_refused);
    if (!ok) registry.count(&ServerCounters::web_dropped);
    return;
  }
  gsize size = 0;
  const auto *data = static_cast<const char *>(g_bytes_get_data(message, &size));
  const PageText t = parse_page_text(std::string(data ? data : "", size));
  if (t != PageText::kKeyFrame) {
    GST_DEBUG("ws %s: text message dropped", setup.peer.c_str());
    registry.count(&ServerCounters::web_dropped);
    return;
  }
  // As an RTCP PLI would: upstream into balanceenc's src pad.
  GstPad *pad = gst_element_get_static_pad(enc, "src");
  gst_pad_send_event(pad, gst_video_event_new_upstream_force_key_unit(GST_CLOCK_TIME_NONE, TRUE, 0));
  gst_object_unref(pad);
}

void WebSession::Impl::send_stats() {
  if (soup_websocket_connection_get_state(ws) != SOUP_WEBSOCKET_STATE_OPEN) return;
  double bandwidth = 0;
  const void *key = self.lock().get();
  for (auto &e : setup.registry->snapshot()) {
    if (e.first == key) bandwidth = e.second.bandwidth;
    gst_object_unref(e.second.source);
    gst_object_unref(e.second.encoder);
  }
  if (bandwidth <= 0) return;
  gchar *text = g_strdup_printf("{\"type\":\"stats\",\"bandwidth_bps\":%.0f}", bandwidth * 8.0);
  soup_websocket_connection_send_text(ws, text);
  g_free(text);
}

void WebSession::deliver(GBytes *frame) {
  Impl &p = *impl_;
  if (soup_websocket_connection_get_state(p.ws) != SOUP_WEBSOCKET_STATE_OPEN) return;
  soup_websocket_connection_send_message(p.ws, SOUP_WEBSOCKET_DATA_BINARY, frame);
  if (p.streaming) return;
  p.streaming = true;
  std::vector<GBytes *> early;
  early.swap(p.early);
  for (GBytes *b : early) {
    p.on_message(SOUP_WEBSOCKET_DATA_BINARY, b);
    g_bytes_unref(b);
  }
}

// On the context, once: the page has gone or the pipeline failed.
void WebSession::Impl::end() {
  if (ended) return;
  ended = true;
  if (on_end) on_end();  // the owner drops the session after this returns
}

WebSession::WebSession(const Setup &setup, SoupWebsocketConnection *ws, GSocket *socket, std::function<void()> on_end)
    : impl_(new Impl) {
  impl_->setup = setup;
  impl_->ws = SOUP_WEBSOCKET_CONNECTION(g_object_ref(ws));
  impl_->socket = socket ? G_SOCKET(g_object_ref(socket)) : nullptr;
  impl_->on_end = std::move(on_end);
}

WebSession::~WebSession() {
  Impl &p = *impl_;
  for (GSource **s : {&p.bus_source, &p.stats_source})
    if (*s) {
      g_source_destroy(*s);
      g_source_unref(*s);
      *s = nullptr;
    }
  for (gulong id : {p.message_id, p.closed_id})
    if (id) g_signal_handler_disconnect(p.ws, id);
  if (p.pipeline) {
    // Waits for the streaming thread; its frames still queued for the
    // context find the session gone.
    {
      std::lock_guard<std::mutex> g(p.run->lock);
      p.run->stopped = true;
      gst_element_set_state(p.pipeline, GST_STATE_NULL);
    }
    p.setup.registry->forget(this);
    gst_object_unref(p.pipeline);
  }
  if (p.tap && p.socket) volray_web_socket_tap_remove(p.tap, p.socket);
  if (p.tap) gst_object_unref(p.tap);
  if (soup_websocket_connection_get_state(p.ws) == SOUP_WEBSOCKET_STATE_OPEN)
    soup_websocket_connection_close(p.ws, SOUP_WEBSOCKET_CLOSE_GOING_AWAY, nullptr);
  g_object_unref(p.ws);
  if (p.socket) g_object_unref(p.socket);
  for (GBytes *b : p.early) g_bytes_unref(b);
}

bool WebSession::start() {
  Impl &p = *impl_;
  p.self = weak_from_this();
  const Setup &s = p.setup;
  p.pipeline = gst_pipeline_new(nullptr);
  gst_object_ref_sink(p.pipeline);
  // Slices are for datagrams; one message carries the whole frame.
  p.enc = add_render_chain(GST_BIN(p.pipeline), *s.config, *s.mount, *s.source_options, *s.encoder_options, 0);
  GstElement *sink = gst_element_factory_make("appsink", "sink");
  if (!p.enc || !sink || !gst_bin_add(GST_BIN(p.pipeline), sink) || !gst_element_link(p.enc, sink)) {
    GST_ERROR("ws %s: cannot build the pipeline", s.peer.c_str());
    soup_websocket_connection_close(p.ws, SOUP_WEBSOCKET_CLOSE_SERVER_ERROR, "no pipeline");
    return false;
  }
  p.src = gst_bin_get_by_name(GST_BIN(p.pipeline), "src");
  gst_object_unref(p.src);  // the bin holds it while the session lives
  // A frame is due when it is coded (see media_factory.cpp's unsync_sink).
  g_object_set(sink, "sync", FALSE, "max-buffers", 0, "emit-signals", FALSE, nullptr);
  GstAppSinkCallbacks callbacks = {};
  callbacks.new_sample = on_new_sample;
  gst_app_sink_set_callbacks(GST_APP_SINK(sink), &callbacks,
                             new SinkContext{p.self, SOUP_WEBSOCKET_CONNECTION(g_object_ref(p.ws)), s.context},
                             [](gpointer d) {
                               auto *c = static_cast<SinkContext *>(d);
                               g_object_unref(c->ws);
                               delete c;
                             });
  // balanceenc reads TCP_INFO of this connection's socket.
  p.tap = GST_ELEMENT(gst_object_ref_sink(volray_web_socket_tap_new(nullptr)));
  g_object_set(p.enc, "tcp-sink", p.tap, nullptr);
  if (p.socket) volray_web_socket_tap_add(p.tap, p.socket);

  GstBus *bus = gst_element_get_bus(p.pipeline);
  gst_bus_set_sync_handler(bus, tap_frames, new BusTap{s.registry, this},
                           [](gpointer d) { delete static_cast<BusTap *>(d); });
  p.bus_source = gst_bus_create_watch(bus);
  g_source_set_callback(p.bus_source, G_SOURCE_FUNC(on_bus_message), &p, nullptr);
  g_source_attach(p.bus_source, s.context);
  gst_object_unref(bus);
  s.registry->add(this, s.mount->name, p.src, p.enc, s.peer);

  p.message_id = g_signal_connect(
      p.ws, "message", G_CALLBACK(+[](SoupWebsocketConnection *, gint type, GBytes *message, gpointer d) {
        static_cast<Impl *>(d)->on_message(static_cast<SoupWebsocketDataType>(type), message);
      }),
      &p);
  p.closed_id = g_signal_connect(
      p.ws, "closed", G_CALLBACK(+[](SoupWebsocketConnection *, gpointer d) { static_cast<Impl *>(d)->end(); }), &p);
  p.stats_source = g_timeout_source_new_seconds(1);
  g_source_set_callback(
      p.stats_source,
      [](gpointer d) -> gboolean {
        static_cast<Impl *>(d)->send_stats();
        return G_SOURCE_CONTINUE;
      },
      &p, nullptr);
  g_source_attach(p.stats_source, s.context);
  // Preparing (EGL, shaders, the volume) off the context: the other sessions
  // and the HTTP requests go on meanwhile.
  gst_element_call_async(
      p.pipeline,
      [](GstElement *pipeline, gpointer d) {
        auto &run = **static_cast<std::shared_ptr<Impl::Run> *>(d);
        std::lock_guard<std::mutex> g(run.lock);
        if (!run.stopped) gst_element_set_state(pipeline, GST_STATE_PLAYING);
      },
      new std::shared_ptr<Impl::Run>(p.run), [](gpointer d) { delete static_cast<std::shared_ptr<Impl::Run> *>(d); });
  GST_INFO("ws %s: new session of /%s", s.peer.c_str(), s.mount->name.c_str());
  return true;
}

}  // namespace balance
