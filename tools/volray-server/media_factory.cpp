// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's media factory (media_factory.h).
#include "tools/volray-server/media_factory.h"

#include <gst/base/gstbasesink.h>
#include <gst/rtp/gstrtphdrext.h>

#include "tools/common/rtp_session.h"

GST_DEBUG_CATEGORY_EXTERN(volray_server_debug);
#define GST_CAT_DEFAULT volray_server_debug

using balance::ElementOptions;
using balance::ServerError;
using balance::SessionRegistry;

namespace {

struct FactoryPrivate {
  balance::ServerConfig config;
  balance::ServerMount mount;
  ElementOptions source_options, encoder_options;
  std::shared_ptr<SessionRegistry> registry;
};

using RegistryRef = std::shared_ptr<SessionRegistry>;

}  // namespace

struct _VolrayMediaFactory {
  GstRTSPMediaFactory parent;
  FactoryPrivate *priv;
};

G_DEFINE_TYPE(VolrayMediaFactory, volray_media_factory, GST_TYPE_RTSP_MEDIA_FACTORY)

namespace {

// A property from its text, as gst-launch-1.0 sets it.
void set(GstElement *element, const std::string &name, const std::string &value) {
  gst_util_set_object_arg(G_OBJECT(element), name.c_str(), value.c_str());
}

GstElement *make(const char *factory, const char *name) {
  GstElement *e = gst_element_factory_make(factory, name);
  if (!e) GST_ERROR("no element %s", factory);
  return e;
}

}  // namespace

namespace balance {

ElementOptions parse_element_options(const std::string &factory_name, const std::string &text,
                                     const std::string &option) {
  ElementOptions out;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return out;
  gint argc = 0;
  gchar **argv = nullptr;
  GError *err = nullptr;
  if (!g_shell_parse_argv(text.c_str(), &argc, &argv, &err)) {
    const std::string msg = option + ": " + err->message;
    g_error_free(err);
    throw ServerError(msg);
  }
  GstElementFactory *factory = gst_element_factory_find(factory_name.c_str());
  GstPluginFeature *loaded = factory ? gst_plugin_feature_load(GST_PLUGIN_FEATURE(factory)) : nullptr;
  if (factory) gst_object_unref(factory);
  if (!loaded) {
    g_strfreev(argv);
    throw ServerError("the element " + factory_name + " is not found (GST_PLUGIN_PATH?)");
  }
  auto *klass =
      static_cast<GObjectClass *>(g_type_class_ref(gst_element_factory_get_element_type(GST_ELEMENT_FACTORY(loaded))));
  gst_object_unref(loaded);
  std::string error;
  for (gint i = 0; i < argc && error.empty(); ++i) {
    const std::string word = argv[i];
    const size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0) {
      error = option + ": \"" + word + "\" is not NAME=VALUE";
      break;
    }
    const std::string name = word.substr(0, eq), value = word.substr(eq + 1);
    GParamSpec *pspec = g_object_class_find_property(klass, name.c_str());
    if (!pspec || !(pspec->flags & G_PARAM_WRITABLE)) {
      error = option + ": " + factory_name + " has no property \"" + name + "\" to set";
      break;
    }
    GValue v = G_VALUE_INIT;
    g_value_init(&v, G_PARAM_SPEC_VALUE_TYPE(pspec));
    if (!gst_value_deserialize_with_pspec(&v, value.c_str(), pspec))
      error = option + ": " + factory_name + "'s " + name + " cannot be \"" + value + "\"";
    g_value_unset(&v);
    out.emplace_back(name, value);
  }
  g_type_class_unref(klass);
  g_strfreev(argv);
  if (!error.empty()) throw ServerError(error);
  return out;
}

GstElement *add_render_chain(GstBin *bin, const ServerConfig &c, const ServerMount &mount,
                             const ElementOptions &source_options, const ElementOptions &encoder_options,
                             int slice_size) {
  GstElement *src = make("volraysrc", "src");
  GstElement *filter = make("capsfilter", nullptr);
  GstElement *enc = make("balanceenc", "enc");
  if (!src || !filter || !enc) {
    for (GstElement *e : {src, filter, enc})
      if (e) gst_object_unref(gst_object_ref_sink(e));
    return nullptr;
  }
  set(src, "is-live", "true");
  set(src, "request-port", "0");
  for (const auto &o : source_options) set(src, o.first, o.second);
  // The mount's volume over any the options name.
  if (!mount.location.empty())
    set(src, "location", mount.location);
  else
    set(src, "dataset", mount.dataset);
  GstCaps *caps =
      gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, "RGBA", "width", G_TYPE_INT, c.width, "height",
                          G_TYPE_INT, c.height, "framerate", GST_TYPE_FRACTION, c.fps, 1, nullptr);
  g_object_set(filter, "caps", caps, nullptr);
  gst_caps_unref(caps);
  set(enc, "quality", std::to_string(c.quality));
  set(enc, "latency", std::to_string(c.latency_ms));
  gchar bandwidth[G_ASCII_DTOSTR_BUF_SIZE];
  set(enc, "bandwidth", g_ascii_dtostr(bandwidth, sizeof bandwidth, c.bandwidth));
  set(enc, "key-int-max", std::to_string(c.key_int_max));
  set(enc, "slice-size", std::to_string(slice_size));
  for (const auto &o : encoder_options) set(enc, o.first, o.second);
  gst_bin_add_many(bin, src, filter, enc, nullptr);
  if (!gst_element_link_many(src, filter, enc, nullptr)) {
    GST_ERROR("cannot link volraysrc ! video/x-raw,format=RGBA,width=%d,height=%d,framerate=%d/1 ! balanceenc", c.width,
              c.height, c.fps);
    return nullptr;
  }
  return enc;
}

}  // namespace balance

