// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's remote frame requests: what the element does with a request
// that arrives on request-port (gst/volray_request_receiver.h) or through the
// submit-request action signal.  A request is applied like a property change
// (the newest wins): camera, preset transfer function, time step, and the tag
// the frames answering it carry (GstVolrayMeta.client_request), with the
// client's latency report.  Only presets: a remote client must not make the
// server open files.
#pragma once

#include <gst/gst.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "control/frame_request.h"
#include "gst/volray_request_receiver.h"
#include "gst/volraysrc_settings.h"

namespace balance {

// The newest applied request (under the element's lock).
struct RemoteTags {
  guint64 request = 0;  // tag of the newest applied request
  // The newest latency report: the tag of the request it answers for, and the
  // latency in ns (GstVolrayMeta).
  guint64 reported = 0, reported_latency = 0;
};

// Receives and applies the requests of one element: start() to stop().
class RemoteRequests {
 public:
  // Where requests go: the element's settings under its lock; `changed_locked`
  // runs with the lock held after a request changed them, `notify` after it
  // is released.
  struct Target {
    std::mutex &lock;
    VolraySrcSettings &settings;
    std::function<void()> changed_locked, notify;
  };
  RemoteRequests(GstElement *owner, Target target) : owner_(owner), target_(std::move(target)) {}
  ~RemoteRequests() { stop(); }
  RemoteRequests(const RemoteRequests &) = delete;
  RemoteRequests &operator=(const RemoteRequests &) = delete;

  // The receiver for the session, with the settings' request-port, -address
  // and -protocol: always one (submit-request goes through it without a
  // socket), listening when the port is not 0.  FALSE after posting the error.
  // Not under the element's lock.
  bool start();
  void stop();  // not under the element's lock: the callback takes it
  // A whole message from the application's own channel; FALSE unless applied.
  bool submit(GBytes *request, const gchar *peer);

  // With the element's lock held:
  const RemoteTags &tags_locked() const { return tags_; }
  GstStructure *stats_locked() const;  // the request-stats structure

 private:
  bool apply(const FrameRequest &r);  // from the receiver's thread

  GstElement *owner_;
  Target target_;
  RemoteTags tags_;  // under the element's lock
  mutable std::mutex receiver_lock_;
  // Shared: submit() uses it outside the lock while stop() lets go of it.
  std::shared_ptr<RequestReceiver> receiver_;
};

}  // namespace balance
