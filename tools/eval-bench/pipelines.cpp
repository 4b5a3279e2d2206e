// SPDX-License-Identifier: LGPL-2.1-or-later
// See pipelines.h.
#include "tools/eval-bench/pipelines.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <arpa/inet.h>
#include <glib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tools/eval-bench/netns_link.h"

namespace balance::eval {
namespace {

const char *kCamera = " elevation=20 distance=2.2";
const char *kSink = " ! videoconvert ! video/x-raw,format=RGBA ! appsink name=sink sync=false";
const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)96";
const char *kBalanceRtpCaps =
    "application/x-rtp,media=(string)video,clock-rate=(int)90000,encoding-name=(string)X-BALANCE,payload=(int)96";
std::string twcc_extmap() { return std::string("extmap-1=(string)") + kTwccUri; }

std::string raw_caps(const Scale &sc) {
  return " ! video/x-raw,format=RGBA,width=" + std::to_string(sc.width) + ",height=" + std::to_string(sc.height);
}

}  // namespace

double pose_azimuth(int k) { return 10.0 + 12.0 * k; }

namespace {

// The warm-up request's pose, one step before pose 0: the server starts there
// and so does the user.
double warm_up_azimuth() { return pose_azimuth(0) - 12; }

// volraysrc's properties for frame requests over UDP on address:port.
std::string request_properties(const std::string &address, int port) {
  return " request-port=" + std::to_string(port) + " request-address=" + address + " request-protocol=udp";
}

// The client's end: the user (volraynav, name=nav) asking host:port for each
// pose, then the appsink.
std::string user_and_sink(const std::string &host, int port) {
  std::ostringstream c;
  c << " ! volraynav name=nav protocol=udp host=" << host << " port=" << port << " azimuth=" << warm_up_azimuth()
    << kCamera << kSink;
  return c.str();
}

}  // namespace

std::string volume_source(const std::string &name, const std::string &path, int volume_size) {
  if (name.find('.') != std::string::npos || name.find('/') != std::string::npos) return "location=\"" + path + "\"";
  return "dataset=" + name + " dataset-size=" + std::to_string(volume_size);
}

std::string reference_pipeline(const Dataset &ds, const Scale &sc) {
  std::ostringstream d;
  d << "volraysrc name=src frame-time=0 azimuth=" << pose_azimuth(0) << " " << ds.source << kCamera << raw_caps(sc)
    << " ! appsink name=sink sync=false max-buffers=1";
  return d.str();
}

PipelineParts pipeline_parts(const Config &cfg, const Dataset &ds, const Scale &sc, double T, double bandwidth,
                             const std::string &source_extra) {
  PipelineParts pp;
  pp.T_ms = std::max(1, static_cast<int>(std::lround(T * 1000)));
  std::ostringstream d;
  d << "volraysrc name=src is-live=true azimuth=" << warm_up_azimuth() << " " << ds.source << kCamera << source_extra;
  // Frames come per request (repeats are dropped); the caps rate, four per latency
  // target, bounds how long a request waits for volraysrc to pick it up (T / 4).
  const std::string raw = raw_caps(sc) + ",framerate=4000/" + std::to_string(pp.T_ms);
  if (cfg.method == "balance") {
    d << raw << " ! balanceenc name=enc quality=" << cfg.quality << " latency=" << pp.T_ms
      << " iteration-time=" << T * 1000 / 15 << " bandwidth=" << bandwidth * cfg.start_factor
      << " sampling=" << cfg.sampling << " interrupt=" << cfg.interrupt;
    if (!cfg.shorter_iterations) d << " shorter-iterations=false";
    if (!cfg.measured_floor) d << " measured-floor=false";
    if (g_getenv("EVAL_BENCH_ITERATION_LOG")) d << " post-iterations=true";
    pp.decoder = "balancedec";
    pp.balance = true;
  } else {
    // The baselines render in volraysrc's own budget mode, a fraction of the
    // latency target (T/2 for the plain rows, swept for the -best rows); the rest
    // is left for the transfer.  Rounded down, as T_ms / 2 always was.
    pp.frame_time_ms = std::max(1, static_cast<int>(std::floor(cfg.frame_time_fraction * pp.T_ms + 1e-9)));
    d << " frame-time=" << pp.frame_time_ms << raw << " ! videoconvert";
    if (cfg.method == "x264") {
      // The bitrate is the link rate: the bench has no bandwidth estimate to give it.
      const int kbps = std::max(1, static_cast<int>(bandwidth * 8 / 1000));
      d << " ! x264enc tune=zerolatency speed-preset=ultrafast bitrate=" << kbps << " key-int-max=60 ! h264parse";
      pp.decoder = "avdec_h264 max-threads=1";
    } else {
      d << " ! jpegenc quality=" << cfg.quality;
      pp.decoder = "jpegdec";
    }
  }
  pp.server = d.str();
  return pp;
}

