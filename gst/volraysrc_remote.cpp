// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraysrc_remote.h"

#include <algorithm>

#include "render/io/transfer_function.h"

GST_DEBUG_CATEGORY_EXTERN(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

namespace balance {

namespace {

// Only presets: a remote client must not make the server open files.
bool acceptable(GstElement *owner, const FrameRequest &r) {
  if (!(r.flags & kRequestTransferFunction) || r.transfer_function == "auto") return true;
  const auto presets = tf_preset_names();
  if (std::find(presets.begin(), presets.end(), r.transfer_function) != presets.end()) return true;
  GST_WARNING_OBJECT(owner, "dropping frame request %u: unknown transfer function preset \"%s\"", r.sequence,
                     r.transfer_function.c_str());
  return false;
}

}  // namespace

bool RemoteRequests::apply(const FrameRequest &r) {
  if (!acceptable(owner_, r)) return false;
  {
    std::lock_guard<std::mutex> guard(target_.lock);
    VolraySrcSettings &s = target_.settings;
    if (r.flags & kRequestCamera) {
      s.camera.azimuth = r.azimuth;
      s.camera.elevation = r.elevation;
      s.camera.distance = r.distance;
      s.camera.fov = r.fov;
      s.camera.focal = glm::dvec3(r.focal[0], r.focal[1], r.focal[2]);
    }
    if (r.flags & kRequestTransferFunction) s.transfer_function = r.transfer_function;
    if (r.flags & kRequestTimestep) s.timestep = r.timestep;
    tags_.request = request_tag(r.client_id, r.sequence);
    if (r.flags & kRequestLatencyReport) {
      tags_.reported = request_tag(r.client_id, r.answered_sequence);
      tags_.reported_latency = static_cast<guint64>(r.answered_latency_us) * 1000;
    }
    target_.changed_locked();
  }
  GST_LOG_OBJECT(owner_, "applied frame request %u of client %08x", r.sequence, r.client_id);
  target_.notify();
  return true;
}

bool RemoteRequests::start() {
  guint port;
  std::string address;
  int protocol;
  {
    std::lock_guard<std::mutex> guard(target_.lock);
    port = target_.settings.request_port;
    address = target_.settings.request_address;
    protocol = target_.settings.request_protocol;
    tags_ = RemoteTags();
  }
  auto receiver =
      std::make_shared<RequestReceiver>(G_OBJECT(owner_), [this](const FrameRequest &r) { return apply(r); });
  try {
    if (port != 0)
      receiver->start(address, static_cast<guint16>(port),
                      protocol == GST_VOLRAY_REQUEST_TCP ? RequestProtocol::Tcp : RequestProtocol::Udp);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(owner_, RESOURCE, OPEN_READ, ("Could not receive frame requests."), ("%s", e.what()));
    return false;
  }
  std::lock_guard<std::mutex> guard(receiver_lock_);
  receiver_ = std::move(receiver);
  return true;
}

void RemoteRequests::stop() {
  std::shared_ptr<RequestReceiver> receiver;
  {
    std::lock_guard<std::mutex> guard(receiver_lock_);
    receiver = std::move(receiver_);
  }
  if (receiver) receiver->stop();
}

bool RemoteRequests::submit(GBytes *request, const gchar *peer) {
  std::shared_ptr<RequestReceiver> receiver;
  {
    std::lock_guard<std::mutex> guard(receiver_lock_);
    receiver = receiver_;
  }
  if (!receiver || !request) return false;
  gsize size = 0;
  const auto *data = static_cast<const guint8 *>(g_bytes_get_data(request, &size));
  return receiver->submit(data, size, peer);  // apply() takes the element's lock
}

GstStructure *RemoteRequests::stats_locked() const {
  std::lock_guard<std::mutex> guard(receiver_lock_);
  const RequestReceiverStats st = receiver_ ? receiver_->stats() : RequestReceiverStats();
  return gst_structure_new("application/x-volray-request-stats", "accepted", G_TYPE_UINT64, st.accepted, "malformed",
                           G_TYPE_UINT64, st.malformed, "replayed", G_TYPE_UINT64, st.replayed, "rejected",
                           G_TYPE_UINT64, st.rejected, "connections", G_TYPE_UINT64, st.connections, "connected",
                           G_TYPE_UINT, st.connected, "port", G_TYPE_UINT, receiver_ ? guint(receiver_->port()) : 0u,
                           "last-request", G_TYPE_UINT64, tags_.request, nullptr);
}

}  // namespace balance
