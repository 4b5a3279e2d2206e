// SPDX-License-Identifier: LGPL-2.1-or-later
// Arrival times from the kernel for a udpsrc's packets.
//
// udpsrc stamps a packet with the pipeline's running time when its streaming
// thread has read it, and rtpbin's TWCC reports that stamp as the arrival
// time (rtpsession's RTPPacketInfo::running_time, taken from the buffer's
// DTS). A receiver whose core is busy reads in batches: the packets of one
// burst that the link spread over several milliseconds are read within
// microseconds of each other, late by different amounts, and the sender's
// capacity estimate reads a span that the scheduler made, not the link.
//
// The kernel stamps every datagram when it queues it on the socket; the
// SIOCGSTAMPNS ioctl returns that stamp (CLOCK_REALTIME) for the last datagram
// the process read from the socket (socket(7), "SIOCGSTAMP"). A buffer probe
// on udpsrc's src pad runs in the thread that just read the buffer, before
// the next read, so the stamp is this buffer's. The probe moves the buffer's
// DTS and PTS back by how long the datagram sat in the socket: the time the
// process read it (now, on CLOCK_REALTIME) less the kernel's stamp. WebRTC's
// receivers do the same (SO_TIMESTAMP on their sockets).
#pragma once

#include <gst/gst.h>

#include <mutex>

namespace balance {

// What the probe did, for tests and logs.
struct KernelReceiveStats {
  guint64 stamped = 0;          // buffers moved to the kernel's arrival time
  guint64 unstamped = 0;        // buffers without a usable stamp, left as udpsrc stamped them
  GstClockTime max_queued = 0;  // the longest time a datagram sat in the socket
};

// Adds the probe to udpsrc's src pad. The returned handle lives as long as
// the element; stats() may be read from any thread.
class KernelReceiveTime {
 public:
  explicit KernelReceiveTime(GstElement *udpsrc);
  ~KernelReceiveTime();
  KernelReceiveTime(const KernelReceiveTime &) = delete;
  KernelReceiveTime &operator=(const KernelReceiveTime &) = delete;

  KernelReceiveStats stats() const;

 private:
  static GstPadProbeReturn on_buffer(GstPad *pad, GstPadProbeInfo *info, gpointer self);

  GstPad *pad_ = nullptr;
  gulong probe_ = 0;
  int fd_ = -1;  // the socket udpsrc reads, looked up on the first buffer
  mutable std::mutex lock_;
  KernelReceiveStats stats_;
};

}  // namespace balance
