// SPDX-License-Identifier: LGPL-2.1-or-later
// What volray-server knows of its media while they live: one entry per media
// (its mount, its volraysrc and balanceenc, the figures of its
// balanceenc-frame messages) and the server's counters.  Shared by the server,
// its client connections and its media factories (std::shared_ptr): a media
// may go after the server.  Every method may be called from any thread.
#pragma once

#include <gst/gst.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace balance {

struct ServerCounters {
  uint64_t medias_made = 0, medias_gone = 0;
  uint64_t requests_applied = 0, requests_refused = 0;  // SET_PARAMETER volray-request
  uint64_t foreign_session = 0;                         // a session id of another connection
  uint64_t oversized = 0;                               // bodies over kMaxSetParameterBody
  uint64_t web_sessions = 0, web_refused = 0;           // WebSocket sessions made; logins refused (401)
  uint64_t web_dropped = 0;                             // page messages dropped (malformed, unknown, refused)
};

struct MediaFigures {
  std::string mount;
  GstElement *source = nullptr;   // a new reference (snapshot())
  GstElement *encoder = nullptr;  // a new reference
  uint64_t frames = 0;            // frames sent (repeats included)
  double render_time = 0;         // seconds of rendering of those frames
  double bandwidth = 0;           // the controller's latest estimate, bytes/s
  std::string bandwidth_source;   // where it came from: twcc, qos, property
  std::string peer;               // a web session's page, ADDRESS:PORT; empty for RTSP media
};

class SessionRegistry {
 public:
  SessionRegistry() = default;
  ~SessionRegistry() { clear(); }
  SessionRegistry(const SessionRegistry &) = delete;
  SessionRegistry &operator=(const SessionRegistry &) = delete;

  // A new media of `mount`: takes a reference to each element.  `peer`
  // names a web session (MediaFigures::peer).
  void add(const void *media, const std::string &mount, GstElement *source, GstElement *encoder,
           const std::string &peer = std::string());
  // The media is gone (unprepared, or finalized unprepared): its references go.
  void forget(const void *media);
  // Every entry's references go (the server stops).
  void clear();
  // Waits until every media is forgotten, at most `limit`; false when some
  // remain.  A media unprepares on the thread that dropped its session (a
  // connection's thread of gst-rtsp-server's pool), after the server let it
  // go: its volraysrc releases its GL context there, before "unprepared".
  bool wait_until_empty(std::chrono::milliseconds limit);
  // A balanceenc-frame message of `media`'s pipeline.
  void frame(const void *media, const GstStructure *message);
  // The volraysrc of `media` (a new reference) or nullptr.
  GstElement *source_of(const void *media) const;

  // Every media now, in the order they came, with new references.
  std::vector<std::pair<const void *, MediaFigures>> snapshot() const;

  void count(uint64_t ServerCounters::*field);
  ServerCounters counters() const;

 private:
  struct Entry {
    const void *media;  // not a reference: removed at "unprepared" / finalize
    MediaFigures figures;
  };
  mutable std::mutex lock_;
  std::condition_variable emptied_;  // notified when entries_ becomes empty
  std::vector<Entry> entries_;
  ServerCounters counters_;
};

}  // namespace balance
