// SPDX-License-Identifier: LGPL-2.1-or-later
// The RTP/UDP client pipeline of pipelines/client-udp.sh, built in code so that
// rtpbin's signals can be connected before its pads are requested:
//
//   udpsrc rtp_src (PORT, caps) -> rtpbin rb (AVPF) [rtprtxreceive as aux receiver]
//     -> DEPAYLOADER depay -> balancedec dec -> SINK
//   udpsrc rtcp_src (PORT+1) -> rb;  rb -> udpsink fb_sink (SERVER:PORT+5)
//
// NACKs and PLIs leave through fb_sink; the session's RTCP bandwidth is set so
// that they leave promptly (see tune_rtcp_feedback).
#pragma once

#include <gst/gst.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>

#include "tools/common/kernel_receive_time.h"
#include "tools/rtp-client/rtx_receive.h"

namespace balance {

struct ReceiverConfig {
  std::string server_host = "127.0.0.1";
  int rtp_port = 5000;     // 0: any free port (read it back with bound_port)
  int rtcp_port = -1;      // -1: rtp_port + 1 (0 when rtp_port is 0)
  int feedback_port = -1;  // where the server reads our RTCP; -1: rtp_port + 5
  std::string rtp_caps;    // application/x-rtp caps of payload type pt
  guint pt = 96, rtx_pt = 97;
  bool rtx = true;         // NACKs and rtprtxreceive
  guint latency_ms = 200;  // jitterbuffer: must cover loss detection + one round trip
  std::string depayloader = "rtpgstdepay";
  std::string sink = "fakesink sync=false";  // gst-launch description after balancedec
  double session_bandwidth = 5e6;            // bit/s, for the RTCP interval
  GstClockTime rtcp_min_interval = 50 * GST_MSECOND;
  // RTP arrival times (what TWCC reports) from the kernel's receive stamps
  // instead of udpsrc's read time (tools/common/kernel_receive_time.h).
  bool kernel_receive_time = true;
};

class ReceiverPipeline {
 public:
  // Throws std::runtime_error when an element is missing or a link fails.
  explicit ReceiverPipeline(const ReceiverConfig &config);
  ~ReceiverPipeline();  // stop()s
  ReceiverPipeline(const ReceiverPipeline &) = delete;
  ReceiverPipeline &operator=(const ReceiverPipeline &) = delete;

  GstElement *pipeline() const { return pipeline_; }
  // A named element of the pipeline (rtp_src, rtcp_src, fb_sink, rb, depay,
  // dec); a new reference, or nullptr.
  GstElement *element(const char *name) const;
  int bound_port(const char *udpsrc_name) const;
  void set_feedback_port(int port);  // for tests that bind the server's port late

  // Sets the pipeline to NULL, keeping the retransmission counters.
  void stop();
  guint frames_decoded() const { return frames_decoded_.load(); }
  // Live while running, the last values after stop().
  RtxStats rtx_stats() const;
  // What the kernel-stamp probe did; all zero when it is off.
  KernelReceiveStats receive_time_stats() const;

 private:
  static void on_pad_added(GstElement *rtpbin, GstPad *pad, gpointer self);
  static GstPadProbeReturn on_decoded(GstPad *, GstPadProbeInfo *, gpointer self);

  GstElement *pipeline_ = nullptr;
  GstElement *depay_ = nullptr;
  std::unique_ptr<RtxReceive> rtx_;
  std::unique_ptr<KernelReceiveTime> receive_time_;
  RtxStats final_rtx_stats_;
  bool stopped_ = false;
  std::atomic<guint> frames_decoded_{0};
};

}  // namespace balance
