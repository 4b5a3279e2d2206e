// SPDX-License-Identifier: LGPL-2.1-or-later
/**
 * SECTION:element-balanceshaper
 * @title: balanceshaper
 *
 * Delays buffers like a bottleneck link of `rate` bytes per second and a fixed
 * propagation `delay`, without dropping any: the evaluation's link model where
 * kernel traffic shaping is not available (tools/eval-bench, docs/results/evaluation.md).
 * Upstream is held while the link is busy, as by a full socket; placed between
 * the sending rtpbin and its udpsink it makes balanceenc's TWCC bandwidth
 * estimate follow the link (docs/design/balanceenc.md).  `bytes` and `buffers`
 * count what was sent; `rate` and `delay` may change while playing.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 volraysrc is-live=true num-buffers=150 ! video/x-raw,width=320,height=200,framerate=30/1 ! balanceenc
 * bandwidth=200000 ! balanceshaper rate=200000 delay=20000000 ! balancedec ! videoconvert ! autovideosink sync=false
 * ]| codes the stream for a 200 kB/s link (balanceenc's start value of the
 * estimate, as no feedback comes back here), sends it through such a link with
 * 20 ms of delay and shows it.
 */
// balanceshaper: link model for the evaluation when kernel traffic shaping is not
// available (tools/eval-bench).
//
// Model (one FIFO link, times on the monotonic steady clock, independent of the
// pipeline clock so that it shapes in any state):
//   start_i  = max(arrival_i, finish_{i-1})
//   finish_i = start_i + bytes_i / rate            (serialization on the link)
//   out_i    = finish_i + delay                    (propagation)
// The chain function blocks until finish_i (the sender's link is busy, so upstream
// feels back-pressure exactly as from a full socket), then queues the buffer; a
// wake-up later than finish_i by w holds upstream w too long, so the next
// arrival counts from w earlier (arrival_i = now - w_{i-1}): a queue in front
// stays back to back, and the link passes `rate` whatever the wake-ups.  Only
// an arrival within kBackToBack of that wake-up was held back (it waited
// behind the held buffer); a later one finds the link as it is (counted from
// w earlier it left up to w before its time: 2000 B at 20 kB/s in 96 ms); a
// source-pad task pushes it at out_i.  Serialized events keep their place in the
// queue.  rate = 0 means unlimited.  `rate` and `delay` may change in PLAYING; each
// buffer reads them once.
#include "gst/gstbalanceshaper.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

#include "gst/gstbalanceelements.h"

GST_DEBUG_CATEGORY_STATIC(gst_balance_shaper_debug);
#define GST_CAT_DEFAULT gst_balance_shaper_debug

namespace {

using Clock = std::chrono::steady_clock;
// An arrival this soon after the last wait ended was held back by it.
constexpr Clock::duration kBackToBack = std::chrono::milliseconds(2);

enum { PROP_0, PROP_RATE, PROP_DELAY, PROP_BYTES, PROP_BUFFERS };
constexpr guint64 DEFAULT_RATE = 0;   // bytes per second, 0 = unlimited
constexpr guint64 DEFAULT_DELAY = 0;  // nanoseconds

struct Item {
  GstMiniObject *obj;  // buffer or serialized event, owned
  Clock::time_point due;
};

}  // namespace

struct GstBalanceShaperPrivate {
  std::mutex lock;
  std::condition_variable cond;
  std::deque<Item> queue;
  bool flushing = true;
  bool eos_queued = false;
  GstFlowReturn last_flow = GST_FLOW_OK;
  Clock::time_point link_free{};
  Clock::duration woke_late{};  // the last wait's lateness past its finish
  Clock::time_point woke_at{};  // when the last wait ended
  guint64 bytes = 0, buffers = 0;
};

struct _GstBalanceShaper {
  GstElement parent;
  GstPad *sinkpad, *srcpad;
  guint64 rate;   // PROP_RATE, under the object lock
  guint64 delay;  // PROP_DELAY, under the object lock
  GstBalanceShaperPrivate *priv;
};

G_DEFINE_TYPE(GstBalanceShaper, gst_balance_shaper, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE(balanceshaper, "balanceshaper", GST_RANK_NONE, GST_TYPE_BALANCE_SHAPER);

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);

static void clear_queue(GstBalanceShaperPrivate *priv) {
  for (Item &it : priv->queue) gst_mini_object_unref(it.obj);
  priv->queue.clear();
  priv->eos_queued = false;
}

static void enqueue(GstBalanceShaper *self, GstMiniObject *obj, Clock::time_point due) {
  {
    std::lock_guard<std::mutex> guard(self->priv->lock);
    self->priv->queue.push_back({obj, due});
  }
  self->priv->cond.notify_all();
}

