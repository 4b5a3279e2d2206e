// SPDX-License-Identifier: LGPL-2.1-or-later
// The data eval-bench passes between its parts: the scale, a configuration,
// one dataset's calibration and references, and what a run recorded.
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace balance::eval {

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Scale {
  std::string name;
  int width = 0, height = 0;
  int volume_size = 64;  // edge of the built-in procedural datasets, in voxels
  int poses = 0;         // requests per dataset and configuration
  double latency_s = 0;  // 0: derived from the measured full-render time (150 / 128 of it)
  std::vector<std::string> datasets;
  // The frame-time fractions of T the -best baseline rows sweep (--frame-time-fractions).
  std::vector<double> frame_time_fractions;
  // The link without --link: "auto" (netns where it works) or "shaper".
  std::string default_link = "auto";
  // The ablation rows (a: sampling criteria, c: interrupt variants, budget:
  // the latency factor); cpu1024 leaves them to the cpu scale for time.
  bool ablations = true;
  // Requests answered before pose 0 and not scored (play_user.h), after the
  // source's own first frame: the session's start-up, balanceenc's delivery
  // loop included, which needs 5 client reports before it plans with them.
  int warm_up_requests = 0;
};

struct Config {
  std::string name, group, method;  // method: balance | x264 | jpeg
  int bw = 1;                       // index into the bandwidths
  int quality = 0;                  // balance: 0 adaptive; jpeg: its quality
  std::string sampling = "predicted-error", interrupt = "standard";
  double latency_factor = 1.0;     // latency budget relative to the scale's
  bool shorter_iterations = true;  // balanceenc's shorter-iterations
  bool measured_floor = true;      // balanceenc's measured-floor
  bool needs_controller = true;
  // x264 / jpeg: volraysrc's own render budget (frame-time) as a fraction of T;
  // the rest of T is left for the transfer.
  double frame_time_fraction = 0.5;
  // A member of a baseline sweep ("x264-best@low"): the name of the row it
  // competes for; empty for an ordinary configuration.
  std::string sweep;
  // balanceenc's `bandwidth` property (its start estimate) as a multiple of the
  // link rate: 1 without feedback (the link rate is all it knows); --feedback
  // starts it wrong (4, 0.25) so that the rate must come from TWCC.
  double start_factor = 1.0;
  // The steps scenario (steps.h): the link rate changes every `step_requests`
  // requests to bandwidths[index] x factor of each entry; empty: one rate.
  struct RateStep {
    int bw = 0;
    double factor = 1.0;
  };
  std::vector<RateStep> steps;
  int step_requests = 0;
  int requests() const { return static_cast<int>(steps.size()) * step_requests; }  // 0: the scale's poses
};

// An RGBA frame, rows packed.
struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> rgba;
};

// A dataset as the runs see it: `name` as the user gave it (the key of the
// calibration and of the results), `source` the volraysrc properties that load it.
struct Dataset {
  std::string name, source;
  double full_render_s = 0;        // the calibration in use (file or this run)
  double measured_full_s = 0;      // this run's measurement
  bool from_file = false;          // full_render_s came from --calibration
  double latency_s = 0;            // T
  std::vector<double> bandwidths;  // B/s: low, mid, high
  std::vector<Image> refs;         // level-7 reference per pose
};

// What balanceenc's `balanceenc-frame` message says about a sent frame.
struct EncInfo {
  double quality = NAN, alpha = NAN, budget = NAN;
  int iterations = 0;
  std::string reason;
  double bandwidth = NAN;               // the estimate the frame was planned with (B/s)
  std::string source;                   // where its latest sample came from: property, twcc, qos
  unsigned long long twcc_reports = 0;  // TWCC reports balanceenc had received by then
  // The latency loop (docs/design/control.md section 8): seconds of T held back, of
  // them spent on a time-up frame's alpha, and the newest report's miss.
  double delivery_margin = NAN, released_margin = NAN, delivery_miss = NAN;
  // The encoder's own timeline of the frame: request to push (its `elapsed`),
  // the latency it expected (elapsed + bytes / bandwidth + link latency) and
  // the link latency in that; against the client's measured latency they
  // show where the time the controller cannot see went.
  double elapsed = NAN, planned_latency = NAN, latency_estimate = NAN;
  // The controller's predicted frame error E of the frame sent, and the
  // measured quantization error of its frequencies (both in the model's sigma
  // units); against the client's sigma_r and MS-SSIM they show how the
  // controller's objective relates to the scores.
  double error_predicted = NAN, error_quantization = NAN;
  // Rays volraysrc cast for the frame (with its render time: the throughput).
  double rays = NAN;
};

struct FrameRecord {
  double latency = 0, render = 0, transfer = 0, psnr = 0, msssim = 0, sigma = 0, quality = NAN;
  double sigma_luma = 0;  // sigma_r of the luma alone: the unit of the controller's E
  size_t bytes = 0;
  unsigned long long request = 0;  // volraysrc's request id
  int pose = -1;
  double requested_at = NAN;  // steady-clock s when the user made the request
  EncInfo enc;                // balanceenc only
};

struct RunResult {
  std::string config, dataset, method;
  double start_factor = 1.0;  // balanceenc's start estimate / the link rate
  int repetition = 0;
  bool available = true;
  std::string reason;
  int requested = 0;
  std::vector<FrameRecord> frames;
  double bandwidth = 0, latency_target = 0;
  // The share of the link's rate (`bandwidth`, the steps' rates) left to RTP
  // payload, which the encoders are told and TWCC measures: 1 on balanceshaper
  // (it counts payload), below 1 on tbf (it counts the headers too).
  double payload_share = 1.0;
  unsigned long long lost_packets = 0;  // netns link: RTP sequence gaps at the client
  bool feedback = false;                // netns with RTCP / TWCC back to balanceenc
  // The link's rate over the run: (steady-clock s it took effect, B/s, the first
  // request at that rate); one entry unless the configuration has steps.
  struct LinkRate {
    double at = 0, rate = 0;
    int first_request = 0;
  };
  std::vector<LinkRate> rates;
};

}  // namespace balance::eval
