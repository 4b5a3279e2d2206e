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

// FALSE when `r` names a transfer function that is no preset (logged).
bool remote_request_acceptable(GObject *owner, const FrameRequest &r);
// Applies `r` to the settings and tags (the element's lock held).
void apply_remote_request(const FrameRequest &r, VolraySrcSettings &s, RemoteTags &tags);

class RemoteRequests {
 public:
  // Applies an acceptable request to the element (takes its lock); FALSE refuses it.
  using Apply = std::function<bool(const FrameRequest &)>;

  // The receiver for the session: always one (submit-request goes through it
  // without a socket), listening when `port` is not 0.  FALSE after posting
  // the error on `owner`.
  bool start(GstElement *owner, guint port, const std::string &address, int protocol, Apply apply);
  void stop();  // not under the element's lock: the callback takes it
  // A whole message from the application's own channel; FALSE unless applied.
  bool submit(GBytes *request, const gchar *peer);
  // The request-stats structure; `last` is the newest applied request's tag.
  GstStructure *stats(guint64 last) const;

 private:
  mutable std::mutex lock_;
  // Shared: submit() uses it outside the lock while stop() lets go of it.
  std::shared_ptr<RequestReceiver> receiver_;
};

}  // namespace balance
