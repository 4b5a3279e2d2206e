// volray-server's core (see volray_server.h).
#include "tools/volray-server/volray_server.h"

#include <gst/base/gstbasesink.h>
#include <gst/rtp/gstrtphdrext.h>
#include <gst/rtsp-server/rtsp-server.h>

#include <algorithm>
#include <cctype>
#include <mutex>
#include <set>
#include <sstream>

GST_DEBUG_CATEGORY_STATIC(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

namespace balance {

namespace {

const char *kTwccUri = "http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01";
const char *kRole = "viewer";
const char *kRequestParameter = "volray-request";
constexpr int kMaxRequestsPerBody = 8;

std::string trim(const std::string &s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

bool valid_name(const std::string &n) {
  if (n.empty() || n.size() > 64) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parse_users(const std::string &text, const std::string &file) {
  std::vector<std::pair<std::string, std::string>> users;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const size_t colon = line.find(':');
    const std::string where = file + ":" + std::to_string(n) + ": ";
    if (colon == std::string::npos) throw ServerError(where + "expected \"user:password\"");
    const std::string user = trim(line.substr(0, colon));
    const std::string pass = line.substr(colon + 1);
    if (user.empty() || user.find_first_of(" \t") != std::string::npos)
      throw ServerError(where + "empty user name or one with blanks");
    if (pass.empty()) throw ServerError(where + "empty password for user \"" + user + "\"");
    for (const auto &u : users)
      if (u.first == user) throw ServerError(where + "user \"" + user + "\" appears twice");
    users.emplace_back(user, pass);
  }
  if (users.empty()) throw ServerError(file + ": no users (lines \"user:password\")");
  return users;
}

ServerMount parse_mount(const std::string &arg) {
  ServerMount m;
  const size_t eq = arg.find('=');
  if (eq == std::string::npos) {
    m.name = arg;
    m.dataset = arg;
  } else {
    m.name = arg.substr(0, eq);
    const std::string what = arg.substr(eq + 1);
    if (what.rfind("dataset:", 0) == 0)
      m.dataset = what.substr(8);
    else
      m.location = what;
    if (what.empty()) throw ServerError("\"" + arg + "\": nothing after '='");
  }
  if (!valid_name(m.name))
    throw ServerError("\"" + arg + "\": the mount name must be letters, digits, '-', '_' or '.'");
  if (m.location.empty() && m.dataset.empty()) throw ServerError("\"" + arg + "\": no volume");
  return m;
}

// ---- the GObject side -------------------------------------------------------

struct MediaEntry {
  std::string mount;
  GstRTSPMedia *media;  // not a reference: removed at "unprepared" / finalize
  GstElement *src;      // references
  GstElement *enc;
  uint64_t frames = 0;
  double render_time = 0, bandwidth = 0;
  std::string bandwidth_source;
};

struct VolrayServer::Impl {
  ServerConfig config;
  GstRTSPServer *server = nullptr;
  GstRTSPAuth *auth = nullptr;
  GMainContext *context = nullptr;
  guint server_source = 0;
  GSource *cleanup_source = nullptr;
  std::weak_ptr<Impl> self;
  ~Impl() {
    g_clear_object(&auth);
    g_clear_object(&server);
  }
  mutable std::mutex lock;  // medias, counters
  std::vector<MediaEntry> medias;
  Counters counters;

  void count(uint64_t Counters::*field) {
    std::lock_guard<std::mutex> guard(lock);
    counters.*field += 1;
  }
  // The volraysrc of `media` (a new reference) or nullptr.
  GstElement *source_of(GstRTSPMedia *media) {
    std::lock_guard<std::mutex> guard(lock);
    for (const auto &e : medias)
      if (e.media == media) return GST_ELEMENT(gst_object_ref(e.src));
    return nullptr;
  }
  // A balanceenc-frame message of `media`'s pipeline (any thread).
  void frame(GstRTSPMedia *media, const GstStructure *s) {
    gboolean repeat = FALSE;
    gdouble render = 0, bw = 0;
    gst_structure_get_boolean(s, "repeat", &repeat);
    gst_structure_get_double(s, "render-time", &render);
    gst_structure_get_double(s, "bandwidth", &bw);
    const gchar *source = gst_structure_get_string(s, "bandwidth-source");
    std::lock_guard<std::mutex> guard(lock);
    for (auto &e : medias) {
      if (e.media != media) continue;
      e.frames++;
      if (!repeat) e.render_time += render;
      e.bandwidth = bw;
      if (source) e.bandwidth_source = source;
      return;
    }
  }
  void forget(GstRTSPMedia *media) {
    std::lock_guard<std::mutex> guard(lock);
    for (auto it = medias.begin(); it != medias.end(); ++it) {
      if (it->media != media) continue;
      gst_object_unref(it->src);
      gst_object_unref(it->enc);
      medias.erase(it);
      counters.medias_gone++;
      return;
    }
  }
};

}  // namespace balance

using balance::VolrayServer;

// A client connection that remembers the sessions it set up and takes frame
// requests in SET_PARAMETER for them only.
struct VolrayRtspClient {
  GstRTSPClient parent;
  VolrayServer::Impl *impl;
  std::mutex *lock;
  std::set<std::string> *sessions;  // ids of the sessions this connection made
};
struct VolrayRtspClientClass {
  GstRTSPClientClass parent_class;
};
G_DEFINE_TYPE(VolrayRtspClient, volray_rtsp_client, GST_TYPE_RTSP_CLIENT)
#define VOLRAY_RTSP_CLIENT(o) (reinterpret_cast<VolrayRtspClient *>(o))

struct VolrayRtspServer {
  GstRTSPServer parent;
  VolrayServer::Impl *impl;
};
struct VolrayRtspServerClass {
  GstRTSPServerClass parent_class;
};
G_DEFINE_TYPE(VolrayRtspServer, volray_rtsp_server, GST_TYPE_RTSP_SERVER)

static void volray_rtsp_client_new_session(GstRTSPClient *client, GstRTSPSession *session) {
  VolrayRtspClient *self = VOLRAY_RTSP_CLIENT(client);
  std::lock_guard<std::mutex> guard(*self->lock);
  self->sessions->insert(gst_rtsp_session_get_sessionid(session));
}

static bool client_owns(VolrayRtspClient *self, GstRTSPSession *session) {
  std::lock_guard<std::mutex> guard(*self->lock);
  return self->sessions->count(gst_rtsp_session_get_sessionid(session)) != 0;
}

// gst-rtsp-server finds a session by its id from any connection and then
// watches it from that connection too: closing that connection would tear the
// session down, a TEARDOWN or PAUSE on it would stop it.  Every request that
// names a session this connection did not set up is refused (454) and the
// session is unwatched again, so the owner's session goes on untouched.
static GstRTSPFilterResult unwatch_foreign(GstRTSPClient *client, GstRTSPSession *session, gpointer) {
  return client_owns(VOLRAY_RTSP_CLIENT(client), session) ? GST_RTSP_FILTER_KEEP : GST_RTSP_FILTER_REMOVE;
}

static GstRTSPStatusCode volray_rtsp_client_check_session(GstRTSPClient *client, GstRTSPContext *ctx) {
  VolrayRtspClient *self = VOLRAY_RTSP_CLIENT(client);
  if (ctx->session == nullptr || client_owns(self, ctx->session)) return GST_RTSP_STS_OK;
  GST_WARNING("request for session %s from a connection that did not set it up: 454",
              gst_rtsp_session_get_sessionid(ctx->session));
  self->impl->count(&VolrayServer::Counters::foreign_session);
  gst_rtsp_client_session_filter(client, unwatch_foreign, nullptr);
  return GST_RTSP_STS_SESSION_NOT_FOUND;
}

static GstRTSPFilterResult collect_media(GstRTSPSession *, GstRTSPSessionMedia *sm, gpointer) {
  (void)sm;
  return GST_RTSP_FILTER_REF;
}

// The volraysrc of the (only) media of `session` (a new reference) or nullptr.
static GstElement *session_source(VolrayServer::Impl *impl, GstRTSPSession *session) {
  GList *list = gst_rtsp_session_filter(session, collect_media, nullptr);
  GstElement *src = nullptr;
  for (GList *l = list; l && !src; l = l->next)
    src = impl->source_of(gst_rtsp_session_media_get_media(GST_RTSP_SESSION_MEDIA(l->data)));
  g_list_free_full(list, g_object_unref);
  return src;
}

static GstRTSPResult respond(GstRTSPContext *ctx, GstRTSPStatusCode code) {
  gst_rtsp_message_init_response(ctx->response, code, gst_rtsp_status_as_text(code), ctx->request);
  return GST_RTSP_OK;
}

static GstRTSPResult volray_rtsp_client_params_set(GstRTSPClient *client, GstRTSPContext *ctx) {
  VolrayRtspClient *self = VOLRAY_RTSP_CLIENT(client);
  VolrayServer::Impl *impl = self->impl;
  guint8 *data = nullptr;
  guint size = 0;
  gst_rtsp_message_get_body(ctx->request, &data, &size);
  // (A session of another connection was refused before: check_session.)
  if (ctx->session == nullptr || !client_owns(self, ctx->session)) return respond(ctx, GST_RTSP_STS_SESSION_NOT_FOUND);
  GstElement *src = session_source(impl, ctx->session);
  if (src == nullptr) return respond(ctx, GST_RTSP_STS_METHOD_NOT_VALID_IN_THIS_STATE);
  const std::string peer = std::string("rtsp session ") + gst_rtsp_session_get_sessionid(ctx->session);
  auto submit = [&](const guint8 *bytes, gsize n) {
    GBytes *b = g_bytes_new(bytes, n);
    gboolean ok = FALSE;
    g_signal_emit_by_name(src, "submit-request", b, peer.c_str(), &ok);
    g_bytes_unref(b);
    impl->count(ok ? &VolrayServer::Counters::requests_applied : &VolrayServer::Counters::requests_refused);
    return ok == TRUE;
  };
  GstRTSPStatusCode code = GST_RTSP_STS_OK;
  if (size > VolrayServer::kMaxBody) {
    // Counted where every request is counted: volraysrc sees an oversized message.
    impl->count(&VolrayServer::Counters::oversized);
    submit(data, VolrayServer::kMaxBody);
    code = GST_RTSP_STS_REQUEST_ENTITY_TOO_LARGE;
  } else {
    std::string body(reinterpret_cast<const char *>(data), size);
    body = body.substr(0, body.find('\0'));
    std::istringstream in(body);
    std::string line, unknown;
    int requests = 0;
    bool all_ok = true;
    while (std::getline(in, line)) {
      line = balance::trim(line);
      if (line.empty()) continue;
      const size_t colon = line.find(':');
      const std::string name = balance::trim(line.substr(0, colon));
      if (colon == std::string::npos || g_ascii_strcasecmp(name.c_str(), balance::kRequestParameter) != 0) {
        unknown += name + "\r\n";
        continue;
      }
      if (++requests > balance::kMaxRequestsPerBody) {
        all_ok = false;
        break;
      }
      const std::string value = balance::trim(line.substr(colon + 1));
      const bool base64 = !value.empty() && value.size() <= 4 * VolrayServer::kMaxBody / 3 &&
                          std::all_of(value.begin(), value.end(), [](char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=';
                          });
      if (!base64) {
        // Not even base64: the raw text goes to volraysrc, which counts it malformed.
        all_ok = submit(reinterpret_cast<const guint8 *>(value.data()), value.size()) && all_ok;
        continue;
      }
      gsize n = 0;
      guchar *bytes = g_base64_decode(value.c_str(), &n);
      all_ok = submit(bytes, n) && all_ok;
      g_free(bytes);
    }
    if (!unknown.empty()) {
      code = GST_RTSP_STS_PARAMETER_NOT_UNDERSTOOD;
      respond(ctx, code);
      gst_rtsp_message_add_header(ctx->response, GST_RTSP_HDR_CONTENT_TYPE, "text/parameters");
      gst_rtsp_message_set_body(ctx->response, reinterpret_cast<const guint8 *>(unknown.data()),
                                static_cast<guint>(unknown.size()));
      gst_object_unref(src);
      return GST_RTSP_OK;
    }
    if (!all_ok) code = GST_RTSP_STS_BAD_REQUEST;
  }
  gst_object_unref(src);
  return respond(ctx, code);
}

static void volray_rtsp_client_finalize(GObject *object) {
  VolrayRtspClient *self = VOLRAY_RTSP_CLIENT(object);
  delete self->sessions;
  delete self->lock;
  G_OBJECT_CLASS(volray_rtsp_client_parent_class)->finalize(object);
}

static void volray_rtsp_client_class_init(VolrayRtspClientClass *klass) {
  G_OBJECT_CLASS(klass)->finalize = volray_rtsp_client_finalize;
  GstRTSPClientClass *client_class = GST_RTSP_CLIENT_CLASS(klass);
  client_class->params_set = volray_rtsp_client_params_set;
  client_class->new_session = volray_rtsp_client_new_session;
  client_class->pre_options_request = volray_rtsp_client_check_session;
  client_class->pre_describe_request = volray_rtsp_client_check_session;
  client_class->pre_setup_request = volray_rtsp_client_check_session;
  client_class->pre_play_request = volray_rtsp_client_check_session;
  client_class->pre_pause_request = volray_rtsp_client_check_session;
  client_class->pre_teardown_request = volray_rtsp_client_check_session;
  client_class->pre_set_parameter_request = volray_rtsp_client_check_session;
  client_class->pre_get_parameter_request = volray_rtsp_client_check_session;
  client_class->pre_announce_request = volray_rtsp_client_check_session;
  client_class->pre_record_request = volray_rtsp_client_check_session;
}

static void volray_rtsp_client_init(VolrayRtspClient *self) {
  self->impl = nullptr;
  self->lock = new std::mutex;
  self->sessions = new std::set<std::string>;
}

// GstRTSPServer's own create_client, making our client type.
static GstRTSPClient *volray_rtsp_server_create_client(GstRTSPServer *server) {
  auto *self = reinterpret_cast<VolrayRtspServer *>(server);
  auto *client = static_cast<VolrayRtspClient *>(g_object_new(volray_rtsp_client_get_type(), nullptr));
  client->impl = self->impl;
  GstRTSPClient *c = GST_RTSP_CLIENT(client);
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(server);
  gst_rtsp_client_set_session_pool(c, pool);
  g_object_unref(pool);
  GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(server);
  gst_rtsp_client_set_mount_points(c, mounts);
  g_object_unref(mounts);
  if (GstRTSPAuth *auth = gst_rtsp_server_get_auth(server)) {
    gst_rtsp_client_set_auth(c, auth);
    g_object_unref(auth);
  }
  GstRTSPThreadPool *threads = gst_rtsp_server_get_thread_pool(server);
  gst_rtsp_client_set_thread_pool(c, threads);
  g_object_unref(threads);
  gst_rtsp_client_set_content_length_limit(c, 4 * VolrayServer::kMaxBody);
  return c;
}

static void volray_rtsp_server_class_init(VolrayRtspServerClass *klass) {
  GST_RTSP_SERVER_CLASS(klass)->create_client = volray_rtsp_server_create_client;
}

static void volray_rtsp_server_init(VolrayRtspServer *self) { self->impl = nullptr; }

namespace balance {

namespace {

using ImplRef = std::shared_ptr<VolrayServer::Impl>;

struct ConfigureData {
  VolrayServer::Impl *impl;  // the factory goes before the Impl
  ServerMount mount;
};

void on_unprepared(GstRTSPMedia *media, gpointer data) { (*static_cast<ImplRef *>(data))->forget(media); }

// gst-rtsp-server leaves its RTP sinks (multiudpsink, appsink for TCP) at
// basesink's sync=true, so every packet would wait for the clock until its
// running time plus the pipeline latency.  volraysrc stamps a buffer with the
// running time it leaves at, and volraysrc and balanceenc report 100 + 33 ms of
// latency (and more upstream): measured with tools/rtsp-bench/rtsp-trace, a
// frame waited 152 ms in the sink, and the one streaming thread with it, so the
// next request's frame began up to as late again.  A frame here is due when it
// is coded (balanceenc plans its arrival), as tools/rtp-server's udpsinks
// (sync=false): no sink of a media syncs.  Kept off: PLAY's rate control
// (gst_rtsp_stream_set_rate_control, "Rate-Control: yes" by default) sets the
// TCP appsink's sync again after the sink was added.
void on_sync_notify(GObject *sink, GParamSpec *, gpointer) {
  if (!gst_base_sink_get_sync(GST_BASE_SINK(sink))) return;
  gst_base_sink_set_sync(GST_BASE_SINK(sink), FALSE);
  GST_DEBUG_OBJECT(sink, "sync off again");
}

void unsync_sink(GstElement *element) {
  if (!GST_IS_BASE_SINK(element)) return;
  gst_base_sink_set_sync(GST_BASE_SINK(element), FALSE);
  g_signal_connect(element, "notify::sync", G_CALLBACK(on_sync_notify), nullptr);
  GST_DEBUG_OBJECT(element, "sync off");
}

void on_deep_element_added(GstBin *, GstBin *, GstElement *element, gpointer) { unsync_sink(element); }

void on_media_configure(GstRTSPMediaFactory *, GstRTSPMedia *media, gpointer data) {
  auto *cd = static_cast<ConfigureData *>(data);
  GstElement *bin = gst_rtsp_media_get_element(media);
  GstElement *src = gst_bin_get_by_name(GST_BIN(bin), "src");
  GstElement *enc = gst_bin_get_by_name(GST_BIN(bin), "enc");
  GstElement *pay = gst_bin_get_by_name(GST_BIN(bin), "pay0");
  if (!cd->mount.location.empty())
    g_object_set(src, "location", cd->mount.location.c_str(), nullptr);
  else
    gst_util_set_object_arg(G_OBJECT(src), "dataset", cd->mount.dataset.c_str());  // an enum, by its nick
  if (cd->impl->config.twcc) {
    // The transport-wide sequence number: its extmap goes into the SDP, so
    // the client's rtpbin sends TWCC feedback for balanceenc's estimate.
    if (GstRTPHeaderExtension *ext = gst_rtp_header_extension_create_from_uri(kTwccUri)) {
      gst_rtp_header_extension_set_id(ext, 1);
      g_signal_emit_by_name(pay, "add-extension", ext);
      gst_object_unref(ext);
    }
  }
  gst_object_unref(pay);
  // balanceenc's per-frame messages, read as they are posted (the media's own
  // bus watch sees them afterwards as before).
  if (GstObject *pipeline = gst_object_get_parent(GST_OBJECT(bin))) {
    GstBus *bus = gst_element_get_bus(GST_ELEMENT(pipeline));
    struct Tap {
      VolrayServer::Impl *impl;
      GstRTSPMedia *media;
    };
    gst_bus_set_sync_handler(
        bus,
        [](GstBus *, GstMessage *msg, gpointer d) -> GstBusSyncReply {
          auto *t = static_cast<Tap *>(d);
          if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
            const GstStructure *st = gst_message_get_structure(msg);
            if (st && gst_structure_has_name(st, "balanceenc-frame")) t->impl->frame(t->media, st);
          }
          return GST_BUS_PASS;
        },
        new Tap{cd->impl, media}, [](gpointer d) { delete static_cast<Tap *>(d); });
    gst_object_unref(bus);
    // The sinks come with the streams' transports (SETUP), after this.
    g_signal_connect(pipeline, "deep-element-added", G_CALLBACK(on_deep_element_added), nullptr);
    GstIterator *it = gst_bin_iterate_sinks(GST_BIN(pipeline));
    gst_iterator_foreach(
        it, [](const GValue *v, gpointer) { unsync_sink(GST_ELEMENT(g_value_get_object(v))); }, nullptr);
    gst_iterator_free(it);
    gst_object_unref(pipeline);
  }
  gst_object_unref(bin);
  {
    std::lock_guard<std::mutex> guard(cd->impl->lock);
    MediaEntry e;
    e.mount = cd->mount.name;
    e.media = media;
    e.src = src;
    e.enc = enc;
    cd->impl->medias.push_back(e);
    cd->impl->counters.medias_made++;
  }
  ImplRef self = cd->impl->self.lock();
  g_signal_connect_data(
      media, "unprepared", G_CALLBACK(on_unprepared), new ImplRef(self),
      [](gpointer d, GClosure *) { delete static_cast<ImplRef *>(d); }, static_cast<GConnectFlags>(0));
  // A media that is never prepared (a failed DESCRIBE) goes with its object.
  g_object_weak_ref(
      G_OBJECT(media),
      [](gpointer d, GObject *gone) {
        auto *ref = static_cast<ImplRef *>(d);
        (*ref)->forget(reinterpret_cast<GstRTSPMedia *>(gone));
        delete ref;
      },
      new ImplRef(self));
  GST_INFO("new media for /%s", cd->mount.name.c_str());
}

std::string launch_line(const ServerConfig &c) {
  std::ostringstream l;
  l << "( volraysrc name=src is-live=true request-port=0 " << c.source_options
    << " ! video/x-raw,format=RGBA,width=" << c.width << ",height=" << c.height << ",framerate=" << c.fps << "/1"
    << " ! balanceenc name=enc quality=" << c.quality << " latency=" << c.latency_ms << " bandwidth=" << c.bandwidth
    << " key-int-max=" << c.key_int_max << " slice-size=" << c.slice_size << " " << c.encoder_options
    << " ! rtpbalancepay name=pay0 pt=96 mtu=1400 )";
  return l.str();
}

std::string read_file(const std::string &path) {
  gchar *text = nullptr;
  gsize len = 0;
  GError *err = nullptr;
  if (!g_file_get_contents(path.c_str(), &text, &len, &err)) {
    std::string msg = "cannot read " + path + ": " + err->message;
    g_error_free(err);
    throw ServerError(msg);
  }
  std::string s(text, len);
  g_free(text);
  return s;
}

}  // namespace

const ServerConfig &VolrayServer::config() const { return impl_->config; }

VolrayServer::VolrayServer(const ServerConfig &config) : impl_(std::make_shared<Impl>()) {
  impl_->self = impl_;
  impl_->config = config;
  const ServerConfig &config_ = impl_->config;
  static gsize once = 0;
  if (g_once_init_enter(&once)) {
    GST_DEBUG_CATEGORY_INIT(volray_server_debug, "volrayserver", 0, "volray-server");
    g_once_init_leave(&once, 1);
  }
  if (config_.mounts.empty()) throw ServerError("nothing to serve (no volumes)");
  for (size_t i = 0; i < config_.mounts.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (config_.mounts[i].name == config_.mounts[j].name)
        throw ServerError("mount /" + config_.mounts[i].name + " given twice");
  if (config_.width < 8 || config_.height < 8 || config_.fps < 1 || config_.latency_ms < 1 ||
      config_.max_sessions < 1 || config_.port < 0 || config_.port > 65535)
    throw ServerError("bad frame size, rate, latency, session limit or port");
  if (config_.cert_file.empty() != config_.key_file.empty())
    throw ServerError("TLS needs both a certificate (--cert) and its key (--key)");
  for (const char *e : {"volraysrc", "balanceenc", "rtpbalancepay"})
    if (GstElementFactory *f = gst_element_factory_find(e))
      gst_object_unref(f);
    else
      throw ServerError(std::string("the element ") + e + " is not found (GST_PLUGIN_PATH?)");

  auto *srv = static_cast<VolrayRtspServer *>(g_object_new(volray_rtsp_server_get_type(), nullptr));
  srv->impl = impl_.get();
  impl_->server = GST_RTSP_SERVER(srv);
  gst_rtsp_server_set_address(impl_->server, config_.address.c_str());
  gst_rtsp_server_set_service(impl_->server, std::to_string(config_.port).c_str());
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
  gst_rtsp_session_pool_set_max_sessions(pool, static_cast<guint>(config_.max_sessions));
  g_object_unref(pool);
  // A thread per client connection (the default is one for all): preparing a
  // media (EGL context, shaders, the volume) must not hold up the others.
  GstRTSPThreadPool *threads = gst_rtsp_server_get_thread_pool(impl_->server);
  gst_rtsp_thread_pool_set_max_threads(threads, config_.max_sessions + 2);
  g_object_unref(threads);

  const bool login = !config_.users_file.empty();
  tls_ = !config_.cert_file.empty();
  if (login || tls_) {
    impl_->auth = gst_rtsp_auth_new();
    if (login) {
      const auto users = parse_users(read_file(config_.users_file), config_.users_file);
      GstRTSPToken *token = gst_rtsp_token_new(GST_RTSP_TOKEN_MEDIA_FACTORY_ROLE, G_TYPE_STRING, kRole, nullptr);
      for (const auto &u : users) {
        gchar *basic = gst_rtsp_auth_make_basic(u.first.c_str(), u.second.c_str());
        gst_rtsp_auth_add_basic(impl_->auth, basic, token);
        g_free(basic);
        gst_rtsp_auth_add_digest(impl_->auth, u.first.c_str(), u.second.c_str(), token);
      }
      gst_rtsp_token_unref(token);
      gst_rtsp_auth_set_supported_methods(impl_->auth,
                                          static_cast<GstRTSPAuthMethod>(GST_RTSP_AUTH_BASIC | GST_RTSP_AUTH_DIGEST));
      gst_rtsp_auth_set_realm(impl_->auth, "volray-server");
    } else {
      // TLS without a login: everyone who connects is a viewer.
      GstRTSPToken *token = gst_rtsp_token_new(GST_RTSP_TOKEN_MEDIA_FACTORY_ROLE, G_TYPE_STRING, kRole, nullptr);
      gst_rtsp_auth_set_default_token(impl_->auth, token);
      gst_rtsp_token_unref(token);
    }
    if (tls_) {
      GError *err = nullptr;
      GTlsCertificate *cert =
          g_tls_certificate_new_from_files(config_.cert_file.c_str(), config_.key_file.c_str(), &err);
      if (!cert) {
        std::string msg = "TLS certificate " + config_.cert_file + " / key " + config_.key_file + ": " + err->message;
        g_error_free(err);
        g_clear_object(&impl_->auth);
        g_clear_object(&impl_->server);
        throw ServerError(msg);
      }
      gst_rtsp_auth_set_tls_certificate(impl_->auth, cert);
      g_object_unref(cert);
    }
    gst_rtsp_server_set_auth(impl_->server, impl_->auth);
  }

  GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(impl_->server);
  const std::string launch = launch_line(config_);
  for (const ServerMount &m : config_.mounts) {
    GstRTSPMediaFactory *f = gst_rtsp_media_factory_new();
    gst_rtsp_media_factory_set_launch(f, launch.c_str());
    gst_rtsp_media_factory_set_shared(f, FALSE);  // a media, camera and controller per client
    if (impl_->auth)
      gst_rtsp_media_factory_add_role(f, kRole, GST_RTSP_PERM_MEDIA_FACTORY_ACCESS, G_TYPE_BOOLEAN, TRUE,
                                      GST_RTSP_PERM_MEDIA_FACTORY_CONSTRUCT, G_TYPE_BOOLEAN, TRUE, nullptr);
    if (tls_)
      gst_rtsp_media_factory_set_protocols(
          f, static_cast<GstRTSPLowerTrans>(GST_RTSP_LOWER_TRANS_TCP | GST_RTSP_LOWER_TRANS_UDP));
    g_signal_connect_data(
        f, "media-configure", G_CALLBACK(on_media_configure), new ConfigureData{impl_.get(), m},
        [](gpointer d, GClosure *) { delete static_cast<ConfigureData *>(d); }, static_cast<GConnectFlags>(0));
    gst_rtsp_mount_points_add_factory(mounts, ("/" + m.name).c_str(), f);  // takes f
  }
  g_object_unref(mounts);
}

VolrayServer::~VolrayServer() {
  if (impl_->cleanup_source) {
    g_source_destroy(impl_->cleanup_source);
    g_source_unref(impl_->cleanup_source);
  }
  if (impl_->server_source) {
    GSource *s = g_main_context_find_source_by_id(impl_->context, impl_->server_source);
    if (s) g_source_destroy(s);
  }
  if (impl_->server) {
    // Close every connection: their sessions and media go.
    gst_rtsp_server_client_filter(
        impl_->server,
        [](GstRTSPServer *, GstRTSPClient *c, gpointer) {
          gst_rtsp_client_close(c);
          return GST_RTSP_FILTER_REMOVE;
        },
        nullptr);
    GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
    gst_rtsp_session_pool_filter(
        pool, [](GstRTSPSessionPool *, GstRTSPSession *, gpointer) { return GST_RTSP_FILTER_REMOVE; }, nullptr);
    g_object_unref(pool);
    GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(impl_->server);
    for (const ServerMount &m : impl_->config.mounts)
      gst_rtsp_mount_points_remove_factory(mounts, ("/" + m.name).c_str());
    g_object_unref(mounts);
  }
  g_clear_object(&impl_->auth);
  g_clear_object(&impl_->server);
  if (impl_->context) g_main_context_unref(impl_->context);
  std::lock_guard<std::mutex> guard(impl_->lock);
  for (auto &e : impl_->medias) {
    gst_object_unref(e.src);
    gst_object_unref(e.enc);
  }
  impl_->medias.clear();
}

void VolrayServer::attach(GMainContext *context) {
  GError *err = nullptr;
  impl_->context = context ? g_main_context_ref(context) : g_main_context_ref(g_main_context_default());
  GSource *source = gst_rtsp_server_create_source(impl_->server, nullptr, &err);
  if (!source) {
    std::string msg = "cannot listen on " + impl_->config.address + ":" + std::to_string(impl_->config.port) + ": " +
                      (err ? err->message : "unknown error");
    g_clear_error(&err);
    throw ServerError(msg);
  }
  impl_->server_source = g_source_attach(source, impl_->context);
  g_source_unref(source);
  // Sessions of clients that vanished (UDP, no TEARDOWN) time out here.
  impl_->cleanup_source = g_timeout_source_new_seconds(2);
  g_source_set_callback(
      impl_->cleanup_source,
      [](gpointer pool) -> gboolean {
        gst_rtsp_session_pool_cleanup(GST_RTSP_SESSION_POOL(pool));
        return G_SOURCE_CONTINUE;
      },
      gst_rtsp_server_get_session_pool(impl_->server), g_object_unref);
  g_source_attach(impl_->cleanup_source, impl_->context);
}

int VolrayServer::port() const { return gst_rtsp_server_get_bound_port(impl_->server); }

std::vector<SessionInfo> VolrayServer::sessions() const {
  // Which RTSP session shows which media (none before SETUP).
  std::map<GstRTSPMedia *, std::string> ids;
  GstRTSPSessionPool *pool = gst_rtsp_server_get_session_pool(impl_->server);
  GList *list = gst_rtsp_session_pool_filter(
      pool, [](GstRTSPSessionPool *, GstRTSPSession *, gpointer) { return GST_RTSP_FILTER_REF; }, nullptr);
  for (GList *l = list; l; l = l->next) {
    GstRTSPSession *session = GST_RTSP_SESSION(l->data);
    GList *medias = gst_rtsp_session_filter(session, collect_media, nullptr);
    for (GList *m = medias; m; m = m->next)
      ids[gst_rtsp_session_media_get_media(GST_RTSP_SESSION_MEDIA(m->data))] = gst_rtsp_session_get_sessionid(session);
    g_list_free_full(medias, g_object_unref);
  }
  g_list_free_full(list, g_object_unref);
  g_object_unref(pool);
  std::vector<SessionInfo> out;
  std::lock_guard<std::mutex> guard(impl_->lock);
  for (const auto &e : impl_->medias) {
    SessionInfo s;
    s.mount = e.mount;
    auto it = ids.find(e.media);
    if (it != ids.end()) s.session_id = it->second;
    s.source = GST_ELEMENT(gst_object_ref(e.src));
    s.encoder = GST_ELEMENT(gst_object_ref(e.enc));
    s.frames = e.frames;
    s.render_time = e.render_time;
    s.bandwidth = e.bandwidth;
    s.bandwidth_source = e.bandwidth_source;
    out.push_back(s);
  }
  return out;
}

void VolrayServer::release(std::vector<SessionInfo> &sessions) {
  for (auto &s : sessions) {
    if (s.source) gst_object_unref(s.source);
    if (s.encoder) gst_object_unref(s.encoder);
  }
  sessions.clear();
}

VolrayServer::Counters VolrayServer::counters() const {
  std::lock_guard<std::mutex> guard(impl_->lock);
  return impl_->counters;
}

}  // namespace balance
