// SPDX-License-Identifier: LGPL-2.1-or-later
// volraynav's RTSP transport: the request as an RTSP SET_PARAMETER
// ("volray-request: <base64>", text/parameters) in the session of an RTSP
// source, which sends it on its own connection with the session header
// (tools/volray-server binds it to that session).  One request in flight: the
// next is sent when the server answered or after kReplyTimeoutUs.
//
// The source is the application's (volraynav's rtsp-source property), or else
// the first element upstream of volraynav that can send a SET_PARAMETER: one
// with rtspsrc's "set-parameter" action signal (name, value, content type,
// promise).  Looked for by what it can do, not by its factory name.
#pragma once

#include <atomic>

#include "gst/volraynav_transport.h"

namespace balance {

class RtspTransport : public RequestTransport {
 public:
  static constexpr gint64 kReplyTimeoutUs = 2 * G_USEC_PER_SEC;

  // `owner`: the volraynav (where the upstream search starts).  The wait for an
  // answer ends early when `running` turns false.
  RtspTransport(GstElement *owner, const std::atomic<bool> &running) : owner_(owner), running_(running) {}

  bool send(const RequestRoute &route, const guint8 *data, gsize size, std::string &error,
            bool &connected_now) override;

 private:
  GstElement *owner_;
  const std::atomic<bool> &running_;
  std::shared_ptr<GstElement> found_;  // the source found upstream, kept once found
};

// TRUE when `element` has rtspsrc's "set-parameter" action signal.
bool can_set_rtsp_parameter(GstElement *element);
// The first element upstream of `element` that can (a new reference), or null.
GstElement *find_upstream_rtsp_source(GstElement *element);

}  // namespace balance
