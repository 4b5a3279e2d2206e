// SPDX-License-Identifier: LGPL-2.1-or-later
// The gst-launch descriptions of every pipeline eval-bench runs, per method:
//
//   server: volraysrc (live) ! ENCODER          (balanceenc, x264enc or jpegenc)
//   client: DECODER ! videoconvert ! appsink    (balancedec, avdec_h264 or jpegdec)
//
// joined by balanceshaper in one process, or by RTP/UDP across the veth pair of
// the netns link (two processes); plus the offline level-7 references and the
// Fig. 1 pipeline.  Only strings here: nothing is run.
#pragma once

#include <string>

#include "tools/common/rtp_session.h"
#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// The orbit of the user: pose k's azimuth (degrees); the warm-up request is at
// pose_azimuth(0) - 12.  Elevation and distance are fixed.
double pose_azimuth(int k);

// volraysrc's properties that load `name` (a volume file if the name looks like
// a path, `path` its location; otherwise a built-in dataset of `volume_size`).
std::string volume_source(const std::string &name, const std::string &path, int volume_size);

// Level-7 frames (frame-time=0) into an appsink named sink; volraysrc is named src.
std::string reference_pipeline(const Dataset &ds, const Scale &sc);

// The two halves of a configuration: the server up to the encoder's output, and
// the client's decoder.  The link goes in between.
struct PipelineParts {
  std::string server, decoder;
  int T_ms = 1;
  int frame_time_ms = 0;  // the baselines' volraysrc render budget; 0 for balanceenc
  bool balance = false;   // balanceenc's stream (rtpbalancepay where the link has feedback)
};

// `source_extra` is appended to volraysrc's properties (the netns link's request port).
// balanceenc starts from `bandwidth` x cfg.start_factor; x264's bitrate is `bandwidth`.
PipelineParts pipeline_parts(const Config &cfg, const Dataset &ds, const Scale &sc, double T, double bandwidth,
                             const std::string &source_extra = "");

// In one process: server ! balanceshaper name=link rate=BANDWIDTH ! client.
// The client is the netns one's user: volraynav (name=nav) asks for each pose
// over loopback UDP on `port` (volraysrc's properties:
// loopback_request_properties(port) as pipeline_parts' source_extra) and
// reports each answered frame's latency in the next request, so balanceenc's
// delivery loop runs here as it does over the network.
std::string loopback_request_properties(int port);
std::string inprocess_pipeline(const PipelineParts &pp, double bandwidth, int port);
// A loopback UDP port no socket holds now, for one run's requests.  Not a
// fixed one: volraysrc binds its request port for reuse (SO_REUSEPORT), so
// every bench on the machine would share a fixed port and the kernel would
// hand one user's requests to another bench's volraysrc.  0 if none.
int free_loopback_port();

// The netns link: ports, the server's volraysrc request properties, and the two
// pipelines (server in 192.0.2.1's namespace, client in 192.0.2.2's).  Video on
// kVideoPort; with `feedback` an RTP session on both ends (rtpbin named rb,
// AVPF, the TWCC header extension on the payloader's caps), RTCP server ->
// client on kRtcpPort and client -> server (receiver reports, transport-wide
// feedback) on kRtcpBackPort, and balanceenc's stream through rtpbalancepay.
constexpr int kVideoPort = 5000, kRtcpPort = 5001, kRtcpBackPort = 5005, kRequestPort = 5010;
// kTwccUri: tools/common/rtp_session.h.
// The TWCC header extension takes 8 bytes of every packet (a 4-byte extension
// header, the element's byte, its 2-byte sequence number, padding to 4).
// rtpbalancepay leaves room for it; rtpgstpay does not, so with feedback its
// mtu is that much smaller, or every MTU-sized packet would be fragmented.
constexpr int kTwccRoom = 8;
// The share of tbf's rate that full packets leave to the RTP payload: tbf
// counts the Ethernet, IP, UDP and RTP headers, with feedback also the TWCC
// extension (NetnsLink::kPayloadShare, 0.908; with feedback 528 of 590 bytes, 0.895).
double netns_payload_share(bool feedback);
std::string netns_request_properties();
std::string netns_server_pipeline(const PipelineParts &pp, bool feedback);
std::string netns_client_pipeline(const PipelineParts &pp, bool feedback);

// Fig. 1: balanceenc's output into a fakesink (no link: the controller gets no
// feedback from either link, so the link does not change its decisions).
std::string fig1_pipeline(const PipelineParts &pp);

}  // namespace balance::eval
