// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tools/common/kernel_receive_time.h"

#include <gio/gio.h>
#include <linux/sockios.h>
#include <sys/ioctl.h>
#include <time.h>

namespace balance {

namespace {

// A stamp further back than this is not this datagram's (a socket that has
// not stamped yet returns ENOENT, but a clock step would give any value).
constexpr GstClockTime kMaxQueued = GST_SECOND;

int socket_fd(GstElement *udpsrc) {
  GSocket *socket = nullptr;
  g_object_get(udpsrc, "used-socket", &socket, nullptr);
  if (socket == nullptr) return -1;
  const int fd = g_socket_get_fd(socket);
  g_object_unref(socket);  // udpsrc keeps it open while it streams
  return fd;
}

GstClockTime to_ns(const timespec &t) { return GstClockTime(t.tv_sec) * GST_SECOND + GstClockTime(t.tv_nsec); }

}  // namespace

KernelReceiveTime::KernelReceiveTime(GstElement *udpsrc) {
  pad_ = gst_element_get_static_pad(udpsrc, "src");
  if (pad_ != nullptr) probe_ = gst_pad_add_probe(pad_, GST_PAD_PROBE_TYPE_BUFFER, on_buffer, this, nullptr);
}

KernelReceiveTime::~KernelReceiveTime() {
  if (pad_ != nullptr) {
    if (probe_ != 0) gst_pad_remove_probe(pad_, probe_);
    gst_object_unref(pad_);
  }
}

KernelReceiveStats KernelReceiveTime::stats() const {
  std::lock_guard<std::mutex> g(lock_);
  return stats_;
}

GstPadProbeReturn KernelReceiveTime::on_buffer(GstPad *pad, GstPadProbeInfo *info, gpointer self_ptr) {
  auto *self = static_cast<KernelReceiveTime *>(self_ptr);
  // Only the streaming thread runs this, so fd_ needs no lock.
  if (self->fd_ < 0) {
    GstElement *src = gst_pad_get_parent_element(pad);
    if (src != nullptr) {
      self->fd_ = socket_fd(src);
      gst_object_unref(src);
    }
  }
  timespec stamp{}, now{};
  GstClockTime queued = GST_CLOCK_TIME_NONE;
  if (self->fd_ >= 0 && ioctl(self->fd_, SIOCGSTAMPNS, &stamp) == 0 && clock_gettime(CLOCK_REALTIME, &now) == 0) {
    const GstClockTime s = to_ns(stamp), n = to_ns(now);
    if (s <= n && n - s < kMaxQueued) queued = n - s;
  }
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER(info);
  const bool usable = GST_CLOCK_TIME_IS_VALID(queued) && GST_BUFFER_DTS_OR_PTS(buf) != GST_CLOCK_TIME_NONE &&
                      GST_BUFFER_DTS_OR_PTS(buf) >= queued;
  if (usable && queued > 0) {
    buf = gst_buffer_make_writable(buf);
    if (GST_BUFFER_DTS_IS_VALID(buf)) GST_BUFFER_DTS(buf) -= MIN(queued, GST_BUFFER_DTS(buf));
    if (GST_BUFFER_PTS_IS_VALID(buf)) GST_BUFFER_PTS(buf) -= MIN(queued, GST_BUFFER_PTS(buf));
    GST_PAD_PROBE_INFO_DATA(info) = buf;
  }
  std::lock_guard<std::mutex> g(self->lock_);
  if (usable) {
    ++self->stats_.stamped;
    self->stats_.max_queued = MAX(self->stats_.max_queued, queued);
  } else {
    ++self->stats_.unstamped;
  }
  return GST_PAD_PROBE_OK;
}

}  // namespace balance