namespace {

GstElement *volray_media_factory_create_element(GstRTSPMediaFactory *factory, const GstRTSPUrl *) {
  const FactoryPrivate &p = *VOLRAY_MEDIA_FACTORY(factory)->priv;
  GstElement *pay = make("rtpbalancepay", "pay0");
  if (!pay) return nullptr;
  set(pay, "pt", "96");
  set(pay, "mtu", "1400");
  GstElement *bin = gst_bin_new(nullptr);
  GstElement *enc = balance::add_render_chain(GST_BIN(bin), p.config, p.mount, p.source_options, p.encoder_options,
                                              p.config.slice_size);
  gst_bin_add(GST_BIN(bin), pay);
  if (!enc || !gst_element_link(enc, pay)) {
    GST_ERROR("cannot build volraysrc ! capsfilter ! balanceenc ! rtpbalancepay");
    gst_object_unref(gst_object_ref_sink(bin));
    return nullptr;
  }
  return bin;
}

void on_unprepared(GstRTSPMedia *media, gpointer data) { (*static_cast<RegistryRef *>(data))->forget(media); }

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

// balanceenc's per-frame messages, read as they are posted (the media's own
// bus watch sees them afterwards as before).
struct Tap {
  RegistryRef registry;
  GstRTSPMedia *media;
};

GstBusSyncReply tap_frames(GstBus *, GstMessage *msg, gpointer data) {
  auto *t = static_cast<Tap *>(data);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ELEMENT) {
    const GstStructure *st = gst_message_get_structure(msg);
    if (st && gst_structure_has_name(st, "balanceenc-frame")) t->registry->frame(t->media, st);
  }
  return GST_BUS_PASS;
}

void volray_media_factory_configure(GstRTSPMediaFactory *factory, GstRTSPMedia *media) {
  GST_RTSP_MEDIA_FACTORY_CLASS(volray_media_factory_parent_class)->configure(factory, media);
  const FactoryPrivate &p = *VOLRAY_MEDIA_FACTORY(factory)->priv;
  GstElement *bin = gst_rtsp_media_get_element(media);
  GstElement *src = gst_bin_get_by_name(GST_BIN(bin), "src");
  GstElement *enc = gst_bin_get_by_name(GST_BIN(bin), "enc");
  if (p.config.twcc) {
    // The transport-wide sequence number: its extmap goes into the SDP, so
    // the client's rtpbin sends TWCC feedback for balanceenc's estimate.
    GstElement *pay = gst_bin_get_by_name(GST_BIN(bin), "pay0");
    if (GstRTPHeaderExtension *ext = gst_rtp_header_extension_create_from_uri(balance::kTwccUri)) {
      gst_rtp_header_extension_set_id(ext, 1);
      g_signal_emit_by_name(pay, "add-extension", ext);
      gst_object_unref(ext);
    }
    gst_object_unref(pay);
  }
  if (GstObject *pipeline = gst_object_get_parent(GST_OBJECT(bin))) {
    GstBus *bus = gst_element_get_bus(GST_ELEMENT(pipeline));
    gst_bus_set_sync_handler(bus, tap_frames, new Tap{p.registry, media},
                             [](gpointer d) { delete static_cast<Tap *>(d); });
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
  p.registry->add(media, p.mount.name, src, enc);
  gst_object_unref(src);
  gst_object_unref(enc);
  g_signal_connect_data(
      media, "unprepared", G_CALLBACK(on_unprepared), new RegistryRef(p.registry),
      [](gpointer d, GClosure *) { delete static_cast<RegistryRef *>(d); }, static_cast<GConnectFlags>(0));
  // A media that is never prepared (a failed DESCRIBE) goes with its object.
  g_object_weak_ref(
      G_OBJECT(media),
      [](gpointer d, GObject *gone) {
        auto *ref = static_cast<RegistryRef *>(d);
        (*ref)->forget(gone);
        delete ref;
      },
      new RegistryRef(p.registry));
  GST_INFO("new media for /%s", p.mount.name.c_str());
}

}  // namespace

static void volray_media_factory_finalize(GObject *object) {
  delete VOLRAY_MEDIA_FACTORY(object)->priv;
  G_OBJECT_CLASS(volray_media_factory_parent_class)->finalize(object);
}

static void volray_media_factory_class_init(VolrayMediaFactoryClass *klass) {
  G_OBJECT_CLASS(klass)->finalize = volray_media_factory_finalize;
  GstRTSPMediaFactoryClass *factory_class = GST_RTSP_MEDIA_FACTORY_CLASS(klass);
  factory_class->create_element = volray_media_factory_create_element;
  factory_class->configure = volray_media_factory_configure;
}

static void volray_media_factory_init(VolrayMediaFactory *self) { self->priv = new FactoryPrivate; }

VolrayMediaFactory *volray_media_factory_new(const balance::ServerConfig &config, const balance::ServerMount &mount,
                                             std::shared_ptr<SessionRegistry> registry) {
  // Checked before the object exists: nothing to undo when they are bad.
  ElementOptions source = balance::parse_element_options("volraysrc", config.source_options, "--source-options");
  ElementOptions encoder = balance::parse_element_options("balanceenc", config.encoder_options, "--encoder-options");
  auto *self = static_cast<VolrayMediaFactory *>(g_object_new(VOLRAY_TYPE_MEDIA_FACTORY, nullptr));
  FactoryPrivate &p = *self->priv;
  p.config = config;
  p.mount = mount;
  p.source_options = std::move(source);
  p.encoder_options = std::move(encoder);
  p.registry = std::move(registry);
  gst_rtsp_media_factory_set_shared(GST_RTSP_MEDIA_FACTORY(self), FALSE);  // a media, camera and controller per client
  return self;
}