static GstFlowReturn gst_balance_shaper_chain(GstPad *, GstObject *parent, GstBuffer *buf) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(parent);
  GstBalanceShaperPrivate *priv = self->priv;
  guint64 rate, delay;
  GST_OBJECT_LOCK(self);
  rate = self->rate;
  delay = self->delay;
  GST_OBJECT_UNLOCK(self);

  const gsize size = gst_buffer_get_size(buf);
  std::unique_lock<std::mutex> guard(priv->lock);
  if (priv->flushing) {
    gst_buffer_unref(buf);
    return GST_FLOW_FLUSHING;
  }
  if (priv->last_flow != GST_FLOW_OK && priv->last_flow != GST_FLOW_NOT_LINKED) {
    gst_buffer_unref(buf);
    return priv->last_flow;
  }
  const Clock::time_point now = Clock::now();
  const bool held_back = now - priv->woke_at < kBackToBack;
  const Clock::time_point start = std::max(held_back ? now - priv->woke_late : now, priv->link_free);
  const auto busy =
      rate == 0
          ? Clock::duration::zero()
          : std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(size) / double(rate)));
  const Clock::time_point finish = start + busy;
  priv->link_free = finish;
  priv->cond.wait_until(guard, finish, [priv] { return priv->flushing; });
  priv->woke_at = Clock::now();
  priv->woke_late = std::max(Clock::duration::zero(), priv->woke_at - finish);
  if (priv->flushing) {
    gst_buffer_unref(buf);
    return GST_FLOW_FLUSHING;
  }
  priv->bytes += size;
  priv->buffers++;
  priv->queue.push_back({GST_MINI_OBJECT_CAST(buf), finish + std::chrono::nanoseconds(delay)});
  guard.unlock();
  priv->cond.notify_all();
  return GST_FLOW_OK;
}

static void gst_balance_shaper_loop(gpointer data) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(data);
  GstBalanceShaperPrivate *priv = self->priv;
  std::unique_lock<std::mutex> guard(priv->lock);
  priv->cond.wait(guard, [priv] { return priv->flushing || !priv->queue.empty(); });
  if (priv->flushing) {
    guard.unlock();
    gst_pad_pause_task(self->srcpad);
    return;
  }
  const Clock::time_point due = priv->queue.front().due;
  priv->cond.wait_until(guard, due, [priv] { return priv->flushing; });
  if (priv->flushing) {
    guard.unlock();
    gst_pad_pause_task(self->srcpad);
    return;
  }
  Item it = priv->queue.front();
  priv->queue.pop_front();
  guard.unlock();

  if (GST_IS_BUFFER(it.obj)) {
    const GstFlowReturn ret = gst_pad_push(self->srcpad, GST_BUFFER_CAST(it.obj));
    if (ret != GST_FLOW_OK) {
      {
        std::lock_guard<std::mutex> g(priv->lock);
        priv->last_flow = ret;
      }
      if (ret == GST_FLOW_EOS || ret < GST_FLOW_EOS) {
        GST_ELEMENT_FLOW_ERROR(self, ret);
        gst_pad_push_event(self->srcpad, gst_event_new_eos());
      }
      if (ret != GST_FLOW_NOT_LINKED) gst_pad_pause_task(self->srcpad);
    }
  } else {
    GstEvent *ev = GST_EVENT_CAST(it.obj);
    const bool eos = GST_EVENT_TYPE(ev) == GST_EVENT_EOS;
    gst_pad_push_event(self->srcpad, ev);
    if (eos) gst_pad_pause_task(self->srcpad);
  }
}

static void set_flushing(GstBalanceShaper *self, bool flushing) {
  {
    std::lock_guard<std::mutex> guard(self->priv->lock);
    self->priv->flushing = flushing;
    if (flushing) clear_queue(self->priv);
    self->priv->last_flow = GST_FLOW_OK;
    self->priv->link_free = Clock::time_point{};
    self->priv->woke_late = Clock::duration::zero();
    self->priv->woke_at = Clock::time_point{};
  }
  self->priv->cond.notify_all();
}

static gboolean gst_balance_shaper_sink_event(GstPad *pad, GstObject *parent, GstEvent *event) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(parent);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_FLUSH_START: {
      set_flushing(self, true);
      const gboolean ret = gst_pad_push_event(self->srcpad, event);
      gst_pad_pause_task(self->srcpad);
      return ret;
    }
    case GST_EVENT_FLUSH_STOP: {
      const gboolean ret = gst_pad_push_event(self->srcpad, event);
      set_flushing(self, false);
      gst_pad_start_task(self->srcpad, gst_balance_shaper_loop, self, nullptr);
      return ret;
    }
    default:
      break;
  }
  if (GST_EVENT_IS_SERIALIZED(event)) {
    {
      std::lock_guard<std::mutex> guard(self->priv->lock);
      if (self->priv->flushing) {
        gst_event_unref(event);
        return FALSE;
      }
    }
    // Behind the buffers already queued, and not before the link is free.
    enqueue(self, GST_MINI_OBJECT_CAST(event), Clock::time_point{});
    return TRUE;
  }
  return gst_pad_event_default(pad, parent, event);
}