std::string loopback_request_properties(int port) { return request_properties("127.0.0.1", port); }

std::string inprocess_pipeline(const PipelineParts &pp, double bandwidth, int port) {
  return pp.server + " ! balanceshaper name=link rate=" + std::to_string(static_cast<unsigned long long>(bandwidth)) +
         " ! " + pp.decoder + user_and_sink("127.0.0.1", port);
}

int free_loopback_port() {
  // Bound without SO_REUSEADDR / SO_REUSEPORT, so the kernel picks a port that
  // no socket, reusable or not, holds; closed again for volraysrc to bind.
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr *>(&a), sizeof a) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr *>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(fd);
  return port;
}

double netns_payload_share(bool feedback) {
  if (!feedback) return NetnsLink::kPayloadShare;
  return static_cast<double>(NetnsLink::kRtpMtu - 12 - kTwccRoom) / (NetnsLink::kMtu + 14);
}

std::string netns_request_properties() { return request_properties(NetnsLink::kServerAddress, kRequestPort); }

std::string netns_server_pipeline(const PipelineParts &pp, bool feedback) {
  const std::string host = NetnsLink::kClientAddress;
  if (!feedback)
    return pp.server + " ! rtpgstpay name=pay pt=96 config-interval=1 mtu=" + std::to_string(NetnsLink::kRtpMtu) +
           " ! udpsink host=" + host + " port=" + std::to_string(kVideoPort) + " sync=false async=false";
  std::ostringstream d;
  d << "rtpbin name=rb rtp-profile=avpf " << pp.server << " ! ";
  if (pp.balance)
    d << "rtpbalancepay name=pay pt=96 mtu=" << NetnsLink::kRtpMtu;
  else
    d << "rtpgstpay name=pay pt=96 config-interval=1 mtu=" << NetnsLink::kRtpMtu - kTwccRoom;
  // The extmap capsfilter also splits rtpbalancepay's buffer lists, so that
  // every packet gets its own TWCC send time (docs/design/balanceenc.md).
  d << " ! application/x-rtp," << twcc_extmap() << " ! rb.send_rtp_sink_0"
    << " rb.send_rtp_src_0 ! udpsink host=" << host << " port=" << kVideoPort << " sync=false async=false"
    << " rb.send_rtcp_src_0 ! udpsink host=" << host << " port=" << kRtcpPort << " sync=false async=false"
    << " udpsrc port=" << kRtcpBackPort << " caps=application/x-rtcp ! rb.recv_rtcp_sink_0";
  return d.str();
}

std::string netns_client_pipeline(const PipelineParts &pp, bool feedback) {
  std::ostringstream c;
  const std::string video =
      std::string("udpsrc name=video_src port=") + std::to_string(kVideoPort) + " buffer-size=4194304";
  if (!feedback) {
    c << video << " caps=\"" << kRtpCaps << "\" ! rtpgstdepay name=depay ! ";
  } else {
    // The receiving session sends the transport-wide feedback because its caps
    // carry the extmap.  In-order packets leave rtpbin's jitterbuffer at once;
    // its latency only bounds the wait for a missing one.
    c << "rtpbin name=rb rtp-profile=avpf latency=" << std::max(20, 2 * pp.T_ms) << " " << video << " caps=\""
      << (pp.balance ? kBalanceRtpCaps : kRtpCaps) << "," << twcc_extmap() << "\" ! rb.recv_rtp_sink_0"
      << " udpsrc port=" << kRtcpPort << " caps=application/x-rtcp ! rb.recv_rtcp_sink_0"
      << " rb.send_rtcp_src_0 ! udpsink host=" << NetnsLink::kServerAddress << " port=" << kRtcpBackPort
      << " sync=false async=false"
      << " rb. ! " << (pp.balance ? "rtpbalancedepay" : "rtpgstdepay") << " name=depay ! ";
  }
  c << pp.decoder << user_and_sink(NetnsLink::kServerAddress, kRequestPort);
  return c.str();
}

std::string fig1_pipeline(const PipelineParts &pp) { return pp.server + " ! fakesink sync=false"; }

}  // namespace balance::eval
