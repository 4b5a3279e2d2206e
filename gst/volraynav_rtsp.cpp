// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraynav_rtsp.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>

GST_DEBUG_CATEGORY_EXTERN(gst_volray_nav_debug);
#define GST_CAT_DEFAULT gst_volray_nav_debug

namespace balance {

bool can_set_rtsp_parameter(GstElement *element) {
  const guint id = g_signal_lookup("set-parameter", G_OBJECT_TYPE(element));
  if (id == 0) return false;
  GSignalQuery q;
  g_signal_query(id, &q);
  return (q.signal_flags & G_SIGNAL_ACTION) && q.return_type == G_TYPE_BOOLEAN && q.n_params == 4 &&
         q.param_types[0] == G_TYPE_STRING && q.param_types[1] == G_TYPE_STRING && q.param_types[2] == G_TYPE_STRING &&
         q.param_types[3] == GST_TYPE_PROMISE;
}

namespace {

// The element on the other side of sink pad `pad`, seen through ghost pads
// (a new reference), or null.
GstElement *peer_element(GstPad *pad) {
  GstPad *peer = gst_pad_get_peer(pad);
  // Leaving a bin: the peer is the internal pad of the bin's ghost pad; go on
  // from the ghost pad.
  while (peer && GST_IS_PROXY_PAD(peer) && !GST_IS_GHOST_PAD(peer)) {
    GstObject *ghost = gst_object_get_parent(GST_OBJECT(peer));
    gst_object_unref(peer);
    peer = nullptr;
    if (ghost && GST_IS_GHOST_PAD(ghost)) peer = gst_pad_get_peer(GST_PAD(ghost));
    if (ghost) gst_object_unref(ghost);
  }
  if (!peer) return nullptr;
  GstElement *e = gst_pad_get_parent_element(peer);
  gst_object_unref(peer);
  return e;
}

}  // namespace

GstElement *find_upstream_rtsp_source(GstElement *element) {
  std::deque<GstElement *> queue{GST_ELEMENT(gst_object_ref(element))};
  std::set<GstElement *> seen{element};
  GstElement *found = nullptr;
  while (!queue.empty()) {
    GstElement *e = queue.front();
    queue.pop_front();
    if (!found && e != element && can_set_rtsp_parameter(e)) found = GST_ELEMENT(gst_object_ref(e));
    if (!found) {
      GstIterator *it = gst_element_iterate_sink_pads(e);
      GValue item = G_VALUE_INIT;
      bool done = false;
      while (!done) {
        switch (gst_iterator_next(it, &item)) {
          case GST_ITERATOR_OK: {
            GstElement *up = peer_element(GST_PAD(g_value_get_object(&item)));
            if (up && seen.insert(up).second)
              queue.push_back(up);
            else if (up)
              gst_object_unref(up);
            g_value_reset(&item);
            break;
          }
          case GST_ITERATOR_RESYNC:
            gst_iterator_resync(it);
            break;
          default:
            done = true;
            break;
        }
      }
      g_value_unset(&item);
      gst_iterator_free(it);
    }
    gst_object_unref(e);
  }
  return found;
}

namespace {

struct Reply {
  std::mutex lock;
  std::condition_variable cond;
  bool done = false;
  int code = 0, result = 0;
};

void on_reply(GstPromise *promise, gpointer user) {
  auto &r = *static_cast<std::shared_ptr<Reply> *>(user);
  std::lock_guard<std::mutex> guard(r->lock);
  r->done = true;
  if (gst_promise_wait(promise) == GST_PROMISE_RESULT_REPLIED) {
    if (const GstStructure *st = gst_promise_get_reply(promise)) {
      gint code = 0;
      guint ucode = 0;
      if (gst_structure_get_int(st, "rtsp-code", &code))
        r->code = code;
      else if (gst_structure_get_uint(st, "rtsp-code", &ucode))
        r->code = static_cast<int>(ucode);
      gint result = 0;
      if (gst_structure_get_int(st, "rtsp-result", &result)) r->result = result;
    }
  }
  r->cond.notify_all();
}

}  // namespace

bool RtspTransport::send(const RequestRoute &route, const guint8 *data, gsize size, std::string &error,
                         bool &connected_now) {
  connected_now = false;
  std::shared_ptr<GstElement> source = route.rtsp_source;
  if (!source) {
    if (!found_) {
      if (GstElement *e = find_upstream_rtsp_source(owner_)) {
        found_.reset(e, [](GstElement *p) { gst_object_unref(p); });
        GST_INFO_OBJECT(owner_, "sending requests through %" GST_PTR_FORMAT, e);
      }
    }
    source = found_;
  }
  if (!source) {
    error = "no RTSP source upstream (set rtsp-source)";
    return false;
  }
  gchar *b64 = g_base64_encode(data, size);
  auto reply = std::make_shared<Reply>();
  GstPromise *promise =
      gst_promise_new_with_change_func(on_reply, new std::shared_ptr<Reply>(reply),
                                       [](gpointer user) { delete static_cast<std::shared_ptr<Reply> *>(user); });
  gboolean queued = FALSE;
  GST_LOG_OBJECT(owner_, "SET_PARAMETER volray-request (%" G_GSIZE_FORMAT " bytes)", size);
  g_signal_emit_by_name(source.get(), "set-parameter", "volray-request", b64, nullptr, promise, &queued);
  g_free(b64);
  bool ok = false;
  if (!queued) {
    error = "the RTSP source refused the SET_PARAMETER (not connected yet?)";
  } else {
    std::unique_lock<std::mutex> guard(reply->lock);
    const gint64 until = g_get_monotonic_time() + kReplyTimeoutUs;
    while (!reply->done && running_.load() && g_get_monotonic_time() < until)
      reply->cond.wait_for(guard, std::chrono::milliseconds(50));
    if (!reply->done)
      error = "no answer to the SET_PARAMETER";
    else if (reply->result != 0 || (reply->code != 0 && reply->code != 200))
      error = "the server answered " + std::to_string(reply->code) + " (result " + std::to_string(reply->result) + ")";
    else
      ok = true;
  }
  gst_promise_interrupt(promise);  // unanswered: never mind now
  gst_promise_unref(promise);
  return ok;
}

}  // namespace balance