static gboolean gst_balance_shaper_src_query(GstPad *pad, GstObject *parent, GstQuery *query) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(parent);
  if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
    if (!gst_pad_peer_query(self->sinkpad, query)) return FALSE;
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(query, &live, &min, &max);
    GST_OBJECT_LOCK(self);
    const GstClockTime d = self->delay;
    GST_OBJECT_UNLOCK(self);
    gst_query_set_latency(query, live, min + d, GST_CLOCK_TIME_IS_VALID(max) ? max + d : max);
    return TRUE;
  }
  return gst_pad_query_default(pad, parent, query);
}

static gboolean gst_balance_shaper_src_activate_mode(GstPad *pad, GstObject *parent, GstPadMode mode, gboolean active) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(parent);
  if (mode != GST_PAD_MODE_PUSH) return FALSE;
  if (active) {
    set_flushing(self, false);
    return gst_pad_start_task(pad, gst_balance_shaper_loop, self, nullptr);
  }
  set_flushing(self, true);
  return gst_pad_stop_task(pad);
}

static void gst_balance_shaper_set_property(GObject *object, guint id, const GValue *value, GParamSpec *pspec) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(object);
  GST_OBJECT_LOCK(self);
  switch (id) {
    case PROP_RATE:
      self->rate = g_value_get_uint64(value);
      break;
    case PROP_DELAY:
      self->delay = g_value_get_uint64(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_balance_shaper_get_property(GObject *object, guint id, GValue *value, GParamSpec *pspec) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(object);
  switch (id) {
    case PROP_RATE:
      GST_OBJECT_LOCK(self);
      g_value_set_uint64(value, self->rate);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_DELAY:
      GST_OBJECT_LOCK(self);
      g_value_set_uint64(value, self->delay);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_BYTES: {
      std::lock_guard<std::mutex> guard(self->priv->lock);
      g_value_set_uint64(value, self->priv->bytes);
      break;
    }
    case PROP_BUFFERS: {
      std::lock_guard<std::mutex> guard(self->priv->lock);
      g_value_set_uint64(value, self->priv->buffers);
      break;
    }
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
}

static void gst_balance_shaper_finalize(GObject *object) {
  GstBalanceShaper *self = GST_BALANCE_SHAPER(object);
  clear_queue(self->priv);
  delete self->priv;
  G_OBJECT_CLASS(gst_balance_shaper_parent_class)->finalize(object);
}

static void gst_balance_shaper_class_init(GstBalanceShaperClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  gobject_class->set_property = gst_balance_shaper_set_property;
  gobject_class->get_property = gst_balance_shaper_get_property;
  gobject_class->finalize = gst_balance_shaper_finalize;
  const auto live = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
  const auto ro = static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  g_object_class_install_property(gobject_class, PROP_RATE,
                                  g_param_spec_uint64("rate", "Rate", "Link rate in bytes per second (0 = unlimited)",
                                                      0, G_MAXUINT64, DEFAULT_RATE, live));
  g_object_class_install_property(gobject_class, PROP_DELAY,
                                  g_param_spec_uint64("delay", "Delay", "Fixed propagation delay in nanoseconds", 0,
                                                      G_MAXUINT64 / 2, DEFAULT_DELAY, live));
  g_object_class_install_property(
      gobject_class, PROP_BYTES,
      g_param_spec_uint64("bytes", "Bytes", "Bytes sent over the link so far", 0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      gobject_class, PROP_BUFFERS,
      g_param_spec_uint64("buffers", "Buffers", "Buffers sent over the link so far", 0, G_MAXUINT64, 0, ro));
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(element_class, "Bandwidth shaper", "Filter/Network",
                                        "Delays buffers like a bottleneck link of a given rate (never drops)",
                                        "gst-balance");
  GST_DEBUG_CATEGORY_INIT(gst_balance_shaper_debug, "balanceshaper", 0, "link shaper");
}

static void gst_balance_shaper_init(GstBalanceShaper *self) {
  self->priv = new GstBalanceShaperPrivate();
  self->rate = DEFAULT_RATE;
  self->delay = DEFAULT_DELAY;
  self->sinkpad = gst_pad_new_from_static_template(&sink_template, "sink");
  gst_pad_set_chain_function(self->sinkpad, gst_balance_shaper_chain);
  gst_pad_set_event_function(self->sinkpad, gst_balance_shaper_sink_event);
  GST_PAD_SET_PROXY_CAPS(self->sinkpad);
  GST_PAD_SET_PROXY_ALLOCATION(self->sinkpad);
  gst_element_add_pad(GST_ELEMENT(self), self->sinkpad);
  self->srcpad = gst_pad_new_from_static_template(&src_template, "src");
  gst_pad_set_activatemode_function(self->srcpad, gst_balance_shaper_src_activate_mode);
  gst_pad_set_query_function(self->srcpad, gst_balance_shaper_src_query);
  GST_PAD_SET_PROXY_CAPS(self->srcpad);
  gst_element_add_pad(GST_ELEMENT(self), self->srcpad);
}
