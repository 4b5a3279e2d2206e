// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's registry of its media (session_registry.h).
#include "tools/volray-server/session_registry.h"

namespace balance {

void SessionRegistry::add(const void *media, const std::string &mount, GstElement *source, GstElement *encoder,
                          const std::string &peer) {
  Entry e;
  e.media = media;
  e.figures.mount = mount;
  e.figures.peer = peer;
  e.figures.source = GST_ELEMENT(gst_object_ref(source));
  e.figures.encoder = GST_ELEMENT(gst_object_ref(encoder));
  std::lock_guard<std::mutex> guard(lock_);
  entries_.push_back(e);
  counters_.medias_made++;
}

void SessionRegistry::forget(const void *media) {
  std::lock_guard<std::mutex> guard(lock_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->media != media) continue;
    gst_object_unref(it->figures.source);
    gst_object_unref(it->figures.encoder);
    entries_.erase(it);
    counters_.medias_gone++;
    if (entries_.empty()) emptied_.notify_all();
    return;
  }
}

void SessionRegistry::clear() {
  std::lock_guard<std::mutex> guard(lock_);
  for (auto &e : entries_) {
    gst_object_unref(e.figures.source);
    gst_object_unref(e.figures.encoder);
  }
  entries_.clear();
  emptied_.notify_all();
}

bool SessionRegistry::wait_until_empty(std::chrono::milliseconds limit) {
  std::unique_lock<std::mutex> guard(lock_);
  return emptied_.wait_for(guard, limit, [this] { return entries_.empty(); });
}

void SessionRegistry::frame(const void *media, const GstStructure *s) {
  gboolean repeat = FALSE;
  gdouble render = 0, bw = 0;
  gst_structure_get_boolean(s, "repeat", &repeat);
  gst_structure_get_double(s, "render-time", &render);
  gst_structure_get_double(s, "bandwidth", &bw);
  const gchar *source = gst_structure_get_string(s, "bandwidth-source");
  std::lock_guard<std::mutex> guard(lock_);
  for (auto &e : entries_) {
    if (e.media != media) continue;
    MediaFigures &f = e.figures;
    f.frames++;
    if (!repeat) f.render_time += render;
    f.bandwidth = bw;
    if (source) f.bandwidth_source = source;
    return;
  }
}

GstElement *SessionRegistry::source_of(const void *media) const {
  std::lock_guard<std::mutex> guard(lock_);
  for (const auto &e : entries_)
    if (e.media == media) return GST_ELEMENT(gst_object_ref(e.figures.source));
  return nullptr;
}

std::vector<std::pair<const void *, MediaFigures>> SessionRegistry::snapshot() const {
  std::vector<std::pair<const void *, MediaFigures>> out;
  std::lock_guard<std::mutex> guard(lock_);
  for (const auto &e : entries_) {
    MediaFigures f = e.figures;
    f.source = GST_ELEMENT(gst_object_ref(f.source));
    f.encoder = GST_ELEMENT(gst_object_ref(f.encoder));
    out.emplace_back(e.media, f);
  }
  return out;
}

void SessionRegistry::count(uint64_t ServerCounters::*field) {
  std::lock_guard<std::mutex> guard(lock_);
  counters_.*field += 1;
}

ServerCounters SessionRegistry::counters() const {
  std::lock_guard<std::mutex> guard(lock_);
  return counters_;
}

}  // namespace balance
