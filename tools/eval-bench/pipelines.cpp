// See pipelines.h.
#include "tools/eval-bench/pipelines.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tools/eval-bench/netns_link.h"

namespace balance::eval {
namespace {

const char *kCamera = " elevation=20 distance=2.2";
const char *kSink = " ! videoconvert ! video/x-raw,format=RGBA ! appsink name=sink sync=false";
const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)96";

std::string raw_caps(const Scale &sc) {
  return " ! video/x-raw,format=RGBA,width=" + std::to_string(sc.width) + ",height=" + std::to_string(sc.height);
}

}  // namespace

double pose_azimuth(int k) { return 10.0 + 12.0 * k; }

std::string volume_source(const std::string &name, const std::string &path, int volume_size) {
  if (name.find('.') != std::string::npos || name.find('/') != std::string::npos)
    return "location=\"" + path + "\"";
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
  d << "volraysrc name=src is-live=true azimuth=" << pose_azimuth(0) - 12 << " " << ds.source << kCamera
    << source_extra;
  // Frames come per request (repeats are dropped); the caps rate, four per latency
  // target, bounds how long a request waits for volraysrc to pick it up (T / 4).
  const std::string raw = raw_caps(sc) + ",framerate=4000/" + std::to_string(pp.T_ms);
  if (cfg.method == "balance") {
    d << raw << " ! balanceenc name=enc quality=" << cfg.quality << " latency=" << pp.T_ms
      << " iteration-time=" << T * 1000 / 15 << " bandwidth=" << bandwidth << " sampling=" << cfg.sampling
      << " interrupt=" << cfg.interrupt;
    pp.decoder = "balancedec";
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

std::string inprocess_pipeline(const PipelineParts &pp, double bandwidth) {
  return pp.server + " ! balanceshaper name=link rate=" + std::to_string(static_cast<unsigned long long>(bandwidth)) +
         " ! " + pp.decoder + kSink;
}

std::string netns_request_properties() {
  return std::string(" request-port=") + std::to_string(kRequestPort) + " request-address=" +
         NetnsLink::kServerAddress + " request-protocol=udp";
}

std::string netns_server_pipeline(const PipelineParts &pp) {
  return pp.server + " ! rtpgstpay name=pay pt=96 config-interval=1 mtu=" + std::to_string(NetnsLink::kRtpMtu) +
         " ! udpsink host=" + NetnsLink::kClientAddress + " port=" + std::to_string(kVideoPort) +
         " sync=false async=false";
}

std::string netns_client_pipeline(const PipelineParts &pp) {
  std::ostringstream c;
  c << "udpsrc port=" << kVideoPort << " buffer-size=4194304 caps=\"" << kRtpCaps << "\" ! rtpgstdepay name=depay ! "
    << pp.decoder << " ! volraynav name=nav protocol=udp host=" << NetnsLink::kServerAddress
    << " port=" << kRequestPort << " azimuth=" << pose_azimuth(0) - 12 << kCamera << kSink;
  return c.str();
}

std::string fig1_pipeline(const PipelineParts &pp) { return pp.server + " ! fakesink sync=false"; }

}  // namespace balance::eval
